#!/usr/bin/env bash
# The demo on the built-in defaults: installs, builds, lists the Vulkan
# devices and checks the GEMM kernel on the chosen one.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build/vkmocap devices
./build/vkmocap selfcheck
