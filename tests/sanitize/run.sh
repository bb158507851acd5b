#!/usr/bin/env bash
# The test suite again in a second build with AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan/, g++, -DVKMOCAP_SANITIZE=ON), with
# the Khronos validation layer still required. Any sanitizer report fails the
# test that triggered it (UBSan does not recover; ASan and LeakSanitizer exit
# non-zero). Leaks inside the Vulkan driver and loader (lavapipe, LLVM, the
# validation layer) are not ours and are suppressed in lsan.supp; a leak with
# any vkmocap frame on its stack is still reported.
# Left out here, because the normal build already runs them and they add
# nothing under ASan: the kernels, regressors, TFLite graphs and SMPL-X
# kernels at other vector widths and the regressors' plain layout (the same
# host code, other shaders), the fuzz run (its own
# ASan build), the long soak, and the batch tests (cli_batch, cli_slurm_batch:
# minutes of child `vkmocap run`s whose code cli_run_optimize_messi5 and
# cli_video_motion run here; the batch's own code runs here in the unit tests
# of the pipeline suite and under ASan in fuzz_batch_records), and cli_warmup
# (the caches' folders and the driver's shader cache: its detection is what
# cli_detect_* runs here), and cli_wrist_photo_arms (thirteen FM-OPT runs
# and `wrist evaluate`: cli_run_optimize_messi5 and the wrist tests of the
# pipeline suite run that code here).
#   bash tests/sanitize/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
here=$PWD/tests/sanitize
# -O1 with line tables only: the sanitizers' usual choice (readable stacks,
# half the compile time of -O2 -g), and asserts on (Eigen's bounds checks too).
cmake -S . -B build-asan -DVKMOCAP_SANITIZE=ON -DVKMOCAP_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" \
  > build-asan-configure.log 2>&1 || { cat build-asan-configure.log; exit 1; }
rm -f build-asan-configure.log
cmake --build build-asan -j"$(nproc)" > build-asan/build.log 2>&1 || { tail -50 build-asan/build.log; exit 1; }
# The Vulkan loader unloads the driver at vkDestroyInstance; a leak report
# made after that cannot name the driver's frames ("<unknown module>"), so
# its suppression cannot match. Preloading the driver keeps it mapped (ASan
# is then not first in the library list, which is fine here).
icd=$(ls /usr/share/vulkan/icd.d/lvp_icd.*.json 2>/dev/null | head -1)
lvp=$(sed -n 's/.*"library_path": *"\([^"]*\)".*/\1/p' "$icd")
export LD_PRELOAD="$lvp"
# OpenCV's gphoto2 camera backend, asked to open a file that is not a video,
# leaks libusb's device list (and takes a second): it is not vkmocap's, and
# not a backend a file needs.
export OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:verify_asan_link_order=0"
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The regressors' video test (random weights put a mesh far larger than the
# frame into every frame, which the host rasterizer fills: seconds a frame
# normally, 857 s for 30 frames instrumented) is left to the normal build; the
# regressors and the rasterizer run here on photos, tracking on video in
# cli_video_motion, the MP4 writer in the pipeline suite's OverlayVideo test.
# (gtest reads GTEST_FILTER where a test gives no --gtest_filter of its own.)
export GTEST_FILTER='-RunCli.AVideoRunsWithProgressAndWritesAnMp4'
cd build-asan
ctest --output-on-failure -j2 \
  -E '^(kernels_vector_width_.*|regressors_vector_width_.*|regressors_plain_layout|tflite_vector_width_.*|smplx_kernels_vector_width_.*|cli_batch|cli_slurm_batch|cli_warmup|cli_wrist_photo_arms|fuzz_readers|soak_.*|sanitizer_.*)$'
