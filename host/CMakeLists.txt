# The application: pipeline, integration, I/O and the `vkmocap` CLI.
add_executable(vkmocap main.cpp command_devices.cpp command_selfcheck.cpp command_smplx.cpp)
target_link_libraries(vkmocap PRIVATE vkmocap_compute vkmocap_smplx CLI11::CLI11)
set_target_properties(vkmocap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
