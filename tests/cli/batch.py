#!/usr/bin/env python3
"""`vkmocap batch` without a cluster: every input into its own folder with
exactly what `vkmocap run` writes; bad inputs fail alone with their error in
the status log and the merge summary; a re-run skips what is complete; two
shards run side by side give the same files, byte for byte, as one process;
a batch stopped by SIGTERM in the middle of an input restarts that input from
scratch; bad command lines are usage errors.
Usage: batch.py VKMOCAP MODEL WORKDIR MAKE_CLIP"""
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from batch_fixture import BAD, GOOD, assert_same_outputs, make_inputs  # noqa: E402

vkmocap, model, work, make_clip = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
listing = make_inputs(work, make_clip)
run_options = ["--smplx", model, "--integration", "optimize"]


def batch(out, *args, check=None):
    r = subprocess.run([vkmocap, "batch", "--inputs", listing, "--out", out, *args, *run_options],
                       capture_output=True, text=True, timeout=900)
    if check is not None:
        assert r.returncode == check, (r.args, r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    return r


def merge(out, expect):
    r = subprocess.run([vkmocap, "batch", "--merge", "--out", out], capture_output=True, text=True, timeout=120)
    assert r.returncode == expect, (r.returncode, r.stdout, r.stderr)
    return json.load(open(os.path.join(out, "_batch", "summary.json"))), r.stdout


def status_lines(out):
    lines = []
    for p in sorted(glob.glob(os.path.join(out, "_batch", "logs", "*.jsonl"))):
        lines += [json.loads(line) for line in open(p)]
    return lines


# One process over all the inputs: the good ones complete, the bad ones fail alone.
single = os.path.join(work, "single")
t = time.time()
r = batch(single, check=1)
single_seconds = time.time() - t
print(r.stdout)
names = [os.path.splitext(n)[0] for n in GOOD]
for n in names:
    assert os.path.isfile(os.path.join(single, "_batch", "done", n + ".json")), n
for n in BAD:
    n = os.path.splitext(n)[0]
    assert not os.path.exists(os.path.join(single, n)), ("a failed input's outputs left behind", n)
lines = status_lines(single)
by_name = {line["name"]: line for line in lines}
assert sorted(by_name) == sorted(names + [os.path.splitext(n)[0] for n in BAD]), sorted(by_name)
assert by_name["broken"]["status"] == "failed" and "broken.mp4" in by_name["broken"]["error"], by_name["broken"]
assert by_name["empty_folder"]["status"] == "failed" and "no images" in by_name["empty_folder"]["error"], by_name["empty_folder"]
assert by_name["messi5"]["frames"] == 1 and by_name["messi5"]["people"] == 1, by_name["messi5"]
assert by_name["walk_a"]["frames"] == 4 and by_name["walk_a"]["people"] >= 2, by_name["walk_a"]
assert by_name["walk_frames"]["frames"] == 3, by_name["walk_frames"]
summary, text = merge(single, 1)
assert (summary["inputs"], summary["complete"], summary["failed"], summary["missing"]) == (7, 5, 2, 0), summary
assert summary["frames"] == 1 + 1 + 4 + 4 + 3, summary
failed = open(os.path.join(single, "_batch", "failed.txt")).read().split()
assert sorted(os.path.basename(p) for p in failed) == sorted(BAD), failed
assert "no images" in text and "vkmocap batch --inputs" in text, text

# An input's folder holds exactly what `vkmocap run` writes for it.
direct = os.path.join(work, "direct")
subprocess.run([vkmocap, "run", "--input", os.path.join(work, "inputs", "walk_a.avi"), "--out",
                os.path.join(direct, "walk_a"), *run_options], check=True, capture_output=True, timeout=600)
assert sorted(os.listdir(direct)) == ["walk_a"]
from batch_fixture import output_files  # noqa: E402
a = {p: h for p, h in output_files(single).items() if p.startswith("walk_a/")}
assert a == output_files(direct), ("batch output differs from run's", sorted(set(a) ^ set(output_files(direct))))

# A re-run skips every complete input (and tries the failed ones again).
t = time.time()
r = batch(single, check=1)
assert r.stdout.count("complete already, skipped") == 5, r.stdout
rerun_seconds = time.time() - t
assert sum(line["status"] == "done" for line in status_lines(single)) == 5

# Two shards side by side: the same files, byte for byte, as one process.
sharded = os.path.join(work, "sharded")
procs = [subprocess.Popen([vkmocap, "batch", "--inputs", listing, "--out", sharded, "--shard", f"{k}/2", *run_options],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) for k in range(2)]
outs = [p.communicate(timeout=900)[0] for p in procs]
assert all(p.returncode in (0, 1) for p in procs), outs
summary, _ = merge(sharded, 1)
assert (summary["complete"], summary["failed"], len(summary["shards"])) == (5, 2, 2), summary
files = assert_same_outputs(single, sharded)

# SIGTERM in the middle of an input: the batch stops (143), the input is
# recorded as cut short and has no marker; the next run starts it from scratch.
stopped = os.path.join(work, "stopped")
p = subprocess.Popen([vkmocap, "batch", "--inputs", listing, "--out", stopped, *run_options],
                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
log = os.path.join(stopped, "_batch", "logs", "walk_a.log")  # the third input
deadline = time.time() + 600
while not (os.path.exists(log) and "1/4" in open(log, errors="replace").read()) and time.time() < deadline:
    time.sleep(0.1)
p.send_signal(signal.SIGTERM)
out = p.communicate(timeout=300)[0]
assert p.returncode == 143, (p.returncode, out)
assert not os.path.exists(os.path.join(stopped, "_batch", "done", "walk_a.json")), "cut-short input marked done"
assert status_lines(stopped)[-1]["status"] == "interrupted", status_lines(stopped)[-1]
summary, _ = merge(stopped, 1)
assert (summary["complete"], summary["missing"]) == (2, 5), summary  # walk_a (cut short) and all after it
assert "interrupted" in json.dumps(summary["incomplete"]), summary["incomplete"]
batch(stopped, check=1)
summary, _ = merge(stopped, 1)
assert (summary["complete"], summary["failed"]) == (5, 2), summary
assert_same_outputs(single, stopped)

# A file name that is not UTF-8 (Linux allows any bytes): run's JSON and the
# batch's records carry it with U+FFFD, and the merge still finds it complete.
odd = os.path.join(work, "odd").encode()
os.makedirs(odd)
shutil.copy(os.path.join(work, "inputs", "messi5.jpg").encode(), odd + b"/caf\xe9.jpg")
r = subprocess.run([vkmocap.encode(), b"batch", b"--inputs", odd, b"--out", odd + b"_out", b"--no-overlay",
                    *[o.encode() for o in run_options]], capture_output=True, timeout=300)
assert r.returncode == 0, r
summary, _ = merge(os.path.join(work, "odd_out"), 0)
assert (summary["complete"], summary["frames"]) == (1, 1), summary

# Bad command lines: usage errors (2) with the reason.
def usage(*args, word):
    r = subprocess.run([vkmocap, "batch", *args], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and word in r.stderr + r.stdout, (args, r.returncode, r.stderr)


usage("--inputs", listing, "--out", os.path.join(work, "u"), "--shard", "3/3", word="less than N")
usage("--inputs", listing, "--out", os.path.join(work, "u"), "--shard", "x", word="K/N")
usage("--inputs", listing, "--out", os.path.join(work, "u"), "--integration", "nope", word="--integration")
usage("--inputs", listing, "--out", os.path.join(work, "u"), "--input", "x.jpg", word="the batch's to set")
usage("--inputs", os.path.join(work, "no_such_list.txt"), "--out", os.path.join(work, "u"), word="no such list")
usage("--merge", "--out", work, word="not a batch's output folder")
# Run options that fail every input the same way stop the batch at the first.
r = subprocess.run([vkmocap, "batch", "--inputs", listing, "--out", os.path.join(work, "cp"), "--smplx", model],
                   capture_output=True, text=True, timeout=120)
assert r.returncode == 2 and "needs the body and hand modules" in r.stderr and r.stdout.count("FAILED") == 1, r
os.makedirs(os.path.join(work, "no_inputs"))
usage("--inputs", os.path.join(work, "no_inputs"), "--out", os.path.join(work, "u"), word="holds no images")
print(f"batch: {files} files identical across 1 process, 2 shards and a stopped-and-resumed run; "
      f"one process {single_seconds:.1f} s, re-run (all complete) {rerun_seconds:.1f} s")
