#!/usr/bin/env python3
"""`vkmocap warmup` builds every compute pipeline the default run uses:
on fresh caches (the driver's in a folder whose parents do not exist yet, as
on a cluster node's scratch), the pipelines `vkmocap run` (FM-OPT, built-in
detection) and `vkmocap detect` on a video create afterwards are all among
those warmup built (VKMOCAP_PIPELINE_LOG lists them); both caches are on
disk where `vkmocap devices` says; with --input it also runs detection on
that photo in every round; a missing model folder or input is a named error,
found before any work.
Usage: warmup.py VKMOCAP MODEL WORKDIR"""
import os
import re
import shutil
import subprocess
import sys

vkmocap, model, work = sys.argv[1:4]
DATA = "/usr/share/doc/opencv-doc/examples/data"
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
driver_cache = os.path.join(work, "scratch", "node", "mesa")  # parents missing on purpose
project_cache = os.path.join(work, "vkmocap-cache")
env = dict(os.environ, MESA_SHADER_CACHE_DIR=driver_cache, VKMOCAP_CACHE_DIR=project_cache)
env.pop("VKMOCAP_NO_PIPELINE_CACHE", None)  # the suite's default; this test is about the cache


def vk(*args, log=None, expect=0):
    e = dict(env)
    if log:
        e["VKMOCAP_PIPELINE_LOG"] = os.path.join(work, log)
    r = subprocess.run([vkmocap, *args], env=e, capture_output=True, text=True, timeout=900)
    assert r.returncode == expect, (args, r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    return r


def pipelines(log):
    with open(os.path.join(work, log)) as f:
        return {line.strip() for line in f if line.strip()}


devices = vk("devices").stdout
assert "pipeline cache: " + project_cache in devices, devices
mesa = "llvmpipe" in devices or "Mesa" in devices
if mesa:
    assert "driver shader cache: " + driver_cache in devices, devices

r = vk("warmup", "--input", f"{DATA}/basketball1.png", "--rounds", "3", log="warmup.log")
assert "compute pipelines built and run once, detection on 1 frame(s) of 1 input(s)" in r.stdout, r.stdout
built = pipelines("warmup.log")
assert len(built) >= 10, built  # six networks' kernels
assert any(f.startswith("pipelines-") for f in os.listdir(project_cache)), os.listdir(project_cache)
if mesa:
    entries = sum(len(files) for _, _, files in os.walk(driver_cache))
    assert entries > len(built), f"driver cache holds {entries} files for {len(built)} pipelines"
    # Rounds in fresh processes (Mesa 22.3 keys some variants on stray bytes):
    # at most the 3 asked for, and the count it prints is the folder's.
    # The later rounds ran (a round that cannot start is only a warning).
    m = re.search(r"driver shader cache (.*): (\d+) files after (\d) round\(s\)", r.stdout)
    assert m and m.group(1) == driver_cache and int(m.group(2)) == entries and 2 <= int(m.group(3)) <= 3, r.stdout
    assert "in a new process" not in r.stderr, r.stderr
# --rounds and --frames must be 1 or more.
vk("warmup", "--rounds", "0", expect=2)
vk("warmup", "--frames", "0", expect=2)
# An input that cannot be used stops warmup before it builds anything (no
# pipeline logged): a missing file, an image that does not decode, a webcam.
r = vk("warmup", "--input", os.path.join(work, "no-such-photo.png"), log="missing.log", expect=1)
assert "no-such-photo.png" in r.stderr and not os.path.exists(os.path.join(work, "missing.log")), r.stderr
with open(os.path.join(work, "broken.png"), "wb") as f:
    f.write(b"not a png")
r = vk("warmup", "--input", os.path.join(work, "broken.png"), log="broken.log", expect=1)
assert "broken.png" in r.stderr and not os.path.exists(os.path.join(work, "broken.log")), r.stderr
r = vk("warmup", "--input", "webcam:0", expect=2)
assert "webcam" in r.stderr, r.stderr
# The later rounds' flag is warmup's own.
vk("warmup", "--detection-only", "--input", f"{DATA}/basketball1.png", expect=2)

r = vk("run", "--input", f"{DATA}/messi5.jpg", "--smplx", model, "--integration", "optimize", "--no-overlay",
       "--profile", "--out", os.path.join(work, "run"), log="run.log")
# --profile: the pipelines this process created (as many as it logged) and
# the detection time by model (the whole frame and six tiles: 7 pose-detector
# crops; a photo runs them one by one, a batch network being built only for
# sizes that recur).
created = re.search(r"pipelines: (\d+) created", r.stderr)
with open(os.path.join(work, "run.log")) as f:
    assert created and int(created.group(1)) == len(f.readlines()), r.stderr[-1500:]
models = {m: (float(calls), float(crops)) for m, calls, crops in re.findall(r" (\w+) ([0-9.]+) calls \(([0-9.]+) crops\)", r.stderr)}
pose_calls, pose_crops = models.get("pose_detection", (0, 0))
assert pose_crops == 7 and pose_calls == 7 and models.get("pose_landmark_full", (0, 0))[1] >= 1, r.stderr[-1500:]
missed = pipelines("run.log") - built
assert not missed, f"vkmocap run built pipelines warmup did not: {sorted(missed)}"

vk("detect", "--input", f"{DATA}/vtest.avi", "--end-frame", "2", "--no-overlay", "--out", os.path.join(work, "detect"),
   log="detect.log")
missed = pipelines("detect.log") - built
assert not missed, f"vkmocap detect on a video built pipelines warmup did not: {sorted(missed)}"

r = vk("warmup", "--models", os.path.join(work, "no-such-folder"), expect=1)
assert "no-such-folder" in r.stderr and "MediaPipe model missing" in r.stderr, r.stderr
print(f"warmup: {len(built)} pipelines; run and detect built nothing else")
