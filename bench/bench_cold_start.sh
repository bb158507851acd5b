#!/bin/bash
# Cold start: `vkmocap detect` on messi5.jpg as a whole process (wall time),
# on empty caches (a fresh machine), again with the caches the first run
# left (warm), on empty caches after `vkmocap warmup` on blank crops alone,
# and after `vkmocap warmup` as setup runs it (rounds that also detect on two
# of OpenCV's samples, neither of them the image measured), then twice more.
# The caches live in a temporary folder: the driver's shader cache
# (MESA_SHADER_CACHE_DIR) and vkmocap's pipeline cache (VKMOCAP_CACHE_DIR).
# Usage: bench/bench_cold_start.sh [BUILD_DIR] [IMAGE]
set -euo pipefail
build=${1:-build}
image=${2:-/usr/share/doc/opencv-doc/examples/data/messi5.jpg}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

fresh_caches() {
  rm -rf "$work/cache"
  export MESA_SHADER_CACHE_DIR=$work/cache/mesa VKMOCAP_CACHE_DIR=$work/cache/vkmocap
}
# Wall seconds of one command, its output discarded.
seconds() {
  local start=$EPOCHREALTIME
  "$@" > /dev/null 2>&1 || { echo "bench_cold_start: $* failed" >&2; return 1; }
  awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }'
}
detect() { seconds "$build/vkmocap" detect --input "$image" --out "$work/out"; }

echo "$("$build/vkmocap" devices | sed -n 's/^\* //p')"
fresh_caches
cold=$(detect)
warm=$(detect)
warm2=$(detect)
fresh_caches
blank_warmup=$(seconds "$build/vkmocap" warmup --rounds 3)
blank_after=$(detect)
fresh_caches
samples=/usr/share/doc/opencv-doc/examples/data  # as scripts/setup.sh
setup_warmup=$(seconds "$build/vkmocap" warmup --input "$samples/basketball1.png" --input "$samples/vtest.avi")
setup_after=$(detect)
setup_warm=$(detect)
setup_warm2=$(detect)
printf "%-52s %8s s\n" "cold (empty caches)" "$cold" "warm (second run)" "$warm" "warm (third run)" "$warm2" \
  "warmup on blank crops, 3 rounds (empty caches)" "$blank_warmup" "first run after it" "$blank_after" \
  "warmup as setup runs it (empty caches)" "$setup_warmup" "first run after it" "$setup_after" \
  "second run" "$setup_warm" "third run" "$setup_warm2"
