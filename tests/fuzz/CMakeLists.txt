# libFuzzer harnesses for every file reader, built by tests/fuzz/run.sh in a
# separate clang build (-DVKMOCAP_FUZZ=ON) with ASan and UBSan. The readers
# are compiled into each harness from their sources, so nothing else of the
# project (the device) is needed; only the frame-source harness links OpenCV.
set(FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)
set(FORMATS ${PROJECT_SOURCE_DIR}/models/formats/npz.cpp ${PROJECT_SOURCE_DIR}/models/formats/pickle.cpp
  ${PROJECT_SOURCE_DIR}/models/formats/checkpoint.cpp ${PROJECT_SOURCE_DIR}/models/formats/tflite_model.cpp
  ${PROJECT_SOURCE_DIR}/models/formats/mediapipe_operators.cpp ${PROJECT_SOURCE_DIR}/models/formats/face_geometry.cpp)
function(vkmocap_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${FLATBUFFERS_INCLUDE_DIR})
  target_compile_options(${name} PRIVATE ${FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE PkgConfig::LIBZIP Eigen3::Eigen nlohmann_json::nlohmann_json ${FLATBUFFERS_LIBRARY})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()
vkmocap_fuzzer(fuzz_npy ${FORMATS})
vkmocap_fuzzer(fuzz_npz ${FORMATS})
vkmocap_fuzzer(fuzz_pickle ${FORMATS})
vkmocap_fuzzer(fuzz_checkpoint ${FORMATS})
vkmocap_fuzzer(fuzz_tflite ${FORMATS})
vkmocap_fuzzer(fuzz_face_geometry ${FORMATS})
vkmocap_fuzzer(fuzz_detections_json ${PROJECT_SOURCE_DIR}/host/io/detections_json.cpp ${PROJECT_SOURCE_DIR}/host/person.cpp
  ${PROJECT_SOURCE_DIR}/host/io/atomic_file.cpp)
vkmocap_fuzzer(fuzz_smplx_model ${FORMATS} ${PROJECT_SOURCE_DIR}/smplx/model.cpp ${PROJECT_SOURCE_DIR}/smplx/params_file.cpp
  ${PROJECT_SOURCE_DIR}/smplx/forward.cpp)
vkmocap_fuzzer(fuzz_tracks ${FORMATS} ${PROJECT_SOURCE_DIR}/host/animation/track_motion.cpp ${PROJECT_SOURCE_DIR}/host/body_params.cpp)
vkmocap_fuzzer(fuzz_batch_records ${PROJECT_SOURCE_DIR}/host/batch/batch_inputs.cpp ${PROJECT_SOURCE_DIR}/host/batch/batch_folder.cpp
  ${PROJECT_SOURCE_DIR}/host/batch/batch_merge.cpp ${PROJECT_SOURCE_DIR}/host/io/usage_error.cpp)
find_package(OpenCV REQUIRED core imgproc imgcodecs videoio)
vkmocap_fuzzer(fuzz_frame_source ${PROJECT_SOURCE_DIR}/host/io/frame_source.cpp ${PROJECT_SOURCE_DIR}/host/io/usage_error.cpp)
target_include_directories(fuzz_frame_source PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(fuzz_frame_source PRIVATE ${OpenCV_LIBS})
