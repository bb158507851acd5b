# The test command runs CTest with two tests at a time (much of a test is one
# thread: Ceres, instrumented host code, Python); the sanitizer pass (a build
# and a suite of its own) and the tests that start daemons or run processes
# side by side run alone (RUN_SERIAL); the soak does not, so it shares the
# machine with the fuzz run and the lighter tests.
#
# Kernel and runtime tests. CTest runs them with the Khronos validation layer
# required (any message fails), and the kernel tests again with llvmpipe's
# subgroup size forced to 4, 8 and 16 so that no kernel assumes a subgroup size
# (vkmocap itself asks for 16 lanes on CPUs with AVX-512, 8 elsewhere).

add_executable(vkmocap_tests
  vulkan_test.cpp compute/test_device.cpp compute/test_runtime.cpp compute/test_gemm.cpp compute/test_elementwise.cpp
  compute/test_conv.cpp compute/test_layout_ops.cpp compute/test_landmark_crops.cpp compute/test_training.cpp)
target_include_directories(vkmocap_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vkmocap_tests PRIVATE vkmocap_compute GTest::gtest_main Eigen3::Eigen)

add_executable(vkmocap_smplx_tests smplx/test_smplx_cpu.cpp smplx/test_smplx_files.cpp smplx/test_default_model.cpp vulkan_test.cpp)
target_include_directories(vkmocap_smplx_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(vkmocap_smplx_tests PRIVATE VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VKMOCAP_BINARY="$<TARGET_FILE:vkmocap>")
add_dependencies(vkmocap_smplx_tests vkmocap)
target_link_libraries(vkmocap_smplx_tests PRIVATE vkmocap_smplx GTest::gtest_main)

set(VKMOCAP_TEST_ENV "VKMOCAP_VALIDATION=require;VKMOCAP_NO_PIPELINE_CACHE=1")
add_test(NAME runtime_and_kernels COMMAND vkmocap_tests)
set_tests_properties(runtime_and_kernels PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}")
foreach(width 128 256 512)
  add_test(NAME kernels_vector_width_${width} COMMAND vkmocap_tests --gtest_filter=*Gemm*:*Gemv*:*Elementwise*:*Conv*:*Pool*:*LayoutOps*:*Training*)
  set_tests_properties(kernels_vector_width_${width} PROPERTIES
    ENVIRONMENT "${VKMOCAP_TEST_ENV};LP_NATIVE_VECTOR_WIDTH=${width}")
endforeach()

add_executable(vkmocap_model_tests models/test_checkpoint.cpp models/formats/test_npy.cpp)
target_include_directories(vkmocap_model_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(vkmocap_model_tests PRIVATE VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vkmocap_model_tests PRIVATE vkmocap_models GTest::gtest_main)
add_test(NAME models COMMAND vkmocap_model_tests)

# Regressors against PyTorch: the references are made at test time with Debian's python3-torch.
add_executable(vkmocap_regressor_tests models/test_regressors.cpp vulkan_test.cpp)
target_include_directories(vkmocap_regressor_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vkmocap_regressor_tests PRIVATE vkmocap_models GTest::gtest_main)
target_compile_definitions(vkmocap_regressor_tests PRIVATE VKMOCAP_BINARY="$<TARGET_FILE:vkmocap>"
  VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vkmocap_regressor_tests PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(vkmocap_regressor_tests vkmocap)
set(VKMOCAP_FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
add_test(NAME make_regressor_reference
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/make_regressor_reference.py ${VKMOCAP_FIXTURE_DIR})
set_tests_properties(make_regressor_reference PROPERTIES FIXTURES_SETUP regressor_reference)
add_test(NAME regressors COMMAND vkmocap_regressor_tests)
set_tests_properties(regressors PROPERTIES FIXTURES_REQUIRED regressor_reference
  ENVIRONMENT "${VKMOCAP_TEST_ENV};VKMOCAP_FIXTURES=${VKMOCAP_FIXTURE_DIR}")
# The plain-layout ResNet-50 (im2col + GEMM, what GPUs run) on lavapipe too.
add_test(NAME regressors_plain_layout COMMAND vkmocap_regressor_tests --gtest_filter=RegressorTest.*)
set_tests_properties(regressors_plain_layout PROPERTIES FIXTURES_REQUIRED regressor_reference
  ENVIRONMENT "${VKMOCAP_TEST_ENV};VKMOCAP_FIXTURES=${VKMOCAP_FIXTURE_DIR};VKMOCAP_RESNET_LAYOUT=plain")
foreach(width 128 256 512)
  add_test(NAME regressors_vector_width_${width} COMMAND vkmocap_regressor_tests --gtest_filter=RegressorTest.*)
  set_tests_properties(regressors_vector_width_${width} PROPERTIES FIXTURES_REQUIRED regressor_reference
    ENVIRONMENT "${VKMOCAP_TEST_ENV};VKMOCAP_FIXTURES=${VKMOCAP_FIXTURE_DIR};LP_NATIVE_VECTOR_WIDTH=${width}")
endforeach()

add_executable(vkmocap_pipeline_tests host/regress/test_crops.cpp host/regress/test_weak_perspective.cpp host/regress/test_hand_wrist.cpp host/integrate/test_integration.cpp host/integrate/test_wrist.cpp host/render/test_renderer.cpp
  host/detect/test_detection.cpp host/detect/test_landmark_smoothing.cpp host/fit/test_fitting.cpp host/face/test_face.cpp host/face/test_face_mesh.cpp host/face/test_eyes.cpp host/io/test_frame_source.cpp host/io/test_detections_json.cpp
  host/track/test_tracker.cpp host/track/test_track_memory.cpp host/smooth/test_smoothing.cpp host/animation/test_animation.cpp host/io/test_overlay_video.cpp host/batch/test_batch.cpp vulkan_test.cpp)
target_include_directories(vkmocap_pipeline_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(vkmocap_pipeline_tests PRIVATE VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vkmocap_pipeline_tests PRIVATE vkmocap_host GTest::gtest_main nlohmann_json::nlohmann_json)
add_test(NAME pipeline COMMAND vkmocap_pipeline_tests)
# The Vulkan render path on lavapipe at 8 lanes (at 16 lanes LLVM 15 crashes
# compiling graphics pipelines on some CPUs, so vkmocap draws on the host there).
add_test(NAME renderer_vulkan_8_lanes COMMAND vkmocap_pipeline_tests --gtest_filter=Paths/RendererTest.*)
set_tests_properties(renderer_vulkan_8_lanes PROPERTIES ENVIRONMENT "LP_NATIVE_VECTOR_WIDTH=256;${VKMOCAP_TEST_ENV}")
set_tests_properties(pipeline PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}")

add_test(NAME smplx COMMAND vkmocap_smplx_tests)
set_tests_properties(smplx PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}")
foreach(width 128 256 512)
  add_test(NAME smplx_kernels_vector_width_${width} COMMAND vkmocap_smplx_tests --gtest_filter=*Vulkan*)
  set_tests_properties(smplx_kernels_vector_width_${width} PROPERTIES
    ENVIRONMENT "${VKMOCAP_TEST_ENV};LP_NATIVE_VECTOR_WIDTH=${width}")
endforeach()

# The CLI: `devices` lists a device; a missing driver is a clear error.
add_test(NAME cli_devices COMMAND vkmocap devices)
set_tests_properties(cli_devices PROPERTIES PASS_REGULAR_EXPRESSION "\\* \\[[0-9]+\\]")
add_test(NAME cli_no_driver COMMAND vkmocap devices)
set_tests_properties(cli_no_driver PROPERTIES ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json"
  WILL_FAIL TRUE)
add_test(NAME cli_no_driver_message COMMAND sh -c "$<TARGET_FILE:vkmocap> devices 2>&1 | grep -q 'no Vulkan driver'")
set_tests_properties(cli_no_driver_message PROPERTIES ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json")
add_test(NAME cli_selfcheck COMMAND vkmocap --validation selfcheck)
set_tests_properties(cli_selfcheck PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" FAIL_REGULAR_EXPRESSION "validation")
add_test(NAME cli_bad_usage COMMAND vkmocap no-such-command)
set_tests_properties(cli_bad_usage PROPERTIES WILL_FAIL TRUE)

# MediaPipe's TFLite models against a real TFLite runtime (models fetched by setup).
add_executable(vkmocap_tflite_tests models/test_tflite.cpp models/test_mlp.cpp vulkan_test.cpp)
target_include_directories(vkmocap_tflite_tests PRIVATE ${PROJECT_SOURCE_DIR} ${FLATBUFFERS_INCLUDE_DIR})
target_compile_definitions(vkmocap_tflite_tests PRIVATE VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vkmocap_tflite_tests PRIVATE vkmocap_models GTest::gtest_main nlohmann_json::nlohmann_json)
add_test(NAME tflite COMMAND vkmocap_tflite_tests)
set_tests_properties(tflite PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}")
# The plain layout (what GPUs run) on lavapipe too; the default there is C4.
add_test(NAME tflite_plain_layout COMMAND vkmocap_tflite_tests --gtest_filter=*Golden*)
set_tests_properties(tflite_plain_layout PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV};VKMOCAP_TFLITE_LAYOUT=plain")
foreach(width 128 256)
  add_test(NAME tflite_vector_width_${width} COMMAND vkmocap_tflite_tests --gtest_filter=*Golden*hand_landmark*:*Golden*face*:*Golden*palm*)
  set_tests_properties(tflite_vector_width_${width} PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV};LP_NATIVE_VECTOR_WIDTH=${width}")
  add_test(NAME tflite_plain_layout_vector_width_${width} COMMAND vkmocap_tflite_tests --gtest_filter=*Golden*hand_landmark*:*Golden*face*:*Golden*palm*)
  set_tests_properties(tflite_plain_layout_vector_width_${width} PROPERTIES
    ENVIRONMENT "${VKMOCAP_TEST_ENV};LP_NATIVE_VECTOR_WIDTH=${width};VKMOCAP_TFLITE_LAYOUT=plain")
endforeach()

# `vkmocap infer --outputs`: only the pose landmarks the detector reads, equal to the golden TFLite outputs.
add_test(NAME cli_infer_outputs COMMAND sh -c "$<TARGET_FILE:vkmocap> --validation infer --model ${PROJECT_SOURCE_DIR}/data/mediapipe/pose_landmark_full.tflite --input ${PROJECT_SOURCE_DIR}/../shared/golden/mediapipe/pose_landmark_full__messi5.npz --outputs 0,1,4 --out ${CMAKE_CURRENT_BINARY_DIR}/infer_outputs.npz && /usr/bin/python3 -c \"import numpy as np; o = np.load('${CMAKE_CURRENT_BINARY_DIR}/infer_outputs.npz'); g = np.load('${PROJECT_SOURCE_DIR}/../shared/golden/mediapipe/pose_landmark_full__messi5.npz'); assert len(o.files) == 3, o.files; [np.testing.assert_allclose(o[k].ravel(), g[k].ravel(), rtol=0, atol=1e-3 * max(1, abs(g[k]).max())) for k in o.files]\""
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_infer_outputs PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" FAIL_REGULAR_EXPRESSION "validation message")

# Built-in detection and the optimisation on real pictures (opencv-doc), through the CLI.
set(VKMOCAP_SAMPLES /usr/share/doc/opencv-doc/examples/data)
add_test(NAME cli_detect_messi5 COMMAND sh -c "$<TARGET_FILE:vkmocap> detect --input ${VKMOCAP_SAMPLES}/messi5.jpg --out ${CMAKE_CURRENT_BINARY_DIR}/detect_messi5 && python3 -c \"import json; p = json.load(open('${CMAKE_CURRENT_BINARY_DIR}/detect_messi5/messi5_keypoints.json'))['people']; assert len(p) == 1 and len(p[0]['pose_keypoints_2d']) == 75 and len(p[0]['face_keypoints_2d']) == 210; k = p[0]['pose_keypoints_2d']; assert 180 < k[3] < 300 and 60 < k[4] < 200, k[3:5]\""
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_detect_messi5 PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" FAIL_REGULAR_EXPRESSION "validation message")
add_test(NAME cli_detect_vtest_pedestrians COMMAND sh -c "$<TARGET_FILE:vkmocap> detect --input ${VKMOCAP_SAMPLES}/vtest.avi --end-frame 9 --out ${CMAKE_CURRENT_BINARY_DIR}/detect_vtest && python3 -c \"import json; n = [len(json.load(open('${CMAKE_CURRENT_BINARY_DIR}/detect_vtest/vtest_%06d_keypoints.json' % f))['people']) for f in range(10)]; assert min(n) >= 3, n\""
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_detect_vtest_pedestrians PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" FAIL_REGULAR_EXPRESSION "validation message")
add_test(NAME cli_run_optimize_messi5 COMMAND sh -c "$<TARGET_FILE:vkmocap> run --input ${VKMOCAP_SAMPLES}/messi5.jpg --integration optimize --out ${CMAKE_CURRENT_BINARY_DIR}/run_optimize --profile 2>&1 | tee /dev/stderr | python3 -c \"import re, sys; e = [float(x) for x in re.findall(r'mean keypoint error ([0-9.]+) px', sys.stdin.read())]; assert e and e[0] < 12, e\""
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_run_optimize_messi5 PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" FAIL_REGULAR_EXPRESSION "validation message")

# `vkmocap wrist apply` with the default weights that setup trains.
add_test(NAME cli_wrist_apply COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/wrist_apply.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/wrist_default.npz ${PROJECT_SOURCE_DIR}/data/smplx_default.npz
  ${CMAKE_CURRENT_BINARY_DIR}/wrist_apply)
set_tests_properties(cli_wrist_apply PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}")

# The face stage on MediaPipe's 468-point face mesh through detect and run.
add_test(NAME cli_face_mesh COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/face_mesh.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/smplx_default.npz ${PROJECT_SOURCE_DIR}/data/mediapipe
  ${CMAKE_CURRENT_BINARY_DIR}/face_mesh)
set_tests_properties(cli_face_mesh PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" FAIL_REGULAR_EXPRESSION "validation message")

# FM-WI on arms of fitted photos and video frames it never trained on (bench/bench_wrist_photos.sh).
add_test(NAME cli_wrist_photo_arms COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/wrist_photo_arms.py
  ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:vkmocap> ${PROJECT_SOURCE_DIR}/data/wrist_default.npz
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_wrist_photo_arms PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" FAIL_REGULAR_EXPRESSION "validation message")

# The CLI's exit codes and messages on bad inputs (empty and fake images,
# frame ranges, a truncated video, --out that is a file).
add_test(NAME cli_contract COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/contract.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/smplx_default.npz ${CMAKE_CURRENT_BINARY_DIR}/cli_contract)
set_tests_properties(cli_contract PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}")

# Video as motion: tracking, warm starts, smoothing, the per-track file.
add_test(NAME cli_video_motion COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/video_motion.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/smplx_default.npz ${CMAKE_CURRENT_BINARY_DIR}/video_motion)
set_tests_properties(cli_video_motion PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Animation export (glb, bvh, fbx), loaded by the Khronos glTF validator and
# by Blender headless, which the test command installs (test-tools/: npm).
add_test(NAME cli_animation_export COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/animation_export.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/smplx_default.npz ${CMAKE_CURRENT_BINARY_DIR}/animation_export
  ${PROJECT_BINARY_DIR}/test-tools)
set_tests_properties(cli_animation_export PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" SKIP_RETURN_CODE 77
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Batches of inputs (vkmocap batch): each input's folder as `run` writes it,
# bad inputs failing alone, re-runs skipping finished inputs, shards and a
# stopped-and-resumed run giving the same files byte for byte. The inputs are
# cut from opencv-doc's vtest.avi by make_clip.
find_package(OpenCV REQUIRED core imgcodecs videoio)
add_executable(vkmocap_make_clip tools/make_clip.cpp)
target_include_directories(vkmocap_make_clip PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vkmocap_make_clip PRIVATE ${OpenCV_LIBS})
add_test(NAME cli_batch COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/batch.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/smplx_default.npz ${CMAKE_CURRENT_BINARY_DIR}/batch
  $<TARGET_FILE:vkmocap_make_clip>)
set_tests_properties(cli_batch PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} RUN_SERIAL TRUE)

# vkmocap warmup builds every pipeline the default run and detection on a
# video use, on fresh caches (the driver's in a folder without parents).
add_test(NAME cli_warmup COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/warmup.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/smplx_default.npz ${CMAKE_CURRENT_BINARY_DIR}/warmup)
set_tests_properties(cli_warmup PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The same batch as a Slurm job array on a real one-node cluster (Debian's
# slurm-wlm and munge, which the test command installs; the test starts and
# stops its own slurmctld, slurmd and munged, as root): one task requeued in
# the middle of an input, the merge as a dependent job, the outputs equal to
# one process's byte for byte.
add_test(NAME cli_slurm_batch COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/slurm_batch.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/smplx_default.npz ${CMAKE_CURRENT_BINARY_DIR}/slurm_batch
  $<TARGET_FILE:vkmocap_make_clip> ${PROJECT_SOURCE_DIR}/scripts/slurm)
set_tests_properties(cli_slurm_batch PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" SKIP_RETURN_CODE 77
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT 1200 RUN_SERIAL TRUE)

# The soak: all 795 frames of vtest.avi with built-in detection and the
# optimiser under the validation layer (its object tracker fails the run on
# any Vulkan object left alive), resident memory and file descriptors sampled
# at every frame, judged by each 100-frame block's floor (tests/soak/soak.py; about 5-9 minutes here). It may run
# beside the fuzz run (one libFuzzer process at a time) and lighter tests.
add_test(NAME soak_vtest COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/soak/soak.py
  $<TARGET_FILE:vkmocap> ${PROJECT_SOURCE_DIR}/data/smplx_default.npz ${CMAKE_CURRENT_BINARY_DIR}/soak)
set_tests_properties(soak_vtest PROPERTIES ENVIRONMENT "${VKMOCAP_TEST_ENV}" TIMEOUT 3600 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The file readers under libFuzzer with ASan and UBSan, 20 s each on seeds made
# from valid files (tests/fuzz/run.sh; an hour each before a release:
# `bash tests/fuzz/run.sh 3600`).
add_test(NAME fuzz_readers COMMAND bash ${PROJECT_SOURCE_DIR}/tests/fuzz/run.sh 20)
set_tests_properties(fuzz_readers PROPERTIES TIMEOUT 1200)

# The test suite again with ASan and UBSan (tests/sanitize/run.sh: its own
# build in build-asan/, the validation layer still required), alone.
add_test(NAME sanitizer_suite COMMAND bash ${PROJECT_SOURCE_DIR}/tests/sanitize/run.sh)
set_tests_properties(sanitizer_suite PROPERTIES TIMEOUT 3600 RUN_SERIAL TRUE)
