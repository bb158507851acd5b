#!/usr/bin/env python3
"""The CLI's contract on bad inputs, as a new user would try it: exit 0 only
when every requested frame was processed; 1 with a message naming the input
when nothing could be decoded or a video ended early; 2 with the frame count
for a range that is negative, inverted or past the end, and for an --out that
is a file. Usage: contract.py VKMOCAP MODEL WORKDIR"""
import json
import os
import subprocess
import sys

vkmocap, model, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
data = "/usr/share/doc/opencv-doc/examples/data"
video = os.path.join(data, "vtest.avi")
boxes = os.path.join(work, "no_people.json")
json.dump({"body_bbox_list": [], "hand_bbox_list": []}, open(boxes, "w"))


def run(*args, out=None):
    cmd = [vkmocap, "run", "--integration", "optimize", "--smplx", model, "--boxes", boxes, "--no-overlay",
           "--out", out or os.path.join(work, "out"), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def expect(result, code, *words):
    assert result.returncode == code, (result.args, result.returncode, result.stderr[-800:])
    for w in words:
        assert w in result.stderr, (result.args, w, result.stderr[-800:])


empty = os.path.join(work, "empty.jpg")
open(empty, "wb").close()
text = os.path.join(work, "text.png")
open(text, "w").write("this is not a picture\n")
expect(run("--input", empty), 1, empty, "no frame could be decoded")
expect(run("--input", text), 1, text, "no frame could be decoded")
expect(run("--input", video, "--start-frame", "1000"), 2, "795 frame(s)", "past the end")
expect(run("--input", video, "--start-frame", "5", "--end-frame", "2"), 2, "5..2", "empty")
expect(run("--input", video, "--start-frame", "-5", "--end-frame", "-1"), 2, "negative")
expect(run("--input", video, "--end-frame", "-3"), 2, "negative")
expect(run("--input", "webcam:x"), 2, "webcam:N")

# A bad command line is a usage error (2), whatever the parser's own code; --help is a success.
bare = lambda *a: subprocess.run([vkmocap, *a], capture_output=True, text=True, timeout=60)
expect(bare("run", "--out", os.path.join(work, "o")), 2, "--input is required")
expect(bare("run", "--input", video, "--no-such-option"), 2, "--no-such-option")
expect(bare("frobnicate"), 2)
expect(bare("detect", "--input", video, "--max-batch", "0"), 2, "--max-batch")
expect(bare("run", "--help"), 0)

# A video cut to 100 KB: the frames it holds are written, and the exit code says it ended early.
cut = os.path.join(work, "cut.avi")
with open(video, "rb") as f, open(cut, "wb") as g:
    g.write(f.read(100 * 1024))
r = run("--input", cut, out=os.path.join(work, "cut_out"))
expect(r, 1, cut, "ended after", "frame(s) written")
assert any(n.endswith(".json") for n in os.listdir(os.path.join(work, "cut_out"))), "no frame written"

# --out naming a regular file: a plain message, no stack of library text.
not_a_folder = os.path.join(work, "a_file")
open(not_a_folder, "w").write("x")
expect(run("--input", os.path.join(data, "messi5.jpg"), out=not_a_folder), 2, "is a file, not a folder")

# Every checkpoint argument is looked at before any work, and every problem told at once.
garbage = os.path.join(work, "garbage.pt")
open(garbage, "wb").write(os.urandom(256).replace(b"PK", b"pk").lstrip(b"\x80") or b"x")
r = subprocess.run([vkmocap, "run", "--smplx", model, "--boxes", boxes, "--input", os.path.join(data, "messi5.jpg"), "--body-checkpoint",
                    garbage, "--hand-checkpoint", os.path.join(work, "missing.pth"), "--hand-mean",
                    os.path.join(work, "missing.pkl"), "--out", os.path.join(work, "out")], capture_output=True, text=True)
expect(r, 1, garbage + ": not a PyTorch checkpoint", "missing.pth: no such file", "missing.pkl: no such file")

# And the ordinary case: a range inside the video, exit 0.
expect(run("--input", video, "--start-frame", "3", "--end-frame", "4", out=os.path.join(work, "ok")), 0)
print("CLI contract: every case as specified")

# Ctrl-C / SIGTERM during a video: the frame in hand is finished, every writer
# closed (the MP4 has its index and decodes), no partial file is left, and the
# exit code is 128 + the signal.
import shutil
import signal
import time

for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
    out = os.path.join(work, "interrupted_%d" % code)
    shutil.rmtree(out, ignore_errors=True)  # the wait below counts this run's frames only
    proc = subprocess.Popen([vkmocap, "run", "--integration", "optimize", "--smplx", model, "--boxes", boxes, "--input", video,
                             "--end-frame", "700", "--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline:
        done = [n for n in os.listdir(os.path.join(out, "overlay"))] if os.path.isdir(os.path.join(out, "overlay")) else []
        if len([n for n in done if ".partial" not in n]) >= 5:
            break
        time.sleep(0.2)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, (code, proc.returncode, err[-500:])
    assert "interrupted" in err and "frame(s)" in err, err[-500:]
    left = [n for root, _, names in os.walk(out) for n in names if ".partial" in n]
    assert not left, left
    mp4 = os.path.join(out, "vtest.mp4")
    assert os.path.getsize(mp4) > 0
    # The MP4 decodes: vkmocap reads it back through OpenCV's FFmpeg decoder.
    r = run("--input", mp4, "--end-frame", "1", out=os.path.join(work, "reread_%d" % code))
    expect(r, 0)
print("CLI contract: interrupts leave complete files")
