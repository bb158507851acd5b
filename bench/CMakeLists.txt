# Benchmarks (Google Benchmark). Results and what was measured: bench/README.md.
find_package(OpenMP)
add_executable(bench_gemm bench_gemm.cpp)
target_link_libraries(bench_gemm PRIVATE vkmocap_compute benchmark::benchmark Eigen3::Eigen)
if(OpenMP_CXX_FOUND)
  target_link_libraries(bench_gemm PRIVATE OpenMP::OpenMP_CXX)  # Eigen's GEMM on both cores
endif()
set_target_properties(bench_gemm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_smplx bench_smplx.cpp)
target_compile_definitions(bench_smplx PRIVATE VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_smplx PRIVATE vkmocap_smplx benchmark::benchmark)
set_target_properties(bench_smplx PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_resnet50 bench_resnet50.cpp)
target_link_libraries(bench_resnet50 PRIVATE vkmocap_models benchmark::benchmark)
set_target_properties(bench_resnet50 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_detection bench_detection.cpp)
target_compile_definitions(bench_detection PRIVATE VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_detection PRIVATE vkmocap_host benchmark::benchmark)
set_target_properties(bench_detection PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_conv_c4 bench_conv_c4.cpp)
target_link_libraries(bench_conv_c4 PRIVATE vkmocap_compute benchmark::benchmark)
set_target_properties(bench_conv_c4 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_wrist bench_wrist.cpp)
target_compile_definitions(bench_wrist PRIVATE VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_wrist PRIVATE vkmocap_host benchmark::benchmark)
set_target_properties(bench_wrist PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_face bench_face.cpp)
target_compile_definitions(bench_face PRIVATE VKMOCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_face PRIVATE vkmocap_host benchmark::benchmark)
set_target_properties(bench_face PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_smoothing bench_smoothing.cpp)
target_link_libraries(bench_smoothing PRIVATE vkmocap_host benchmark::benchmark)
set_target_properties(bench_smoothing PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)

add_executable(bench_core_latency bench_core_latency.cpp)
find_package(Threads REQUIRED)
target_link_libraries(bench_core_latency PRIVATE Threads::Threads)
set_target_properties(bench_core_latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
