#!/bin/bash
# The wrist network on arms it never trained on: FM-OPT fits (default model,
# built-in detection) of basketball1, basketball2, messi5 and ten frames of
# vtest.avi (0, 50, ..., 450), both arms of every person, each target shifted
# by up to half an arm length (seeded), through `vkmocap wrist evaluate`.
# Prints its right- and left-arm lines; --per-arm rows go to $PER_ARM if set.
# Usage: bench/bench_wrist_photos.sh [BUILD_DIR] [WEIGHTS] [SEED]
set -euo pipefail
build=${1:-build}
weights=${2:-data/wrist_default.npz}
seed=${3:-5}
data=/usr/share/doc/opencv-doc/examples/data
[ -f "$data/vtest.avi" ] || { echo "bench_wrist_photos: no $data (Debian's opencv-doc has the photos)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fit() {  # fit INPUT NAME [run options...]
  local input=$1 name=$2
  shift 2
  "$build/vkmocap" run --input "$input" --integration optimize --independent-frames --no-overlay \
      --out "$work/$name" "$@" > /dev/null
}
for photo in basketball1.png basketball2.png messi5.jpg; do fit "$data/$photo" "${photo%.*}"; done
for frame in 0 50 100 150 200 250 300 350 400 450; do
  fit "$data/vtest.avi" "vtest$frame" --start-frame $frame --end-frame $frame
done
per_arm=()
if [ -n "${PER_ARM:-}" ]; then per_arm=(--per-arm "$PER_ARM"); fi
"$build/vkmocap" wrist evaluate --weights "$weights" --seed "$seed" --poses "$work"/*/*.npz "${per_arm[@]}"
