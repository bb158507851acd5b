#!/usr/bin/env bash
# ResNet-50 on the Vulkan device next to PyTorch on the CPU, in one run.
set -euo pipefail
cd "$(dirname "$0")/.."
./build/bench/bench_resnet50 --benchmark_min_time=2 "$@"
/usr/bin/python3 bench/torch_resnet50.py
./build/bench/bench_resnet50 --breakdown
