#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang, ASan + UBSan) in build-fuzz/ and runs
# each for SECONDS (default 20) on a seed corpus made from valid files: the
# golden data, the MediaPipe models, the generated default model and small
# JSON files. Prints executions and coverage per reader; exits non-zero on
# any crash or sanitizer report (the input is kept in build-fuzz/crashes/).
# The mutation seed is fixed (FUZZ_SEED, default 1) so that the test suite's
# short run explores the same inputs every time: a longer run with another
# seed is how new inputs are found.
#   bash tests/fuzz/run.sh [SECONDS]        FUZZ_SEED=$RANDOM bash tests/fuzz/run.sh 3600
set -euo pipefail
cd "$(dirname "$0")/../.."
SECONDS_EACH="${1:-20}"
SHARED=../shared/golden
cmake -S . -B build-fuzz -DVKMOCAP_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo > build-fuzz-configure.log 2>&1 || { cat build-fuzz-configure.log; exit 1; }
rm -f build-fuzz-configure.log
cmake --build build-fuzz -j"$(nproc)" > /dev/null
C=build-fuzz/corpus
rm -rf "$C" && mkdir -p "$C"/{npy,npz,pickle,checkpoint,tflite,geometry,json,smplx,frames,tracks,batch} build-fuzz/crashes
# Seeds: valid files of each kind (small ones; libFuzzer's -max_len caps the rest).
for f in "$SHARED"/frankmocap/*.npz "$SHARED"/smplx/*.npz; do [ -f "$f" ] && cp "$f" "$C/npz/"; done
python3 - "$C" <<'PY'
import sys, zipfile, pathlib
c = pathlib.Path(sys.argv[1])
for z in sorted((c / "npz").glob("*.npz"))[:6]:
    with zipfile.ZipFile(z) as a:
        for n in a.namelist()[:4]:
            (c / "npy" / (z.stem + "_" + n.replace("/", "_"))).write_bytes(a.read(n)[:65536])
PY
for f in "$SHARED"/frankmocap/*.pt "$SHARED"/frankmocap/*.pth; do [ -f "$f" ] && cp "$f" "$C/checkpoint/"; done
python3 - "$C" <<'PY'
import sys, zipfile, pathlib
c = pathlib.Path(sys.argv[1])
for z in sorted((c / "checkpoint").glob("*")):
    if zipfile.is_zipfile(z):
        with zipfile.ZipFile(z) as a:
            for n in a.namelist():
                if n.endswith(".pkl"):
                    (c / "pickle" / (z.stem + ".pkl")).write_bytes(a.read(n))
PY
for f in data/mediapipe/*.tflite; do [ -f "$f" ] && cp "$f" "$C/tflite/"; done
for f in data/mediapipe/*.binarypb; do [ -f "$f" ] && cp "$f" "$C/geometry/"; done
[ -f data/smplx_default.npz ] && cp data/smplx_default.npz "$C/smplx/"
for f in "$SHARED"/smplx/case*.npz; do [ -f "$f" ] && cp "$f" "$C/smplx/"; done
echo '{"body_bbox_list": [[10, 20, 100, 200]], "hand_bbox_list": [{"left_hand": [1, 2, 30, 30], "right_hand": null}]}' > "$C/json/bbox.json"
python3 -c "import json; print(json.dumps({'people': [{'pose_keypoints_2d': [1.0] * 75, 'hand_left_keypoints_2d': [2.0] * 63, 'face_keypoints_2d': []}]}))" > "$C/json/openpose.json"
python3 -c "import json; print(json.dumps({'people': [{'pose_keypoints_2d': [1.0] * 75, 'face_mesh_keypoints_2d': [0.5] * 1404}]}))" > "$C/json/openpose_mesh.json"
# Frames: small images and the heads of short clips (opencv-doc), each behind
# the harness's two bytes (extension: png jpg bmp webp tif avi mp4 mkv; start frame).
python3 - "$C" <<'PY'
import pathlib, struct, sys
c = pathlib.Path(sys.argv[1]) / "frames"
data = pathlib.Path("/usr/share/doc/opencv-doc/examples/data")
seeds = {"templ.png": 0, "mask.png": 0, "LinuxLogo.jpg": 1, "blox.jpg": 1}
for name, kind in seeds.items():
    if (data / name).exists():
        (c / (name + ".seed")).write_bytes(bytes([kind, 0]) + (data / name).read_bytes())
for name, kind in (("tree.avi", 5), ("Megamind.avi", 6), ("vtest.avi", 7)):
    if (data / name).exists():  # the head holds the container's header and the first frames
        (c / (name + ".seed")).write_bytes(bytes([kind, 1]) + (data / name).read_bytes()[:98304])
# A 4x2 24-bit BMP, written out.
w, h = 4, 2
row = bytes(range(w * 3)) + b"\0" * ((4 - w * 3 % 4) % 4)
pixels = row * h
header = b"BM" + struct.pack("<IHHI", 54 + len(pixels), 0, 0, 54)
info = struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, len(pixels), 2835, 2835, 0, 0)
(c / "tiny.bmp.seed").write_bytes(bytes([2, 0]) + header + info + pixels)
PY
# A per-track file of two people, three rows (what `vkmocap run` writes, small).
/usr/bin/python3 - "$C/tracks/seed_tracks.npz" <<'PY'
import sys
import numpy as np
n, f4 = 3, np.float32
rng = np.random.default_rng(1)
np.savez(sys.argv[1], person_id=np.array([0, 0, 2]), frame=np.array([0, 1, 0]), fps=np.array(10.0),
         global_orient=rng.normal(size=(n, 3)).astype(f4), body_pose=rng.normal(size=(n, 63)).astype(f4),
         left_hand_pose=np.zeros((n, 45), f4), right_hand_pose=np.zeros((n, 45), f4), jaw_pose=np.zeros((n, 3), f4),
         betas=np.zeros((n, 10), f4), expression=np.zeros((n, 10), f4), transl=np.ones((n, 3), f4),
         image_scale=np.ones(n, f4), image_translation=np.zeros((n, 2), f4),
         joints_3d=rng.normal(size=(n, 118, 3)).astype(f4), joints_2d=rng.normal(size=(n, 118, 2)).astype(f4))
PY
# The batch's records: a list, a manifest, status lines and a marker as
# `vkmocap batch` writes them, each behind its selector byte.
printf '\000# inputs\nclips/a.mp4\n/abs/b.jpg\nframes/\n' > "$C/batch/list"
printf '\001a\t/d/a.mp4\nb\t/d/b.jpg\n' > "$C/batch/manifest"
printf '\002{"error":"","exit_status":0,"frames":4,"host":"vm","input":"/d/a.mp4","name":"a","people":3,"seconds":4.3,"shard":"0/1","started":1797672907.4,"status":"done"}\n' > "$C/batch/status"
printf '\003{"error":"","exit_status":0,"frames":4,"input":"/d/a.mp4","name":"a","people":3,"seconds":4.3,"shard":"0/1","started":1.0,"status":"done","files":[{"path":"a.json","size":2}]}\n' > "$C/batch/marker"
status=0
printf '%-22s %12s %8s %8s\n' reader executions coverage features
for h in npy:npy npz:npz pickle:pickle checkpoint:checkpoint tflite:tflite face_geometry:geometry detections_json:json smplx_model:smplx frame_source:frames tracks:tracks batch_records:batch; do
  name=${h%%:*}; seeds=${h##*:}
  log=build-fuzz/fuzz_$name.log
  if ! build-fuzz/fuzz/fuzz_$name "$C/$seeds" -seed="${FUZZ_SEED:-1}" -max_total_time="$SECONDS_EACH" -max_len=1048576 -rss_limit_mb=4096 \
       -timeout=20 -artifact_prefix=build-fuzz/crashes/"$name"- -print_final_stats=1 > "$log" 2>&1; then
    echo "fuzz_$name: FAILED (input in build-fuzz/crashes/, log $log)"; tail -30 "$log"; status=1
  fi
  execs=$(grep -a 'stat::number_of_executed_units' "$log" | awk '{print $2}' | tail -1)
  cov=$(grep -a -o 'cov: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  ft=$(grep -a -o 'ft: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  printf '%-22s %12s %8s %8s\n' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}"
done
exit $status
