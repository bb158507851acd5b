#!/usr/bin/env python3
"""The face stage on MediaPipe's 468-point face mesh, through the CLI: `detect`
writes the mesh beside the OpenPose points (face_mesh_keypoints_2d, the
iBUG points being mesh points); `run` on that JSON fits the 468 points, on
the same JSON without them the 68, and without the canonical mesh file the
68; a mesh of the wrong length and a damaged mesh file are errors naming the
file (exit 1). Usage: face_mesh.py VKMOCAP MODEL MEDIAPIPE_DIR WORKDIR"""
import json
import os
import shutil
import subprocess
import sys

vkmocap, model, mediapipe, work = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
photo = "/usr/share/doc/opencv-doc/examples/data/messi5.jpg"
r = subprocess.run([vkmocap, "detect", "--input", photo, "--models", mediapipe, "--out", f"{work}/detect"],
                   capture_output=True, text=True)
assert r.returncode == 0, r.stderr
keypoints = f"{work}/detect/messi5_keypoints.json"
doc = json.load(open(keypoints))
person = doc["people"][0]
mesh = person["face_mesh_keypoints_2d"]
assert len(mesh) == 3 * 468, len(mesh)
# iBUG point 30 (the nose tip) is mesh point 4; 8 (the chin) is 152.
face = person["face_keypoints_2d"]
for ibug, vertex in ((30, 4), (8, 152)):
    assert face[3 * ibug:3 * ibug + 2] == mesh[3 * vertex:3 * vertex + 2], (ibug, face[3 * ibug:3 * ibug + 3])


def run(name, keypoints_file, models=mediapipe):
    out = f"{work}/{name}"
    r = subprocess.run([vkmocap, "run", "--input", photo, "--keypoints", keypoints_file, "--smplx", model,
                        "--models", models, "--integration", "optimize", "--no-overlay", "--out", out],
                       capture_output=True, text=True)
    return r, (json.load(open(f"{out}/messi5.json"))["people"][0]["face"] if r.returncode == 0 else None)


r, f = run("mesh", keypoints)
assert r.returncode == 0, r.stderr
assert f["status"] == "fitted" and f["points"] == 468 and f["source"] == "face_mesh" and 0 < f["error_px"] < 4, f
del person["face_mesh_keypoints_2d"]
json.dump(doc, open(f"{work}/no_mesh.json", "w"))
r, f = run("no_mesh", f"{work}/no_mesh.json")
assert r.returncode == 0, r.stderr
assert f["status"] == "fitted" and 30 <= f["points"] <= 68 and f["source"] == "openpose", f
r, f = run("no_mesh_file", keypoints, models=f"{work}/nowhere")
assert r.returncode == 0, r.stderr
assert f["points"] <= 68, f
person["face_mesh_keypoints_2d"] = mesh[:-3]
json.dump(doc, open(f"{work}/short_mesh.json", "w"))
r, _ = run("short_mesh", f"{work}/short_mesh.json")
assert r.returncode == 1 and "short_mesh.json" in r.stderr and "face_mesh_keypoints_2d" in r.stderr, (r.returncode, r.stderr)
# A value that is not a number (nlohmann's own type error named no file before).
person["face_mesh_keypoints_2d"] = ["x"] + mesh[1:]
json.dump(doc, open(f"{work}/text_mesh.json", "w"))
r, _ = run("text_mesh", f"{work}/text_mesh.json")
assert r.returncode == 1 and "text_mesh.json" in r.stderr and "must hold 1404 numbers" in r.stderr, (r.returncode, r.stderr)
os.makedirs(f"{work}/bad_models")
data = open(f"{mediapipe}/geometry_pipeline_metadata_landmarks.binarypb", "rb").read()
open(f"{work}/bad_models/geometry_pipeline_metadata_landmarks.binarypb", "wb").write(data[:len(data) // 3])
r, _ = run("bad_mesh_file", keypoints, models=f"{work}/bad_models")
assert r.returncode == 1 and "bad_models/geometry_pipeline_metadata_landmarks.binarypb" in r.stderr, (r.returncode, r.stderr)
print("face mesh: detected, written, fitted (468 points), fallbacks and errors as expected")
