# Weight and array readers (and, later, network definitions).
add_library(vkmocap_models STATIC npz.cpp tflite_model.cpp tflite_network.cpp pickle.cpp checkpoint.cpp rotations.cpp heads.cpp resnet50.cpp regressors.cpp)
target_include_directories(vkmocap_models PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${FLATBUFFERS_INCLUDE_DIR})
target_link_libraries(vkmocap_models PUBLIC PkgConfig::LIBZIP Eigen3::Eigen vkmocap_compute)
