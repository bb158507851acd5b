# The application: the pipeline's stages, one folder each (namespace = folder),
# composed by the `vkmocap` CLI.
find_package(OpenCV REQUIRED core imgproc imgcodecs videoio)
find_package(Ceres REQUIRED)

add_library(vkmocap_host STATIC
  person.cpp body_params.cpp pipeline.cpp
  track/tracker.cpp smooth/one_euro.cpp smooth/motion_vector.cpp smooth/motion_smoother.cpp smooth/window_smoother.cpp smooth/whittaker.cpp smooth/keypoint_window.cpp smooth/offline_smoother.cpp
  detect/holistic_detector.cpp detect/ssd_decoder.cpp detect/image_roi.cpp detect/landmark_rois.cpp detect/landmark_smoothing.cpp
  detect/openpose_keypoints.cpp
  regress/crops.cpp regress/device_crops.cpp regress/weak_perspective.cpp regress/regression.cpp regress/hand_wrist.cpp regress/world_translation.cpp
  integrate/integrator.cpp integrate/copy_paste.cpp integrate/copy_paste_integrator.cpp
  integrate/optimize_integrator.cpp integrate/arm.cpp integrate/wrist_network.cpp integrate/wrist_training.cpp
  integrate/wrist_integrator.cpp
  fit/body_fitter.cpp fit/rig.cpp fit/arm_fitter.cpp
  face/face_points.cpp face/face_fitter.cpp face/eye_fitter.cpp face/face_stage.cpp face/mesh_correspondence.cpp
  render/mesh_renderer.cpp render/cpu_rasterizer.cpp render/overlay.cpp render/skeleton_overlay.cpp render/mesh_preview.cpp
  io/frame_source.cpp io/usage_error.cpp io/atomic_file.cpp io/detections_json.cpp io/params_writers.cpp io/mesh_writer.cpp io/keypoints_writer.cpp
  io/overlay_writer.cpp io/tracks_writer.cpp
  animation/joint_names.cpp animation/track_motion.cpp animation/animated_body.cpp animation/gltf_writer.cpp
  animation/bvh_writer.cpp animation/blender_fbx.cpp animation/exporter.cpp
  batch/batch_inputs.cpp batch/batch_folder.cpp batch/batch_merge.cpp)
# The Blender script FBX export runs, built into the binary so an installed vkmocap has it.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/blender/glb_to_fbx.py)
file(READ ${PROJECT_SOURCE_DIR}/scripts/blender/glb_to_fbx.py VKM_GLB_TO_FBX_SCRIPT)
configure_file(animation/glb_to_fbx_script.hpp.in ${PROJECT_BINARY_DIR}/generated/host/animation/glb_to_fbx_script.hpp @ONLY)
target_include_directories(vkmocap_host PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS} PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(vkmocap_host PUBLIC ${OpenCV_LIBS} vkmocap_models vkmocap_smplx PRIVATE nlohmann_json::nlohmann_json Ceres::ceres)

add_executable(vkmocap cli/main.cpp cli/command_devices.cpp cli/command_selfcheck.cpp cli/command_smplx.cpp
  cli/command_regress.cpp cli/command_infer.cpp cli/command_detect.cpp cli/command_run.cpp cli/command_export.cpp cli/command_wrist.cpp cli/command_batch.cpp cli/command_warmup.cpp cli/driver_shader_cache.cpp
  cli/interrupt.cpp)
target_link_libraries(vkmocap PRIVATE vkmocap_host vkmocap_compute vkmocap_smplx vkmocap_models CLI11::CLI11 ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(vkmocap PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(vkmocap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
