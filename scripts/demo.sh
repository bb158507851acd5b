#!/usr/bin/env bash
# The demo on the built-in defaults, with no checkpoint and no official SMPL-X
# file: installs, builds, fetches MediaPipe's models, makes the default body
# model, then runs built-in detection and the optimisation (FM-OPT from the
# mean pose) on messi5.jpg and a short vtest.avi clip (opencv-doc), writing
# overlays, OpenPose keypoints, parameters and meshes under out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
./build/vkmocap devices
DATA=/usr/share/doc/opencv-doc/examples/data
./build/vkmocap run --input "$DATA/messi5.jpg" --integration optimize --save-mesh --profile --out out/messi5
./build/vkmocap run --input "$DATA/vtest.avi" --end-frame 19 --integration optimize --out out/vtest
./build/vkmocap detect --input "$DATA/basketball1.png" --out out/detect
echo "demo: wrote out/messi5 (overlay, keypoints, parameters, meshes), out/vtest (20 frames + MP4) and out/detect"
