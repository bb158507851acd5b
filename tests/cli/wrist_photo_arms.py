#!/usr/bin/env python3
"""FM-WI on arms it never trained on (issue 14's criterion): the default
weights on both arms of every person fitted in three photos and ten vtest.avi
frames (bench/bench_wrist_photos.sh), targets up to half an arm length away.
The wrist must end within a third of copy-paste's distance, mean and median,
for right arms and for left arms (through the mirrored network).
Usage: wrist_photo_arms.py SOURCE_DIR BUILD_DIR WEIGHTS"""
import re
import subprocess
import sys

source, build, weights = sys.argv[1:4]
r = subprocess.run([f"{source}/bench/bench_wrist_photos.sh", build, weights, "5"], capture_output=True, text=True)
print(r.stdout, r.stderr)
assert r.returncode == 0, r.returncode
line = re.compile(r"^(right|left) arms \((\d+) arms\): .*copy-paste mean ([\d.]+) median ([\d.]+); "
                  r"FM-WI mean ([\d.]+) median ([\d.]+);")
seen = {}
for text in r.stdout.splitlines():
    m = line.match(text)
    if m:
        seen[m.group(1)] = (int(m.group(2)), *map(float, m.groups()[2:]))
assert set(seen) == {"right", "left"}, seen
for side, (arms, before_mean, before_median, after_mean, after_median) in seen.items():
    assert arms >= 30, f"{side}: only {arms} arms fitted"
    assert before_mean > 0.25, f"{side}: targets closer than intended ({before_mean})"
    assert after_mean <= before_mean / 3, f"{side} arms: FM-WI mean {after_mean} > copy-paste {before_mean} / 3"
    assert after_median <= before_median / 3, f"{side} arms: FM-WI median {after_median} > copy-paste {before_median} / 3"
    print(f"{side} arms: FM-WI / copy-paste = {after_mean / before_mean:.3f} (mean), {after_median / before_median:.3f} (median)")
