#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (with the Khronos validation
# layer required; kernel tests also at llvmpipe subgroup sizes 4 and 16).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cd build
ctest --output-on-failure -j1
