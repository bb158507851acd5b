# File readers (formats/: npy/npz, pickle, PyTorch checkpoints, TFLite, MediaPipe's canonical face mesh): plain
# C++ over bytes, no device. smplx/ links this library alone.
add_library(vkmocap_formats STATIC formats/npz.cpp formats/pickle.cpp formats/checkpoint.cpp formats/tflite_model.cpp
  formats/mediapipe_operators.cpp formats/face_geometry.cpp)
target_include_directories(vkmocap_formats PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${FLATBUFFERS_INCLUDE_DIR})
target_link_libraries(vkmocap_formats PUBLIC PkgConfig::LIBZIP Eigen3::Eigen ${FLATBUFFERS_LIBRARY})

# The networks on the Vulkan engine: ResNet-50 and FrankMocap's heads, TFLite graphs.
add_library(vkmocap_models STATIC rotations.cpp heads.cpp resnet50.cpp regressors.cpp mlp.cpp
  tflite/network.cpp tflite/layout.cpp tflite/operator_table.cpp tflite/ops_convolution.cpp tflite/ops_elementwise.cpp
  tflite/ops_pooling.cpp tflite/ops_shape.cpp tflite/ops_mediapipe.cpp)
target_include_directories(vkmocap_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vkmocap_models PUBLIC vkmocap_formats Eigen3::Eigen vkmocap_compute)
