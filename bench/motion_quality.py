#!/usr/bin/python3
"""Motion quality of a `vkmocap run` over a video: reads the per-frame JSON of
an output folder and prints, per track (person_id) and overall:
  frames      - frames the track was seen in
  jumps       - consecutive frames where the track's body box centre moved by
                more than half the box's height (an identity switch looks like
                this; a walking person moves a few % of it per frame)
  jitter      - mean 2D acceleration of the BODY_25 joints, |p[t+1] - 2 p[t] +
                p[t-1]| over consecutive frames, in % of the body box's height
                per frame^2
  kp_error    - mean distance of the fit's BODY_25 joints to the detected
                keypoints (confidence > 0.3), % of the body box's height
  betas_std   - the standard deviation of betas over the track (mean of 10)
and, overall, the detector's own noise, what bounds how smooth a fit can be
while it stays near the detections:
  detection_noise - per-coordinate standard deviation of the detected
                keypoints' frame-to-frame noise, % of body height (all BODY_25
                joints; "torso": neck, shoulders, hips). From second
                differences d over 4 consecutive frames: white noise s gives
                var(d) = 6 s^2 and cov(d_t, d_t+1) = -4 s^2, smooth motion
                the same A in both, so s^2 = (var - cov) / 10.
  smooth_fit_kp_error_floor - s * sqrt(pi / 2): the mean 2D distance from the
                detections of a fit that follows the motion but none of the
                noise (the noise's Rayleigh mean)
With --ids-from RUN_DIR, people without a person_id (an --independent-frames
run) take the id of the tracked person of RUN_DIR's same frame whose body box
centre is nearest (greedy, within half the box's height): the per-frame fits'
jitter per person, which position in the frame alone cannot give.
With --detections DIR (OpenPose JSON, <frame>_keypoints.json: what the run
read with --keypoints), the keypoint error is measured against those raw
detections (each person's the nearest detected skeleton of the frame)
instead of the run's own keypoints_2d, which --smooth offline smooths before
the fit (and the heights from those detections' boxes): every variant
against the same keypoints.
Usage: motion_quality.py OUT_DIR [--ids-from RUN_DIR] [--detections DIR] [--json]"""
import glob
import json
import math
import os
import re
import sys

out = sys.argv[1]
frame_of = lambda f: int(re.search(r"_(\d+)\.json$", f).group(1))


def frame_files(folder):
    found = [f for f in glob.glob(os.path.join(folder, "*.json")) if not f.endswith("_keypoints.json")]
    return sorted(found, key=frame_of)


def centre(p):
    x, y, w, h = p["body_box"]
    return x + w / 2, y + h / 2


files = frame_files(out)
reference = {}
if "--ids-from" in sys.argv:
    for f in frame_files(sys.argv[sys.argv.index("--ids-from") + 1]):
        reference[frame_of(f)] = [p for p in json.load(open(f))["people"] if p.get("person_id", -1) >= 0]


def borrow_ids(n, people):
    """Gives untracked people of frame n the nearest reference person's id."""
    pairs = []
    for i, p in enumerate(people):
        if p.get("person_id", -1) >= 0:
            continue
        for r in reference.get(n, []):
            d = math.dist(centre(p), centre(r))
            if d < 0.5 * r["body_box"][3]:
                pairs.append((d, i, r["person_id"]))
    taken_people, taken_ids = set(), set()
    for d, i, rid in sorted(pairs):
        if i not in taken_people and rid not in taken_ids:
            people[i]["person_id"] = rid
            taken_people.add(i)
            taken_ids.add(rid)

detected = {}
if "--detections" in sys.argv:
    folder = sys.argv[sys.argv.index("--detections") + 1]
    for f in glob.glob(os.path.join(folder, "*_keypoints.json")):
        n = int(re.search(r"_(\d+)_keypoints\.json$", f).group(1))
        detected[n] = [q["pose_keypoints_2d"] for q in json.load(open(f))["people"]]


def raw_keypoints(n, people):
    """Replaces each person's BODY_25 keypoints_2d by frame n's nearest detected
    skeleton (pairs nearest first, each skeleton to one person)."""
    pairs = []
    for i, p in enumerate(people):
        if "keypoints_2d" not in p:
            continue
        mine = p["keypoints_2d"][:25]
        for s, flat in enumerate(detected.get(n, [])):
            pairs.append((sum(abs(flat[3 * k] - mine[k][0]) + abs(flat[3 * k + 1] - mine[k][1]) for k in range(25)), i, s))
    taken_people, taken_skeletons = set(), set()
    for _, i, s in sorted(pairs):
        if i in taken_people or s in taken_skeletons:
            continue
        taken_people.add(i)
        taken_skeletons.add(s)
        p, best = people[i], detected[n][s]
        p["keypoints_2d"] = [best[3 * k:3 * k + 3] for k in range(25)] + p["keypoints_2d"][25:]
        # And the body box the heights are measured by, as vkmocap makes it from
        # the keypoints (person.cpp): theirs above 0.05, grown by a tenth of the long side.
        seen = [(best[3 * k], best[3 * k + 1]) for k in range(25) if best[3 * k + 2] > 0.05]
        if len(seen) >= 2:
            x0, x1 = min(x for x, _ in seen), max(x for x, _ in seen)
            y0, y1 = min(y for _, y in seen), max(y for _, y in seen)
            g = 0.1 * max(x1 - x0, y1 - y0)
            p["body_box"] = [x0 - g, y0 - g, x1 - x0 + 2 * g, y1 - y0 + 2 * g]


