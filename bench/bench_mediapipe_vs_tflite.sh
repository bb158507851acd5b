#!/bin/bash
# The five MediaPipe models of built-in detection, each on vkmocap (`vkmocap
# infer --repeat`, every core lavapipe has) and on TFLite's own runtime
# compiled to WebAssembly (npm's @tensorflow/tfjs-tflite with XNNPACK, ONE
# thread, SIMD, under Node.js), on the same random input, in one run, with
# the ratio. Rounds alternate between the two so a slow phase of the machine
# hits both.
#
# The WebAssembly runner is the project's shared tool (TFLITE_WASM_TOOL, default
# ../shared/tools/tflite_wasm beside the checkout); this script copies it into
# build/tflite-wasm (git-ignored) and lets npm install its runtime there.
# Needs node/npm and python3 with numpy.
# Usage: bench/bench_mediapipe_vs_tflite.sh [BUILD_DIR] [ROUNDS] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
rounds=${2:-3}
repeats=${3:-10}
tool=${TFLITE_WASM_TOOL:-../shared/tools/tflite_wasm}
models=data/mediapipe
wasm=$build/tflite-wasm
if [ ! -f "$tool/tflite_wasm_runner.js" ]; then
  echo "bench_mediapipe_vs_tflite: no TFLite WebAssembly runner at $tool (set TFLITE_WASM_TOOL)" >&2
  exit 2
fi
mkdir -p "$wasm"
cp "$tool/package.json" "$tool/tflite_wasm_runner.js" "$wasm/"
[ -d "$wasm/node_modules/@tensorflow/tfjs-tflite" ] || (cd "$wasm" && npm install --no-audit --no-fund --silent)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "$("$build/vkmocap" devices | sed -n 's/^\* //p'); TFLite WASM: 1 thread, SIMD; $(node --version)"
# How far apart the two cores are decides how well lavapipe's threads share
# a layer's data (bench/README.md): printed before and after the rounds.
latency() { [ -x "$build/bench/bench_core_latency" ] && "$build/bench/bench_core_latency" || true; }
latency
printf "%-28s %12s %12s %8s\n" model "vkmocap ms" "TFLite ms" ratio
# pose_landmark_full@0,1,4: vkmocap computing only the outputs built-in
# detection reads (landmarks, presence, world landmarks: `infer --outputs`),
# against TFLite computing all five.
# face_landmark_with_attention (the default face model) needs MediaPipe's
# three custom operators, which the TFLite runtime lacks: its TFLite column
# then says n/a.
for entry in pose_detection pose_landmark_full pose_landmark_full@0,1,4 palm_detection_full hand_landmark_full face_landmark \
    face_landmark_with_attention; do
  model=${entry%@*}
  outputs=()
  [ "$entry" != "$model" ] && outputs=(--outputs "${entry#*@}")
  # The same random image-like input for both, NHWC float32 in [0, 1].
  /usr/bin/python3 - "$models/$model.tflite" "$work/$model" "$build/vkmocap" <<'EOF'
import json, subprocess, sys
import numpy as np
model, stem, vkmocap = sys.argv[1:4]
shape = None
for line in subprocess.run([vkmocap, "inspect", model], capture_output=True, text=True, check=True).stdout.splitlines():
    if line.startswith("input "):
        name = line.split()[1]
        shape = [int(v) for v in line[line.index("(") + 1:line.index(")")].split(",")]
        break
x = np.random.default_rng(1).random(shape, dtype=np.float32)
np.savez(stem + ".npz", **{name: x})
x.tofile(stem + ".f32")
json.dump([{"model": model, "inputs": [{"file": stem + ".f32", "shape": shape}], "outdir": stem + "_out"}], open(stem + ".job", "w"))
EOF
  jobs=$(/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(json.dumps(j * (int(sys.argv[2]) + 2)))" \
      "$work/$model.job" "$repeats")
  echo "$jobs" > "$work/$model.jobs.json"
  vk=() tf=()
  for ((r = 0; r < rounds; r++)); do
    # vkmocap: the mean of REPEATS calls after a first one (compilation, uploads).
    v=$("$build/vkmocap" infer --model "$models/$model.tflite" --input "$work/$model.npz" --out "$work/$model.out.npz" \
        --repeat "$repeats" "${outputs[@]}" 2>&1 | sed -n 's/.*: \([0-9.]*\) ms per call.*/\1/p' | tail -1)
    # TFLite: the mean of the predict calls after two warm-up calls.
    t=$( (node "$wasm/tflite_wasm_runner.js" "$work/$model.jobs.json" 2>&1 > /dev/null || true) |
        sed -n 's/^\[runner\].*(\([0-9.]*\) ms)$/\1/p' | tail -n +3 | awk '{ s += $1; n++ } END { if (n) printf "%.1f", s / n }')
    [ -n "$t" ] || t=n/a
    vk+=("$v") tf+=("$t")
  done
  best() { printf "%s\n" "$@" | sort -g | head -1; }
  bv=$(best "${vk[@]}") bt=$(best "${tf[@]}")
  ratio=$(awk -v a="$bv" -v b="$bt" 'BEGIN { if (b + 0 > 0) printf "%.1fx", a / b; else print "n/a" }')
  printf "%-28s %12s %12s %8s   (rounds: vkmocap %s; TFLite %s)\n" "$entry" "$bv" "$bt" "$ratio" "${vk[*]}" "${tf[*]}"
done
latency
