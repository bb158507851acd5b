#!/usr/bin/env python3
"""The soak test: the whole of vtest.avi (795 frames) through `vkmocap run`
with built-in detection and the optimiser, under the Khronos validation layer
(required: its object tracker reports every Vulkan object still alive when the
device is destroyed, and any message fails the run). While it runs, the
process's resident memory and open file descriptors are sampled at every
frame, and the floor (least sample) of each 100-frame block is judged.
Checks: exit 0; every frame written; the MP4's index holds 795 frames;
resident memory's floor after the warm-up (frame 300) grows by under 2% and
its slope stays under 40 KiB per frame; no file descriptor leak.
Prints the samples (they go into the README).
Usage: soak.py VKMOCAP MODEL WORKDIR [FRAMES]   (FRAMES: 500 or more, default 795)"""
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time

vkmocap, model, work = sys.argv[1:4]
frames = int(sys.argv[4]) if len(sys.argv) > 4 else 795
video = "/usr/share/doc/opencv-doc/examples/data/vtest.avi"
out = os.path.join(work, "out")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


def rss_kib(pid):
    for line in open("/proc/%d/status" % pid):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def open_fds(pid):
    return len(os.listdir("/proc/%d/fd" % pid))


cmd = [vkmocap, "--validation", "run", "--input", video, "--end-frame", str(frames - 1), "--integration", "optimize",
       "--smplx", model, "--out", out]
start = time.time()
proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
samples = []  # (frame, rss KiB, fds, seconds)
tail = []


def watch_progress():
    # The progress bar is rewritten with \r after each frame: "[###   ] N/795, ...".
    buf = b""
    seen = 0
    while True:
        c = proc.stderr.read(1)
        if not c:
            break
        if c in b"\r\n":
            text = buf.decode(errors="replace")
            tail.append(text)
            del tail[:-40]
            m = re.search(r"\] (\d+)/(\d+)", text)
            if m:
                n = int(m.group(1))
                # Every frame while the run is steady (after the last frame
                # the writers close: that is not steady state). Every frame,
                # not every 10th: a swing with a period of 2 or 5 frames
                # would alias with a sparser sampling.
                if n > seen and n < frames:
                    try:
                        samples.append((n, rss_kib(proc.pid), open_fds(proc.pid), time.time() - start))
                    except (OSError, RuntimeError):
                        pass
                seen = n
            buf = b""
        else:
            buf += c


watcher = threading.Thread(target=watch_progress)
watcher.start()
proc.wait()
watcher.join()
log = "\n".join(tail)
assert proc.returncode == 0, (proc.returncode, log[-2000:])
elapsed = time.time() - start

# A block is the samples of frames (b-100, b]; its floor is the least of them.
blocks = {}
for n, rss, fds, t in samples:
    blocks.setdefault((n + 99) // 100 * 100, []).append((n, rss, fds, t))
# The crowd's size per frame (the frames' JSON), for the table: memory rises
# where a person count is reached for the first time (per-person buffers).
people = {}
for name in os.listdir(out):
    m = re.fullmatch(r"vtest_(\d+)\.json", name)
    if m:
        with open(os.path.join(out, name)) as f:
            people[int(m.group(1))] = len(json.load(f)["people"])
print("frames    resident MiB: floor  peak  open fds  seconds  most people so far")
for b in sorted(blocks):
    block = blocks[b]
    most = max((c for i, c in people.items() if i < b), default=0)
    print("%3d-%3d  %8.1f %8.1f  %8d  %7.0f  %d" % (b - 99, b, min(r for _, r, _, _ in block) / 1024,
                                                     max(r for _, r, _, _ in block) / 1024, min(f for _, _, f, _ in block),
                                                     block[-1][3], most))
assert samples and samples[0][0] <= 10 and samples[-1][0] >= frames - 10, (samples[:3], samples[-3:])

# Every frame's parameters written, and nothing half-written left.
written = [n for n in os.listdir(out) if n.endswith(".json") and not n.endswith("_keypoints.json")]
assert len(written) == frames, (len(written), frames)
partial = [n for root, _, names in os.walk(out) for n in names if ".partial" in n]
assert not partial, partial

# Memory. The first few hundred frames are warm-up, not a leak: vtest.avi's
# crowd grows from 2 to 6 people, and every new person count grows the
# per-person buffers and adds pipeline variants (CI saw 651 MiB at frame 100,
# 686 MiB at 300, then 686-689 MiB to the end). Within the warm run resident
# memory swings by 10-15 MiB from frame to frame (VmData with it: a large
# buffer mapped and unmapped as a frame's people and parts come and go); one
# sample every 100 frames caught those swings as "steps" and read them as a
# slope of 38-47 KiB/frame. So memory is sampled at every frame and judged by
# each 100-frame block's floor, which a leak raises and a transient buffer
# does not. From the block ending at frame 400 (the warm-up is over by frame
# 300) the floor must stay within 2% and its least-squares slope under 40
# KiB per frame (a leak of one 40 KiB buffer per frame would be 16 MiB over
# the blocks). The floor still steps once or twice where the crowd first
# reaches 8 and 9 people (frames 690-720: +6.4 MiB, a slope of 20.9 KiB/frame
# in one run), which is why the limit is not lower.
floors = [(b, min(r for _, r, _, _ in blocks[b])) for b in sorted(blocks) if b > 300 and len(blocks[b]) >= 50]
assert len(floors) >= 2, ("FRAMES must be 500 or more: two blocks after the warm-up", sorted(blocks))
base = floors[0][1]
peak = max(rss for _, rss in floors)
growth = (peak - base) / base
xs = [b for b, _ in floors]
ys = [rss for _, rss in floors]
mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
print("resident memory's floor in frames %d-%d: %.1f MiB, highest floor later %.1f MiB, growth %.2f%% (limit 2%%), "
      "slope %.1f KiB/frame (limit 40)" % (floors[0][0] - 99, floors[0][0], base / 1024, peak / 1024, 100 * growth, slope))
assert growth < 0.02, growth
assert slope < 40.0, slope
# File descriptors: the same floor in every block (a sample can catch a
# frame's output file while it is being written; a leak raises the floor).
fds = sorted({min(f for _, _, f, _ in blocks[b]) for b in blocks})
assert len(fds) == 1, ("file descriptors changed", [(b, [f for _, _, f, _ in blocks[b]]) for b in sorted(blocks)])

# The MP4 is complete: its index says `frames` frames (reading it back past the
# last one is refused with that count, the last one is served).
mp4 = os.path.join(out, "vtest.mp4")
check = lambda first: subprocess.run([vkmocap, "detect", "--input", mp4, "--start-frame", str(first), "--end-frame",
                                      str(first), "--out", os.path.join(work, "reread")], capture_output=True, text=True)
r = check(frames - 1)
assert r.returncode == 0, r.stderr[-800:]
r = check(frames)
assert r.returncode == 2 and ("%d frame(s)" % frames) in r.stderr, (r.returncode, r.stderr[-800:])
print("soak: %d frames in %.0f s (%.2f s/frame), exit 0, no Vulkan object or descriptor leak" %
      (frames, elapsed, elapsed / frames))
