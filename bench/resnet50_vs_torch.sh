#!/usr/bin/env bash
# ResNet-50 on the Vulkan device next to PyTorch on the CPU, in one run:
# the default (C4 layout on lavapipe, 16 lanes with AVX-512), 8 lanes, the
# plain layout GPUs use, PyTorch, then the per-convolution timestamps.
set -euo pipefail
cd "$(dirname "$0")/.."
run() { echo "== $1"; shift; env "$@" ./build/bench/bench_resnet50 --benchmark_min_time=2 | grep '^resnet50'; }
run "default"
run "8 lanes" LP_NATIVE_VECTOR_WIDTH=256
run "plain layout" VKMOCAP_RESNET_LAYOUT=plain
/usr/bin/python3 bench/torch_resnet50.py
./build/bench/bench_resnet50 --breakdown=convolutions
