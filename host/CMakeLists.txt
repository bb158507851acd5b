# The application: pipeline, integration, I/O and the `vkmocap` CLI.
find_package(OpenCV REQUIRED core imgproc imgcodecs videoio)
find_package(Ceres REQUIRED)

# The pipeline's pieces, shared by the CLI and the tests.
add_library(vkmocap_host STATIC crops.cpp copy_paste.cpp weak_perspective.cpp frame_source.cpp detections_json.cpp pipeline.cpp overlay.cpp output_writer.cpp mesh_renderer.cpp device_crops.cpp image_roi.cpp ssd_decoder.cpp holistic_detector.cpp landmark_rois.cpp openpose_keypoints.cpp skeleton_overlay.cpp body_fitter.cpp overlay_sink.cpp)
target_include_directories(vkmocap_host PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vkmocap_host PUBLIC ${OpenCV_LIBS} vkmocap_models vkmocap_smplx PRIVATE nlohmann_json::nlohmann_json Ceres::ceres)
add_executable(vkmocap main.cpp command_devices.cpp command_selfcheck.cpp command_smplx.cpp command_regress.cpp command_infer.cpp command_detect.cpp command_run.cpp mesh_preview.cpp)
target_link_libraries(vkmocap PRIVATE vkmocap_host vkmocap_compute vkmocap_smplx vkmocap_models CLI11::CLI11 ${OpenCV_LIBS})
target_include_directories(vkmocap PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(vkmocap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
