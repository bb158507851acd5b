#!/usr/bin/env python3
"""`vkmocap batch` as a Slurm job array on a real one-node cluster started
for the test (slurm_cluster.py): the project's array script over 6 inputs in
3 tasks, one task requeued (`scontrol requeue`) in the middle of an input,
the project's merge script as a dependent job (afterany). The merged outputs
must equal one `vkmocap batch` process's, file for file and byte for byte,
with nothing missing or done twice; the undecodable input fails alone.
Usage: slurm_batch.py VKMOCAP MODEL WORKDIR MAKE_CLIP SLURM_SCRIPTS
Exit 77 (skipped) without slurm-wlm and munge or without root, unless
VKMOCAP_REQUIRE_TEST_TOOLS is set (the test command sets it)."""
import json
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from batch_fixture import GOOD, assert_same_outputs, make_inputs  # noqa: E402
from slurm_cluster import SlurmCluster  # noqa: E402

vkmocap, model, work, make_clip, scripts = sys.argv[1:6]
vkmocap, model = os.path.abspath(vkmocap), os.path.abspath(model)
required = bool(os.environ.get("VKMOCAP_REQUIRE_TEST_TOOLS"))
missing = [t for t in ("munged", "slurmctld", "slurmd", "sbatch", "scontrol", "squeue") if not shutil.which(t)]
if missing or os.geteuid() != 0:
    why = f"missing {' '.join(missing)} (apt-get install slurm-wlm munge)" if missing else "not root"
    print(f"slurm_batch: {why}; {'failing' if required else 'skipped'}")
    sys.exit(1 if required else 77)

shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
make_inputs(work, make_clip)
listing = os.path.join(work, "slurm_inputs.txt")
names = [os.path.splitext(n)[0] for n in GOOD]
with open(listing, "w") as f:
    f.write("".join(f"inputs/{n}\n" for n in GOOD + ["broken.mp4"]))
run_options = ["--smplx", model, "--integration", "optimize"]

# The reference: one process over the same inputs.
single = os.path.join(work, "single")
r = subprocess.run([vkmocap, "batch", "--inputs", listing, "--out", single, *run_options],
                   capture_output=True, text=True, timeout=900)
assert r.returncode == 1 and r.stdout.count(": done,") == 5, (r.returncode, r.stdout, r.stderr)

out = os.path.join(work, "array")
with SlurmCluster() as cluster:
    env_args = [f"--export=ALL,VKMOCAP={vkmocap}", f"--chdir={os.getcwd()}"]
    t0 = time.time()
    jid = cluster.run("sbatch", "--parsable", "--array=0-2", *env_args, f"--output={work}/task-%A_%a.out",
                      os.path.join(scripts, "vkmocap_array.sbatch"), listing, out, *run_options).stdout.strip()
    merge_id = cluster.run("sbatch", "--parsable", f"--dependency=afterany:{jid}", *env_args,
                           f"--output={work}/merge-%j.out", os.path.join(scripts, "vkmocap_merge.sbatch"),
                           out).stdout.strip()
    # Task 2 takes inputs 2 and 5 (walk_a, broken): requeue it once walk_a has a frame done.
    log = os.path.join(out, "_batch", "logs", "walk_a.log")
    deadline = time.time() + 600
    while not (os.path.exists(log) and "1/4" in open(log, errors="replace").read()):
        assert time.time() < deadline, ("walk_a never started", cluster.jobs(), cluster.logs())
        time.sleep(0.1)
    cluster.run("scontrol", "requeue", f"{jid}_2")
    # A requeued job waits (BeginTime, about 2 minutes) before it may start again: let it start now.
    task_out = f"{work}/task-{jid}_2.out"
    while "restart 1" not in open(task_out).read():
        assert time.time() < deadline + 300, ("the requeued task did not start again", cluster.jobs(), cluster.logs())
        cluster.run("scontrol", "update", f"JobId={jid}_2", "StartTime=now", check=False)
        time.sleep(0.5)
    while merge_id in cluster.jobs():
        assert time.time() < deadline + 600, ("the array did not finish", cluster.jobs(), cluster.logs())
        time.sleep(0.5)
    array_seconds = time.time() - t0

task2 = open(f"{work}/task-{jid}_2.out").read()
assert "restart 1" in task2 and "interrupted" in task2, task2
merge_text = open(f"{work}/merge-{merge_id}.out").read()
assert "5 of 6 input(s) complete, 1 failed, 0 missing" in merge_text, merge_text
summary = json.load(open(os.path.join(out, "_batch", "summary.json")))
assert (summary["inputs"], summary["complete"], summary["failed"], summary["missing"],
        summary["done_more_than_once"]) == (6, 5, 1, 0, 0), summary
assert [s["shard"] for s in summary["shards"]] == ["0/3", "1/3", "2/3"], summary["shards"]
lines = []
for k in range(3):
    lines += [json.loads(line) for line in open(os.path.join(out, "_batch", "logs", f"shard-{k}-of-3.jsonl"))]
walk_a = [line["status"] for line in lines if line["name"] == "walk_a"]
assert walk_a == ["interrupted", "done"], walk_a
assert all(line["job"].startswith(jid + "_") for line in lines), lines
for n in names:
    assert sum(line["name"] == n and line["status"] == "done" for line in lines) == 1, (n, lines)
files = assert_same_outputs(single, out)
print(f"slurm_batch: 3-task array with a requeue, {files} files identical to one process's; "
      f"array and merge {array_seconds:.1f} s")
print(merge_text)
