#!/usr/bin/env python3
"""`vkmocap wrist apply` round trip: a batch of bodies in, the same keys out with
only the shoulders, elbows and wrists of the arms that have a target changed
(NaN targets leave an arm alone); bad inputs are errors naming the file and key.
Usage: wrist_apply.py VKMOCAP WEIGHTS MODEL WORKDIR"""
import os
import subprocess
import sys

import numpy as np

vkmocap, weights, model, work = sys.argv[1:5]
os.makedirs(work, exist_ok=True)
rng = np.random.default_rng(3)
B = 3
body_pose = (rng.uniform(-0.2, 0.2, (B, 63))).astype(np.float32)
inputs = {
    "global_orient": np.tile(np.array([np.pi, 0, 0], np.float32), (B, 1)),
    "body_pose": body_pose,
    "betas": np.zeros((B, 10), np.float32),
    "camera": np.tile(np.array([0.9, 0.0, 0.1], np.float32), (B, 1)),  # crop units: x = s X + t
    "wrist_target": rng.uniform(-0.6, 0.6, (B, 2, 2)).astype(np.float32),
}
inputs["wrist_target"][1, 0] = np.nan  # body 1: leave the left arm
src, dst = os.path.join(work, "in.npz"), os.path.join(work, "out.npz")
np.savez(src, **inputs)


def run(*args):
    return subprocess.run([vkmocap, "wrist", "apply", "--smplx", model, *args], capture_output=True, text=True)


r = run("--weights", weights, "--input", src, "--out", dst)
assert r.returncode == 0, r.stderr
out = np.load(dst)
assert sorted(out.files) == sorted(inputs), out.files
for k in ("global_orient", "betas", "camera"):
    assert np.array_equal(out[k], inputs[k]), k
assert np.isnan(out["wrist_target"][1, 0]).all()
# SMPL-X joints (1-based in body_pose): shoulders 16/17, elbows 18/19, wrists 20/21.
left, right = [16, 18, 20], [17, 19, 21]
changed = np.abs(out["body_pose"] - body_pose).reshape(B, 21, 3).max(axis=2) > 1e-6
for b in range(B):
    moved = set(np.flatnonzero(changed[b]) + 1)
    allowed = set(right) | (set() if b == 1 else set(left))
    assert moved <= allowed, (b, moved)
    assert set(right) & moved, (b, moved)  # the right arm has a target
    if b == 1:
        assert not set(left) & moved, moved

# Bad inputs: named errors, exit 1, nothing written.
bad = dict(inputs)
del bad["camera"]
np.savez(os.path.join(work, "no_camera.npz"), **bad)
bad = dict(inputs, wrist_target=inputs["wrist_target"][:, 0])
np.savez(os.path.join(work, "flat_target.npz"), **bad)
for name, words in (("no_camera.npz", "'camera'"), ("flat_target.npz", "'wrist_target' must have shape (3, 2, 2)")):
    path = os.path.join(work, name)
    result = os.path.join(work, "not_written.npz")
    r = run("--weights", weights, "--input", path, "--out", result)
    assert r.returncode == 1 and words in r.stderr and path in r.stderr, (name, r.returncode, r.stderr)
    assert not os.path.exists(result), name
r = run("--weights", os.path.join(work, "missing.npz"), "--input", src, "--out", dst)
assert r.returncode == 1 and "wrist train" in r.stderr, r.stderr

# `wrist evaluate --per-arm`: one row per arm of the given bodies, the summary's cases in it.
csv = os.path.join(work, "per_arm.csv")
r = subprocess.run([vkmocap, "wrist", "evaluate", "--smplx", model, "--weights", weights, "--poses", src,
                    "--per-arm", csv], capture_output=True, text=True)
assert r.returncode == 0, r.stderr
rows = [line.split(",") for line in open(csv).read().splitlines()]
assert rows[0][:2] == ["side", "case"] and rows[0][-3:] == ["copy_paste", "fm_wi", "optimisation"], rows[0]
assert sorted(row[0] for row in rows[1:]) == ["left"] * B + ["right"] * B, rows
assert all(len(row) == len(rows[0]) for row in rows), rows
mean_before = np.mean([float(row[-3]) for row in rows[1:] if row[0] == "right"])
assert f"copy-paste mean {mean_before:.3f}" in r.stdout, (mean_before, r.stdout)
print("wrist apply: round trip and bad inputs as expected; evaluate writes its rows")
