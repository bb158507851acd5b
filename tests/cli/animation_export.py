#!/usr/bin/python3
"""Animation export through the CLI, checked by the tools users load the files
with: 12 frames of vtest.avi (built-in detection, FM-OPT, default smoothing)
run with --export glb,bvh,fbx. Every .glb passes the Khronos glTF validator
with no errors (and no warnings); Blender (headless) imports the .glb, the
.bvh and the .fbx of every person, and its armature's bone heads at every
frame equal the SMPL-X joints of the exported motion (the track's mean shape,
each frame's pose, transl; evaluated by `vkmocap smplx eval`, the forward
pass equal to the smplx package) after the documented transform
(x, -y, -z), to within 1 cm. A folder of frames with a face big enough for
the face stage gives expression morph targets. Bad inputs: clear messages,
exit codes, nothing half-written.
Usage: animation_export.py VKMOCAP MODEL WORKDIR TOOLS_DIR
(TOOLS_DIR, or $VKMOCAP_TEST_TOOLS, holds node_modules/gltf-validator;
Blender is `blender` on the PATH. Without them the test is skipped (exit 77) unless
VKMOCAP_REQUIRE_TEST_TOOLS=1, which the test command sets.)"""
import glob
import json
import os
import shutil
import subprocess
import sys

import numpy as np

vkmocap, model, work, tools = sys.argv[1:5]
tools = os.environ.get("VKMOCAP_TEST_TOOLS", tools)  # the test command's (one copy for both builds)
here = os.path.dirname(os.path.abspath(__file__))
samples = "/usr/share/doc/opencv-doc/examples/data"
validator_env = dict(os.environ, NODE_PATH=os.path.join(tools, "node_modules"))
have_validator = os.path.isdir(os.path.join(tools, "node_modules", "gltf-validator"))
have_blender = shutil.which("blender") is not None
if not (have_validator and have_blender):
    missing = [n for n, ok in (("gltf-validator (npm)", have_validator), ("blender", have_blender)) if not ok]
    print("missing test tools:", ", ".join(missing), "(scripts/test.sh installs them)")
    sys.exit(1 if os.environ.get("VKMOCAP_REQUIRE_TEST_TOOLS") == "1" else 77)
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


def run(*args, code=0, env=None):
    r = subprocess.run([vkmocap] + list(args), capture_output=True, text=True, env=env)
    assert r.returncode == code, (args, r.returncode, r.stdout[-800:], r.stderr[-1500:])
    return r


def validate(paths):
    r = subprocess.run(["node", os.path.join(here, "validate_gltf.js")] + paths, capture_output=True, text=True,
                       env=validator_env)
    print(r.stdout.strip())
    assert r.returncode == 0, r.stdout + r.stderr
    for line in r.stdout.splitlines():
        assert ": 0 errors, 0 warnings" in line, line


def blender_heads(fps, paths):
    out = os.path.join(work, "blender_%d.json" % len(glob.glob(os.path.join(work, "blender_*.json"))))
    r = subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                        os.path.join(here, "blender_joints.py"), "--", str(fps), out] + paths,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    return json.load(open(out))


# The SMPL-X joint names in model order (the bones' names).
names = ("pelvis left_hip right_hip spine1 left_knee right_knee spine2 left_ankle right_ankle spine3 left_foot "
         "right_foot neck left_collar right_collar head left_shoulder right_shoulder left_elbow right_elbow left_wrist "
         "right_wrist jaw left_eye_smplhf right_eye_smplhf").split()
for side in ("left", "right"):
    names += ["%s_%s%d" % (side, finger, k) for finger in ("index", "middle", "pinky", "ring", "thumb") for k in (1, 2, 3)]
E = np.diag([1.0, -1.0, -1.0])


def reference_joints(tracks, m, tag):
    """The exported motion's joints (55, export frame) per row of the track, by `vkmocap smplx eval`."""
    n = int(m.sum())
    case = {k: tracks[k][m].astype(np.float64) for k in
            ("global_orient", "body_pose", "left_hand_pose", "right_hand_pose", "jaw_pose", "expression", "transl")}
    case["betas"] = np.repeat(tracks["betas"][m].astype(np.float64).mean(0, keepdims=True), n, axis=0)
    case["leye_pose"] = np.zeros((n, 3))
    case["reye_pose"] = np.zeros((n, 3))
    case["options"] = np.bytes_(json.dumps({"use_pca": False, "flat_hand_mean": False}))
    path = os.path.join(work, "case_%s.npz" % tag)
    np.savez(path, **case)
    out = os.path.join(work, "joints_%s.npz" % tag)
    run("smplx", "eval", "--model", model, "--params", path, "--out", out)
    joints = np.load(out)["joints"][:, :55]  # transl included
    return joints @ E.T


