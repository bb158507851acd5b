"""What the batch tests share: a small collection of inputs (two photos, two
4-frame clips and a folder of 3 frames cut from opencv-doc's vtest.avi, an
undecodable "video" and an empty folder) and the comparison of two batch
output folders file by file."""
import hashlib
import os
import shutil
import subprocess

DATA = "/usr/share/doc/opencv-doc/examples/data"
GOOD = ["messi5.jpg", "basketball1.png", "walk_a.avi", "walk_b.avi", "walk_frames"]
BAD = ["broken.mp4", "empty_folder"]


def make_inputs(work, make_clip):
    """The inputs in WORK/inputs and a list file naming them (relative paths)."""
    inputs = os.path.join(work, "inputs")
    shutil.rmtree(inputs, ignore_errors=True)
    os.makedirs(inputs)
    for photo in ("messi5.jpg", "basketball1.png"):
        shutil.copy(os.path.join(DATA, photo), inputs)
    video = os.path.join(DATA, "vtest.avi")
    for args in ((0, 4, "walk_a.avi"), (300, 4, "walk_b.avi"), (500, 3, "walk_frames")):
        subprocess.run([make_clip, video, str(args[0]), str(args[1]), os.path.join(inputs, args[2])], check=True)
    with open(os.path.join(inputs, "broken.mp4"), "wb") as f:
        f.write(b"\x00\x00\x00\x18ftypmp42" + os.urandom(4096))
    os.makedirs(os.path.join(inputs, "empty_folder"))
    listing = os.path.join(work, "inputs.txt")
    with open(listing, "w") as f:
        f.write("# the batch tests' inputs\n" + "".join(f"inputs/{n}\n" for n in GOOD + BAD))
    return listing


def output_files(out):
    """{name/relative path: sha256} of every input's outputs (the batch's own _batch/ left out)."""
    files = {}
    for name in sorted(os.listdir(out)):
        if name.startswith("_"):
            continue
        root = os.path.join(out, name)
        for folder, _, names in os.walk(root):
            for n in names:
                p = os.path.join(folder, n)
                with open(p, "rb") as f:
                    files[os.path.relpath(p, out)] = hashlib.sha256(f.read()).hexdigest()
    return files


def assert_same_outputs(a, b):
    fa, fb = output_files(a), output_files(b)
    assert sorted(fa) == sorted(fb), ("different files", sorted(set(fa) ^ set(fb)))
    differ = [p for p in fa if fa[p] != fb[p]]
    assert not differ, ("files that differ byte for byte", differ)
    return len(fa)
