#!/usr/bin/python3
"""Video as motion through the CLI: 20 frames of vtest.avi, detected once,
then fitted (FM-OPT, default model) per frame (--smooth none), with the
default (offline) smoothing and with --independent-frames. Checks: stable
ids in id order, transl placing the joints where a pinhole camera sees them, no track jumps, the per-track file equal to the per-frame
files, betas constant per track, rotations wrapped to <= pi, smoothing lowers
the jitter, independent frames carry no ids and no per-track file; a lone
image gets no per-track file.
Usage: video_motion.py VKMOCAP MODEL WORKDIR"""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np

vkmocap, model, work = sys.argv[1:4]
video = "/usr/share/doc/opencv-doc/examples/data/vtest.avi"
here = os.path.dirname(os.path.abspath(__file__))
quality = os.path.join(here, "..", "..", "bench", "motion_quality.py")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
frames = 20


def run(*args):
    r = subprocess.run([vkmocap] + list(args), capture_output=True, text=True)
    assert r.returncode == 0, (args, r.returncode, r.stderr[-1500:])
    return r


run("detect", "--input", video, "--end-frame", str(frames - 1), "--out", os.path.join(work, "detect"))
outs = {}
for name, extra in [("none", ["--smooth", "none"]), ("default", []), ("independent", ["--independent-frames"])]:
    outs[name] = os.path.join(work, name)
    run("run", "--input", video, "--end-frame", str(frames - 1), "--keypoints", os.path.join(work, "detect"),
        "--integration", "optimize", "--no-overlay", "--smplx", model, "--out", outs[name], *extra)

figures = {}
for name in ("none", "default"):
    out = outs[name]
    r = subprocess.run(["/usr/bin/python3", quality, out, "--json"], capture_output=True, text=True, check=True)
    figures[name] = json.loads(r.stdout)
    assert figures[name]["jumps"] == 0 and figures[name]["order_changes"] == 0, figures[name]
    tracks = np.load(os.path.join(out, "vtest_tracks.npz"))
    rows = 0
    for f in range(frames):
        j = json.load(open(os.path.join(out, "vtest_%06d.json" % f)))
        ids = [p["person_id"] for p in j["people"]]
        assert ids == sorted(ids) and min(ids) >= 0 and len(set(ids)) == len(ids), ids
        npz = np.load(os.path.join(out, "vtest_%06d.npz" % f))
        assert list(npz["person_id"]) == ids and list(npz["image_size"]) == [768, 576]
        for k, p in enumerate(j["people"]):
            for key in ("global_orient", "body_pose", "jaw_pose"):
                aa = np.array(p["smplx"][key]).reshape(-1, 3)
                assert (np.linalg.norm(aa, axis=1) <= math.pi + 1e-4).all(), (key, aa)
            # transl: the pinhole camera sees the mid-hip of joints_3d + transl exactly
            # where joints_2d has it, the other joints off by at most their depth
            # around it over the distance, times their distance from the centre.
            cam = p["camera"]
            X = np.array(p["joints_3d"])[:25] + np.array(p["transl"])
            assert X[:, 2].min() > 0, p["transl"]
            c = np.array(cam["principal_point"])
            seen = cam["focal_px"] * X[:, :2] / X[:, 2:3] + c
            j2 = np.array(p["joints_2d"])[:25]
            off = np.linalg.norm(seen - j2, axis=1)
            assert off[8] < 0.01, off[8]
            bound = np.abs(X[:, 2] - X[8, 2]) / X[:, 2] * np.linalg.norm(j2 - c, axis=1) + 0.01
            assert (off <= bound * 1.01).all(), (off, bound)
            assert np.allclose(npz["transl"][k], p["transl"], atol=1e-4)
            m = (tracks["person_id"] == ids[k]) & (tracks["frame"] == f)
            assert m.sum() == 1, (f, ids[k])
            assert np.allclose(tracks["body_pose"][m][0], npz["body_pose"][k], atol=1e-6)
            assert np.allclose(tracks["global_orient"][m][0], npz["global_orient"][k], atol=1e-6)
            assert np.allclose(tracks["image_scale"][m][0], npz["image_scale"][k], atol=1e-6)
            # One shape per track in the per-track file, its joints re-posed with it: close to
            # the per-frame joints (running-mean shape), the mid-hip's depth kept (transl), and
            # joints_2d still the weak perspective of joints_3d.
            assert np.abs(tracks["joints_3d"][m][0] - npz["joints_3d"][k]).max() < 0.05
            mid_hip = lambda d, i: d["joints_3d"][i][8] + d["transl"][i]
            a, b = mid_hip(tracks, np.flatnonzero(m)[0]), mid_hip(npz, k)
            assert abs(a[2] - b[2]) < 1e-4 and np.abs(a - b).max() < 0.05, (a, b)
            assert np.allclose(tracks["joints_2d"][m][0], tracks["image_scale"][m][0] * tracks["joints_3d"][m][0][:, :2]
                               + tracks["image_translation"][m][0], atol=1e-3)
            assert np.allclose(npz["joints_2d"][k], npz["image_scale"][k] * npz["joints_3d"][k][:, :2]
                               + npz["image_translation"][k], atol=1e-3)
            rows += 1
    assert rows == len(tracks["frame"]), (rows, len(tracks["frame"]))
    # Sorted by person, then frame.
    key = tracks["person_id"] * 100000 + tracks["frame"]
    assert (np.diff(key) > 0).all()
    if name == "default":
        for pid in set(tracks["person_id"]):
            b = tracks["betas"][tracks["person_id"] == pid]
            assert np.abs(b - b[0]).max() == 0, (pid, b)  # one shape per track
            # In the per-frame files, the running mean over the track settles: the last frames barely move.
            per_frame = []
            for f in range(frames):
                people = json.load(open(os.path.join(out, "vtest_%06d.json" % f)))["people"]
                per_frame += [q["smplx"]["betas"] for q in people if q["person_id"] == pid]
            per_frame = np.array(per_frame)
            assert len(per_frame) < 5 or np.abs(np.diff(per_frame[-5:], axis=0)).max() < 0.05, (pid, per_frame[-5:])
print("per frame:", figures["none"])
print("offline  :", figures["default"])
assert figures["default"]["jitter_pct_height"] < 0.8 * figures["none"]["jitter_pct_height"], figures
assert figures["default"]["betas_std"] < figures["none"]["betas_std"], figures

# Independent frames: no ids, no per-track file.
assert not os.path.exists(os.path.join(outs["independent"], "vtest_tracks.npz"))
j = json.load(open(os.path.join(outs["independent"], "vtest_000005.json")))
assert j["people"] and all(p["person_id"] == -1 for p in j["people"])
# A lone image is not a sequence.
image = os.path.join(work, "messi")
run("run", "--input", "/usr/share/doc/opencv-doc/examples/data/messi5.jpg", "--integration", "optimize", "--no-overlay",
    "--smplx", model, "--out", image)
assert not [n for n in os.listdir(image) if "tracks" in n], os.listdir(image)
print("video motion: ok")
