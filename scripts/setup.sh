#!/usr/bin/env bash
# Installs the Debian packages vkmocap needs (only those missing) and builds
# it in ./build. Idempotent: a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  cmake g++ make pkg-config
  libvulkan-dev mesa-vulkan-drivers glslang-tools spirv-tools vulkan-validationlayers vulkan-tools
  libeigen3-dev libceres-dev libopencv-dev libgtest-dev libbenchmark-dev
  nlohmann-json3-dev libzip-dev libcli11-dev libflatbuffers-dev
  # Test references made at test time (PyTorch on the CPU); never needed to run vkmocap.
  python3 python3-numpy python3-torch python3-torchvision
  # Real photographs and video for tests and the demo (messi5.jpg, vtest.avi, ...).
  opencv-doc
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm fetches MediaPipe's models (scripts/fetch_mediapipe.sh); a Node.js that
# bundles its own npm counts, Debian's package otherwise.
command -v npm >/dev/null || missing+=(npm)
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build-configure.log 2>&1 || { cat build-configure.log; exit 1; }
rm -f build-configure.log
cmake --build build -j"$(nproc)"

# MediaPipe's detection and landmark models (pinned by SHA-256).
bash scripts/fetch_mediapipe.sh

# The generated default body model (deterministic; regenerated when the binary changes).
mkdir -p data
if [ ! -f data/smplx_default.npz ] || [ build/vkmocap -nt data/smplx_default.npz ]; then
  ./build/vkmocap smplx make-default --out data/smplx_default.npz
fi

# The wrist integration network's weights for the default model (FM-WI),
# trained here, deterministically (2.5 minutes on 2 cores; 12 in a slow phase of a shared machine).
if [ ! -f data/wrist_default.npz ] || [ data/smplx_default.npz -nt data/wrist_default.npz ]; then
  ./build/vkmocap wrist train --smplx data/smplx_default.npz --out data/wrist_default.npz
fi

# Every compute pipeline the default run uses, built once now into the
# driver's shader cache and vkmocap's pipeline cache (`vkmocap devices` says
# where), so that the first run starts warm: on lavapipe the first detection
# otherwise spends about 20 s compiling shaders. Each round also runs
# built-in detection on two of OpenCV's samples (a photo, three frames of a
# video), as a real run does: lavapipe keys some compiled shaders on what ran
# before them (README, "Cold start"). Images that leave out /usr/share/doc
# have no samples: then the blank-crop rounds alone.
SAMPLES=/usr/share/doc/opencv-doc/examples/data
warmup_inputs=()
for sample in basketball1.png vtest.avi; do
  if [ -f "$SAMPLES/$sample" ]; then warmup_inputs+=(--input "$SAMPLES/$sample"); fi
done
./build/vkmocap warmup ${warmup_inputs[@]+"${warmup_inputs[@]}"}
