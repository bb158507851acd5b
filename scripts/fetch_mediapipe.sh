#!/usr/bin/env bash
# Fetches MediaPipe's pretrained detection and landmark models (Apache-2.0)
# and the face geometry module's canonical face mesh (the face stage maps its
# 468 points onto the body model) from the npm packages with `npm pack`,
# extracts the .tflite files and the mesh (some sit
# inside *_packed_assets.data, at the byte ranges its *_loader.js lists) into
# data/mediapipe/, and checks each against the SHA-256 pinned in
# scripts/mediapipe_models.sha256. Does nothing when the files are in place.
set -euo pipefail
cd "$(dirname "$0")/.."
DEST=data/mediapipe
SUMS=scripts/mediapipe_models.sha256
mkdir -p "$DEST"
if (cd "$DEST" && sha256sum --quiet -c "../../$SUMS" >/dev/null 2>&1); then
  exit 0
fi
command -v npm >/dev/null || { echo "fetch_mediapipe: npm is needed to fetch the MediaPipe models" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "fetch_mediapipe: npm pack @mediapipe/pose, hands, face_mesh"
(cd "$work" && npm pack --silent @mediapipe/pose@0.5.1675469404 @mediapipe/hands@0.4.1675469240 \
  @mediapipe/face_mesh@0.4.1657299874 >/dev/null)
for tgz in "$work"/*.tgz; do
  mkdir -p "$work/x" && tar xzf "$tgz" -C "$work/x"
  python3 - "$work/x/package" "$DEST" <<'PY'
import glob, os, re, shutil, sys
src, dest = sys.argv[1], sys.argv[2]
for f in glob.glob(os.path.join(src, "*.tflite")):
    shutil.copyfile(f, os.path.join(dest, os.path.basename(f)))
for loader in glob.glob(os.path.join(src, "*_packed_assets_loader.js")):
    data = open(loader.replace("_loader.js", ".data"), "rb").read()
    js = open(loader).read()
    for name, start, end in re.findall(r'"filename":\s*"([^"]+)",\s*"start":\s*(\d+),\s*"end":\s*(\d+)', js):
        # The models, and the face geometry module's canonical face mesh (the face stage's correspondence).
        if name.endswith(".tflite") or name.endswith("geometry_pipeline_metadata_landmarks.binarypb"):
            start, end = int(start), int(end)
            if not 0 <= start <= end <= len(data):
                sys.exit(f"{loader}: byte range of {name} lies outside the data file")
            open(os.path.join(dest, os.path.basename(name)), "wb").write(data[start:end])
PY
  rm -rf "$work/x"
done
(cd "$DEST" && sha256sum -c "../../$SUMS") || { echo "fetch_mediapipe: checksum mismatch" >&2; exit 1; }
# Record what was fetched next to the models.
(cd "$DEST" && sha256sum $(awk '{print $2}' "../../$SUMS") > SHA256SUMS)
