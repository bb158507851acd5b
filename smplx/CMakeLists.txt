# The SMPL-X body model: loading, the CPU reference forward pass and the
# Vulkan forward pass. It knows nothing of networks.
add_library(vkmocap_smplx STATIC model.cpp forward.cpp params_file.cpp vulkan_forward.cpp parts.cpp
  default_model.cpp default_model/skeleton.cpp default_model/surface.cpp default_model/blend_shapes.cpp)
target_include_directories(vkmocap_smplx PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vkmocap_smplx PUBLIC Eigen3::Eigen vkmocap_formats vkmocap_compute PRIVATE nlohmann_json::nlohmann_json)
