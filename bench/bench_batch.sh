#!/bin/bash
# Batch throughput on this machine: the same inputs (CLIPS clips of FRAMES
# frames each, cut from vtest.avi at spread-out points, FM-OPT with built-in
# detection, overlays on) run by `vkmocap batch` as
#   one task (lavapipe's default threads: one per core),
#   two concurrent tasks (--shard 0/2 and 1/2; default threads each),
#   two concurrent tasks with one lavapipe thread each (LP_NUM_THREADS=1),
# each timed wall clock, with frames/s and the merge's per-shard rates.
# The outputs of every variant are checked equal, file for file, to the first.
# Usage: bench/bench_batch.sh [BUILD_DIR] [CLIPS] [FRAMES]
set -euo pipefail
build=${1:-build}
clips=${2:-6}
frames=${3:-10}
video=/usr/share/doc/opencv-doc/examples/data/vtest.avi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/inputs"
for k in $(seq 0 $((clips - 1))); do
  "$build/tests/vkmocap_make_clip" "$video" $((k * 795 / clips)) "$frames" "$work/inputs/clip$k.avi"
done
options=(--smplx data/smplx_default.npz --integration optimize)
now() { date +%s.%N; }
report() {  # name, out, seconds
  local total
  total=$(( clips * frames ))
  "$build/vkmocap" batch --merge --out "$2" > "$work/merge.txt"
  printf "%-40s %6.1f s  %5.2f frames/s  (%s)\n" "$1" "$3" "$(awk -v f=$total -v s="$3" 'BEGIN { print f / s }')" \
      "$(grep -o 'shard [0-9]*/[0-9]*: .*frames/s' "$work/merge.txt" | sed 's/: .*s, / /' | paste -sd ',' -)"
}
echo "$clips clips x $frames frames, FM-OPT, $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)," \
     "$("$build/vkmocap" devices | grep -m1 '^\*' | sed 's/^\* \[0\] //')"
t0=$(now)
"$build/vkmocap" batch --inputs "$work/inputs" --out "$work/one" "${options[@]}" > /dev/null
report "1 task" "$work/one" "$(awk -v a="$t0" -v b="$(now)" 'BEGIN { print b - a }')"
t0=$(now)
"$build/vkmocap" batch --inputs "$work/inputs" --out "$work/two" --shard 0/2 "${options[@]}" > /dev/null &
"$build/vkmocap" batch --inputs "$work/inputs" --out "$work/two" --shard 1/2 "${options[@]}" > /dev/null
wait
report "2 concurrent tasks" "$work/two" "$(awk -v a="$t0" -v b="$(now)" 'BEGIN { print b - a }')"
t0=$(now)
LP_NUM_THREADS=1 "$build/vkmocap" batch --inputs "$work/inputs" --out "$work/two1" --shard 0/2 "${options[@]}" > /dev/null &
LP_NUM_THREADS=1 "$build/vkmocap" batch --inputs "$work/inputs" --out "$work/two1" --shard 1/2 "${options[@]}" > /dev/null
wait
report "2 concurrent tasks, 1 lavapipe thread each" "$work/two1" "$(awk -v a="$t0" -v b="$(now)" 'BEGIN { print b - a }')"
for variant in two two1; do
  if ! diff -rq --exclude=_batch "$work/one" "$work/$variant" > /dev/null; then
    echo "outputs of $variant differ from one task's:"; diff -rq --exclude=_batch "$work/one" "$work/$variant" | head
    exit 1
  fi
done
echo "outputs: identical in all three variants"