tracks = {}
order_changes, pairs, previous_ids = 0, 0, None
for f in files:
    j = json.load(open(f))
    n = frame_of(f)
    if reference:
        borrow_ids(n, j["people"])
    if detected:
        raw_keypoints(n, j["people"])
    ids = [p.get("person_id", -1) for p in j["people"]]
    if previous_ids is not None:
        common = [i for i in ids if i in previous_ids]
        pairs += 1
        if [i for i in previous_ids if i in common] != common:
            order_changes += 1
    previous_ids = ids
    for k, p in enumerate(j["people"]):
        tid = p.get("person_id", -1)
        if tid < 0:
            tid = "untracked-%d" % k  # by position in the frame (what a user without ids gets)
        tracks.setdefault(tid, []).append((n, p))

summary = {"frames": len(files), "tracks": 0, "jumps": 0, "order_changes": order_changes, "frame_pairs": pairs}
acc_all, err_all, betas_all = [], [], []
rows = []
for tid, seq in sorted(tracks.items(), key=lambda t: str(t[0])):
    jumps, acc, err = 0, [], []
    for (n0, a), (n1, b) in zip(seq, seq[1:]):
        if n1 == n0 + 1:
            ax, ay, aw, ah = a["body_box"]
            bx, by, bw, bh = b["body_box"]
            if math.hypot(ax + aw / 2 - bx - bw / 2, ay + ah / 2 - by - bh / 2) > 0.5 * ah:
                jumps += 1
    for (n0, a), (n1, b), (n2, c) in zip(seq, seq[1:], seq[2:]):
        if n1 != n0 + 1 or n2 != n1 + 1:
            continue
        h = b["body_box"][3]
        for k in range(25):
            ddx = a["joints_2d"][k][0] - 2 * b["joints_2d"][k][0] + c["joints_2d"][k][0]
            ddy = a["joints_2d"][k][1] - 2 * b["joints_2d"][k][1] + c["joints_2d"][k][1]
            acc.append(100 * math.hypot(ddx, ddy) / h)
    for n, p in seq:
        if "keypoints_2d" not in p:
            continue
        h = p["body_box"][3]
        for k in range(25):
            x, y, conf = p["keypoints_2d"][k]
            if conf > 0.3:
                err.append(100 * math.hypot(p["joints_2d"][k][0] - x, p["joints_2d"][k][1] - y) / h)
    betas = [p["smplx"]["betas"] for _, p in seq]
    std = 0.0
    if len(betas) > 1:
        for i in range(10):
            col = [b[i] for b in betas]
            m = sum(col) / len(col)
            std += math.sqrt(sum((v - m) ** 2 for v in col) / len(col)) / 10
    mean = lambda v: sum(v) / len(v) if v else float("nan")
    rows.append((tid, len(seq), jumps, mean(acc), mean(err), std))
    summary["tracks"] += 1
    summary["jumps"] += jumps
    acc_all += acc
    err_all += err
    if len(seq) >= 10:
        betas_all.append(std)


def detection_noise(joints):
    """Per-coordinate noise of the detected keypoints, % of height (see above)."""
    var, cov = [], []
    for seq in tracks.values():
        for w in zip(seq, seq[1:], seq[2:], seq[3:]):
            if any(w[i + 1][0] != w[i][0] + 1 for i in range(3)) or any("keypoints_2d" not in p for _, p in w):
                continue
            h = w[1][1]["body_box"][3]
            for k in joints:
                if not all(p["keypoints_2d"][k][2] > 0.3 for _, p in w):
                    continue
                for c in range(2):
                    x = [p["keypoints_2d"][k][c] * 100 / h for _, p in w]
                    d0, d1 = x[0] - 2 * x[1] + x[2], x[1] - 2 * x[2] + x[3]
                    var.append(d0 * d0)
                    cov.append(d0 * d1)
    if not var:
        return float("nan")
    return math.sqrt(max(0.0, (sum(var) - sum(cov)) / len(var) / 10))


mean = lambda v: sum(v) / len(v) if v else float("nan")
summary["detection_noise_pct_height"] = detection_noise(range(25))
summary["detection_noise_torso_pct_height"] = detection_noise([1, 2, 5, 8, 9, 12])
summary["smooth_fit_kp_error_floor_pct_height"] = summary["detection_noise_pct_height"] * math.sqrt(math.pi / 2)
summary["jitter_pct_height"] = mean(acc_all)
summary["kp_error_pct_height"] = mean(err_all)
summary["betas_std"] = mean(betas_all)
if "--json" in sys.argv:
    print(json.dumps(summary))
else:
    print("%-14s %6s %5s %9s %9s %9s" % ("track", "frames", "jumps", "jitter%", "kp_err%", "betas_sd"))
    for r in rows:
        print("%-14s %6d %5d %9.2f %9.2f %9.3f" % r)
    print("all: %d frames, %d tracks, %d jumps, order changed in %d of %d frame pairs, jitter %.2f%%, "
          "keypoint error %.2f%%, betas std %.3f (tracks of 10+ frames)" %
          (summary["frames"], summary["tracks"], summary["jumps"], order_changes, pairs, summary["jitter_pct_height"],
           summary["kp_error_pct_height"], summary["betas_std"]))
    print("detections: noise %.2f%% of height per coordinate (torso %.2f%%); a fit without the noise would sit "
          "%.2f%% from them" % (summary["detection_noise_pct_height"], summary["detection_noise_torso_pct_height"],
                                summary["smooth_fit_kp_error_floor_pct_height"]))
