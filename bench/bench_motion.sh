#!/bin/bash
# Video as motion: tracking, warm starts and smoothing on the first N frames
# of vtest.avi (10 frames/s, 2-6 pedestrians about 100 px tall), FM-OPT on the
# default model from the built-in detector's keypoints (detected once, then
# every variant fits the same keypoints, and is measured against them). Prints bench/motion_quality.py's
# figures and the optimiser's mean time per frame for each variant.
# Usage: bench/bench_motion.sh [BUILD_DIR] [FRAMES]
set -euo pipefail
build=${1:-build}
frames=${2:-100}
video=/usr/share/doc/opencv-doc/examples/data/vtest.avi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/vkmocap" detect --input "$video" --end-frame $((frames - 1)) --out "$work/detect" > /dev/null 2>&1
printf "%-22s %s\n" variant "figures"
# --smooth none first: its tracks name the --independent-frames run's people
# (motion_quality.py --ids-from), so that run's jitter is per person too.
for variant in "--smooth none" "--independent-frames" "--smooth light" "--smooth strong" "--smooth offline"; do
  ids=()
  [ "$variant" = "--independent-frames" ] && ids=(--ids-from "$work/tracked")
  # shellcheck disable=SC2086
  optimisation=$("$build/vkmocap" run --input "$video" --end-frame $((frames - 1)) --keypoints "$work/detect" \
      --integration optimize --no-overlay --profile $variant --out "$work/run" 2>&1 |
      sed -n 's/.*mean over.* optimisation \([0-9.]*\) ms.*/\1/p')
  printf "%-22s %s; optimisation %s ms/frame\n" "$variant" \
      "$(/usr/bin/python3 "$(dirname "$0")/motion_quality.py" "$work/run" ${ids[@]+"${ids[@]}"} --detections "$work/detect" | grep -E '^(all|detections):' | tr '\n' ' ')" "$optimisation"
  if [ "$variant" = "--smooth none" ]; then mv "$work/run" "$work/tracked"; else rm -rf "$work/run"; fi
done
