#!/bin/bash
# Animation export: the first N frames of vtest.avi through FM-OPT (built-in
# detection, default model, default smoothing), then `vkmocap export` of the
# per-track file to .glb + .bvh and, where Blender is installed, to .fbx,
# each timed alone; prints the people, the files' sizes and the seconds.
# With RENDER=DIR it also renders frame N/2 of every person's .glb in
# Blender (scripts/blender/render_animation.py) into DIR.
# Usage: bench/bench_export.sh [BUILD_DIR] [FRAMES]
set -euo pipefail
build=${1:-build}
frames=${2:-100}
video=/usr/share/doc/opencv-doc/examples/data/vtest.avi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/vkmocap" run --input "$video" --end-frame $((frames - 1)) --integration optimize --no-overlay \
    --out "$work/run" > /dev/null 2>&1
seconds() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null 2>&1; t1=$(date +%s.%N); awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'; }
glb_bvh=$(seconds "$build/vkmocap" export "$work/run/vtest_tracks.npz" --format glb,bvh --out "$work/gb")
people=$(ls "$work/gb"/*.glb | wc -l)
printf "%d frames, %d people exported: glb+bvh %.2f s (%.0f ms per person); glb %s KiB, bvh %s KiB per person (mean)\n" \
    "$frames" "$people" "$glb_bvh" "$(awk -v t="$glb_bvh" -v n="$people" 'BEGIN { print t * 1000 / n }')" \
    "$(du -ck "$work/gb"/*.glb | tail -1 | awk -v n="$people" '{printf "%.0f", $1 / n}')" \
    "$(du -ck "$work/gb"/*.bvh | tail -1 | awk -v n="$people" '{printf "%.0f", $1 / n}')"
if command -v blender > /dev/null; then
  fbx=$(seconds "$build/vkmocap" export "$work/run/vtest_tracks.npz" --format fbx --out "$work/fbx")
  printf "fbx through Blender (one Blender run for all): %.2f s; %s KiB per person\n" "$fbx" \
      "$(du -ck "$work/fbx"/*.fbx | tail -1 | awk -v n="$people" '{printf "%.0f", $1 / n}')"
  if [ -n "${RENDER:-}" ]; then
    mkdir -p "$RENDER"
    focal=$(/usr/bin/python3 -c "import numpy as np; print(float(np.load('$work/run/vtest_$(printf %06d $((frames / 2))).npz')['focal_px'][0]))")
    blender -b --factory-startup --python-exit-code 1 --python "$(dirname "$0")/../scripts/blender/render_animation.py" -- 10 $((frames / 2)) \
        768 576 "$focal" "$RENDER/vtest_blender" "$work/gb"/*.glb > "$RENDER/render.log" 2>&1
    # The video frame itself: the left half of a one-frame run's side-by-side overlay.
    "$build/vkmocap" run --input "$video" --start-frame $((frames / 2)) --end-frame $((frames / 2)) \
        --integration optimize --out "$work/frame" > /dev/null 2>&1
    /usr/bin/python3 - "$work/frame/overlay/vtest_$(printf %06d $((frames / 2))).png" "$RENDER" <<'PY'
import sys
from PIL import Image
overlay, out = sys.argv[1], sys.argv[2]
both = Image.open(overlay).convert("RGB")
frame = both.crop((0, 0, both.width // 2, both.height))
camera = Image.open(out + "/vtest_blender_camera.png").convert("RGBA")
side = Image.open(out + "/vtest_blender_side.png").convert("RGBA")
over = frame.convert("RGBA")
over.alpha_composite(camera)
white = Image.new("RGBA", side.size, (255, 255, 255, 255))
white.alpha_composite(side)
picture = Image.new("RGB", (frame.width * 3, frame.height))
picture.paste(frame, (0, 0))
picture.paste(over.convert("RGB"), (frame.width, 0))
picture.paste(white.convert("RGB"), (2 * frame.width, 0))
picture.save(out + "/export_blender_vtest.png")
PY
    echo "rendered $RENDER/export_blender_vtest.png (the frame, Blender's render from the video's camera over it, a side view)"
  fi
else
  echo "fbx: skipped (no Blender)"
fi
