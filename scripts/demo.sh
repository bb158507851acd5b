#!/usr/bin/env bash
# The demo on the built-in defaults: installs, builds, makes the default body
# model, lists the Vulkan devices, checks the GEMM kernel on the chosen one,
# and poses and draws the default body model on the Vulkan device.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build/vkmocap devices
./build/vkmocap selfcheck
mkdir -p out
./build/vkmocap smplx render --model data/smplx_default.npz --demo-pose --backend vulkan --out out/default_model_posed.png
./build/vkmocap smplx obj --model data/smplx_default.npz --backend vulkan --out out/default_model_rest.obj
echo "demo: wrote out/default_model_posed.png and out/default_model_rest.obj"
