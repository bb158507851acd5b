# The Vulkan compute runtime and the C++ side of every kernel. It knows
# nothing of SMPL-X or of networks.
add_library(vkmocap_compute STATIC
  error.cpp instance.cpp device.cpp memory_pool.cpp kernel.cpp context.cpp
  tensor.cpp sequence.cpp gemm.cpp elementwise.cpp conv2d.cpp conv2d_c4.cpp conv_depthwise_c4.cpp gemv.cpp tensor_pool.cpp layout_ops.cpp
  landmark_crops.cpp training.cpp)
target_include_directories(vkmocap_compute PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vkmocap_compute PUBLIC Vulkan::Vulkan vkmocap_shaders)
