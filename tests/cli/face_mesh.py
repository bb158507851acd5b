#!/usr/bin/env python3
"""The face stage on MediaPipe's 468-point face mesh, through the CLI: `detect`
writes the mesh beside the OpenPose points (face_mesh_keypoints_2d, the
iBUG points being mesh points); `run` on that JSON fits the 468 points, on
the same JSON without them the 68, and without the canonical mesh file the
68; a mesh of the wrong length and a damaged mesh file are errors naming the
file (exit 1). The irises (iris_keypoints_2d, face_landmark_with_attention)
turn the eyes (leye_pose, reye_pose); without them the eyes stay at rest and
the result says so; --face-model face_landmark gives no irises. Usage: face_mesh.py VKMOCAP MODEL MEDIAPIPE_DIR WORKDIR"""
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
    result = json.load(open(f"{out}/messi5.json"))["people"][0] if r.returncode == 0 else None
    global eyes
    eyes = (result["smplx"]["leye_pose"], result["smplx"]["reye_pose"]) if result else None
    return r, (result["face"] if result else None)


iris = person["iris_keypoints_2d"]
assert len(iris) == 3 * 10, len(iris)
# Each iris centre lies between its eye's corners (the right eye's 33 and 133, the left's 362 and 263).
for centre, (a, b) in ((iris[0], (33, 133)), (iris[15], (362, 263))):
    assert min(mesh[3 * a], mesh[3 * b]) < centre < max(mesh[3 * a], mesh[3 * b]), (centre, mesh[3 * a], mesh[3 * b])
r, f = run("mesh", keypoints)
assert r.returncode == 0, r.stderr
assert f["status"] == "fitted" and f["points"] == 468 and f["source"] == "face_mesh" and 0 < f["error_px"] < 4, f
assert f["eyes"] == "fitted" and 0 <= f["eye_error_px"] < 2, f
assert any(abs(v) > 1e-3 for v in eyes[0] + eyes[1]) and eyes[0][2] == 0 and eyes[1][2] == 0, eyes
del person["iris_keypoints_2d"]
json.dump(doc, open(f"{work}/no_iris.json", "w"))
r, f = run("no_iris", f"{work}/no_iris.json")
assert r.returncode == 0, r.stderr
assert f["status"] == "fitted" and f["eyes"].startswith("no iris points") and f["eye_error_px"] == -1, f
assert eyes == ([0, 0, 0], [0, 0, 0]), eyes
person["iris_keypoints_2d"] = iris[:-3]
json.dump(doc, open(f"{work}/short_iris.json", "w"))
r, _ = run("short_iris", f"{work}/short_iris.json")
assert r.returncode == 1 and "short_iris.json" in r.stderr and "iris_keypoints_2d" in r.stderr, (r.returncode, r.stderr)
del person["iris_keypoints_2d"]
r = subprocess.run([vkmocap, "detect", "--input", photo, "--models", mediapipe, "--face-model", "face_landmark",
                    "--no-overlay", "--out", f"{work}/plain"], capture_output=True, text=True)
assert r.returncode == 0, r.stderr
plain = json.load(open(f"{work}/plain/messi5_keypoints.json"))["people"][0]
assert "iris_keypoints_2d" not in plain and len(plain["face_mesh_keypoints_2d"]) == 3 * 468, plain.keys()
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
print("face mesh: detected, written, fitted (468 points, eyes from the irises), fallbacks and errors as expected")