# 1. A short clip, exported in all three formats.
clip = os.path.join(work, "clip")
r = run("run", "--input", os.path.join(samples, "vtest.avi"), "--end-frame", "11", "--integration", "optimize",
        "--no-overlay", "--smplx", model, "--out", clip, "--export", "glb,bvh,fbx", "--save-mesh")
print(r.stderr.strip().splitlines()[-6:])
tracks = np.load(os.path.join(clip, "vtest_tracks.npz"))
fps = float(tracks["fps"])
assert fps == 10.0, fps
people = sorted(set(tracks["person_id"].tolist()))
exported = [p for p in people if (tracks["person_id"] == p).sum() >= 2]
assert len(exported) >= 3, people
for p in exported:
    for ext in ("glb", "bvh", "fbx"):
        assert os.path.isfile(os.path.join(clip, "vtest_person%d.%s" % (p, ext))), (p, ext)
assert not glob.glob(os.path.join(clip, "*partial*")), glob.glob(os.path.join(clip, "*partial*"))
validate(sorted(glob.glob(os.path.join(clip, "*.glb"))))

files = [os.path.join(clip, "vtest_person%d.%s" % (p, ext)) for p in exported for ext in ("glb", "bvh", "fbx")]
heads = blender_heads(fps, files)
worst = {"glb": 0.0, "bvh": 0.0, "fbx": 0.0}
shape_gap = 0.0
for p in exported:
    m = tracks["person_id"] == p
    frames = tracks["frame"][m]
    reference = reference_joints(tracks, m, str(p))
    # vkmocap's own joints of these frames (the per-track file) at the skeleton joints they include.
    mapped = {1: 12, 2: 17, 3: 19, 4: 21, 5: 16, 6: 18, 7: 20, 8: 0, 9: 2, 10: 5, 11: 8, 12: 1, 13: 4, 14: 7}
    for hand, first in ((25, (20, 37, 38, 39, None, 25, 26, 27, None, 28, 29, 30, None, 34, 35, 36, None, 31, 32, 33)),
                        (46, (21, 52, 53, 54, None, 40, 41, 42, None, 43, 44, 45, None, 49, 50, 51, None, 46, 47, 48))):
        for i, j in enumerate(first):
            if j is not None:
                mapped[hand + i] = j
    run_joints = tracks["joints_3d"][m] + tracks["transl"][m][:, None, :]
    for k, j in mapped.items():
        shape_gap = max(shape_gap, float(np.abs((run_joints[:, k] @ E.T) - reference[:, j]).max()))
    for ext in ("glb", "bvh", "fbx"):
        h = heads[os.path.join(clip, "vtest_person%d.%s" % (p, ext))]
        assert h["meshes"] if ext != "bvh" else True, (p, ext, h["meshes"])
        # Scene frames: the .glb and .fbx keep the video's frame numbers; a BVH starts at scene frame 1.
        offset = 1 - int(frames[0]) if ext == "bvh" else 0
        checked = 0
        for row, f in enumerate(frames):
            scene_frame = str(int(f) + offset)
            assert scene_frame in h["frames"], (p, ext, f, h["first"], h["last"])
            got = h["frames"][scene_frame]
            for j, name in enumerate(names):
                d = float(np.linalg.norm(np.array(got[name]) - reference[row, j]))
                worst[ext] = max(worst[ext], d)
                assert d < 0.01, (p, ext, int(f), name, got[name], reference[row, j].tolist())
            checked += 1
        assert checked == len(frames)
print("Blender bone heads vs vkmocap's SMPL-X joints of the exported motion, worst over %d people, all frames, "
      "55 joints: glb %.2f mm, bvh %.2f mm, fbx %.2f mm" % (len(exported), worst["glb"] * 1e3, worst["bvh"] * 1e3,
                                                             worst["fbx"] * 1e3))
print("the exported skeleton vs the per-track file's joints_3d + transl (body and hand joints): %.2f mm" % (shape_gap * 1e3))
assert shape_gap < 0.01, shape_gap  # the per-track file holds the track's one shape too

# --save-mesh writes the same frame: metres, y up; the mesh holds the exported skeleton.
for p in exported[:2]:
    m = tracks["person_id"] == p
    f = int(tracks["frame"][m][3])
    v = np.array([[float(x) for x in line.split()[1:4]] for line in
                  open(os.path.join(clip, "mesh", "vtest_%06d_person%d.obj" % (f, p))) if line.startswith("v ")])
    joints = reference_joints(tracks, m, "mesh%d" % p)[3]
    assert 1.0 < v[:, 1].max() - v[:, 1].min() < 2.3, v[:, 1].ptp()  # a person's height, upright
    assert (joints.min(0) > v.min(0) - 0.02).all() and (joints.max(0) < v.max(0) + 0.02).all(), (joints, v.min(0), v.max(0))
    assert joints[15, 1] > joints[0, 1] + 0.3  # head above pelvis: y up

