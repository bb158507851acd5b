#!/usr/bin/env bash
# Installs, builds and runs the whole test suite (with the Khronos validation
# layer required; kernel tests also at llvmpipe subgroup sizes 4 and 16; the
# 795-frame soak; the suite again in an ASan + UBSan build; the file readers'
# libFuzzer harnesses for a short run; the exports loaded by Blender and the
# Khronos glTF validator; a batch as a job array on a one-node Slurm cluster
# the test starts itself). About 45 minutes on 2 cores (two tests at a time).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Test-only tools (never needed to run vkmocap): clang with libFuzzer and the
# sanitizers' runtimes (Debian ships those in libclang-rt-14-dev, which clang
# only recommends).
missing=()
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "test: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The clients the export tests load vkmocap's files with: Blender (headless)
# and the Khronos glTF validator (npm, into build/test-tools/).
if ! command -v blender > /dev/null; then
  echo "test: installing blender"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends blender
fi
# A one-node Slurm cluster for the job-array test (Debian's slurm-wlm and
# munge; the test runs its own daemons in a temporary folder, the packages'
# services are not used).
if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  echo "test: installing slurm-wlm munge"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends slurm-wlm munge
fi
if [ ! -d build/test-tools/node_modules/gltf-validator ]; then
  echo "test: installing gltf-validator (npm) into build/test-tools"
  mkdir -p build/test-tools
  npm install --prefix build/test-tools --no-audit --no-fund --silent gltf-validator@2.0.0-dev.3.10
fi
export VKMOCAP_REQUIRE_TEST_TOOLS=1 VKMOCAP_TEST_TOOLS=$PWD/build/test-tools
cd build
ctest --output-on-failure -j2