# `vkmocap export` from the finished run equals what --export wrote.
again = os.path.join(work, "again")
run("export", os.path.join(clip, "vtest_tracks.npz"), "--smplx", model, "--format", "glb,bvh", "--out", again)
for p in exported:
    for ext in ("glb", "bvh"):
        a = open(os.path.join(clip, "vtest_person%d.%s" % (p, ext)), "rb").read()
        b = open(os.path.join(again, "vtest_person%d.%s" % (p, ext)), "rb").read()
        assert a == b, (p, ext)

# 2. A folder of frames with a big face: expressions become morph targets, animated.
faces = os.path.join(work, "faces")
os.makedirs(faces)
for k in range(3):
    shutil.copy(os.path.join(samples, "messi5.jpg"), os.path.join(faces, "frame%d.jpg" % k))
face_out = os.path.join(work, "face_out")
run("run", "--input", faces, "--integration", "optimize", "--no-overlay", "--smplx", model, "--out", face_out,
    "--export", "glb")
ft = np.load(os.path.join(face_out, "faces_tracks.npz"))
assert np.abs(ft["expression"]).max() > 0.01, ft["expression"]
glbs = sorted(glob.glob(os.path.join(face_out, "*.glb")))
assert glbs
validate(glbs)
raw = open(glbs[0], "rb").read()
doc = json.loads(raw[20:20 + int.from_bytes(raw[12:16], "little")])
prim = doc["meshes"][0]["primitives"][0]
assert len(prim["targets"]) == 10 and doc["meshes"][0]["extras"]["targetNames"][0] == "expression0"
assert any(c["target"]["path"] == "weights" for c in doc["animations"][0]["channels"])

# 3. Bad inputs.
bad = os.path.join(work, "bad")
os.makedirs(bad)
r = run("export", os.path.join(bad, "missing_tracks.npz"), code=1)
assert "missing_tracks.npz" in r.stderr, r.stderr
r = run("export", os.path.join(clip, "vtest_tracks.npz"), "--format", "obj", "--smplx", model, code=2)
assert "unknown export format 'obj'" in r.stderr, r.stderr
blocker = os.path.join(bad, "a_file")
open(blocker, "w").write("x")
r = run("export", os.path.join(clip, "vtest_tracks.npz"), "--smplx", model, "--out", blocker, code=2)
assert "is a file, not a folder" in r.stderr, r.stderr
# A track of one frame is no motion: one person seen once is nothing to export.
one = {k: tracks[k] for k in tracks.files}
first = (tracks["person_id"] == people[0]) & (tracks["frame"] == tracks["frame"][tracks["person_id"] == people[0]][0])
for k in tracks.files:
    if k != "fps":
        one[k] = tracks[k][first]
np.savez(os.path.join(bad, "one_tracks.npz"), **one)
r = run("export", os.path.join(bad, "one_tracks.npz"), "--smplx", model, code=1)
assert "skipped: seen in 1 frame" in r.stderr and "nothing to export" in r.stderr, r.stderr
assert not glob.glob(os.path.join(bad, "one_person*")), os.listdir(bad)
# Another body model than the run's (the golden synthetic SMPL-X, where the shared data is).
golden_model = os.path.join(here, "..", "..", "..", "shared", "golden", "smplx", "SMPLX_NEUTRAL.npz")
if os.path.exists(golden_model):
    r = run("export", os.path.join(clip, "vtest_tracks.npz"), "--smplx", golden_model, "--out",
            os.path.join(bad, "m"), code=1)
    assert "give the --smplx model the run used" in r.stderr, r.stderr
    assert not glob.glob(os.path.join(bad, "m", "*")), os.listdir(os.path.join(bad, "m"))
# --export on a lone image, or with --independent-frames: a usage error before any work.
r = run("run", "--input", os.path.join(samples, "messi5.jpg"), "--export", "glb", "--out", os.path.join(bad, "img"),
        code=2)
assert "--export needs a video or a folder" in r.stderr, r.stderr
# No one in the video: --export says so and fails.
empty = os.path.join(bad, "empty_frames")
os.makedirs(empty)
import PIL.Image
for k in range(2):
    PIL.Image.new("RGB", (64, 48), (40, 40, 40)).save(os.path.join(empty, "f%d.png" % k))
r = run("run", "--input", empty, "--integration", "optimize", "--no-overlay", "--smplx", model, "--out",
        os.path.join(bad, "nobody"), "--export", "glb", code=1)
assert "nothing to export" in r.stderr, r.stderr
# Without Blender, FBX is skipped with a message, not an error.
env = dict(os.environ, VKMOCAP_BLENDER="/nonexistent/blender")
r = run("export", os.path.join(clip, "vtest_tracks.npz"), "--smplx", model, "--format", "fbx", "--out",
        os.path.join(bad, "nofbx"), env=env)
assert "FBX skipped: Blender is not installed" in r.stderr, r.stderr
assert not glob.glob(os.path.join(bad, "nofbx", "*.fbx")) and not glob.glob(os.path.join(bad, "nofbx", "*partial*"))
print("animation export: ok")
