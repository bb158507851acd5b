#pragma once
// MediaPipe's landmarks as the OpenPose keypoints the rest of the pipeline
// reads (one interface for built-in detection and OpenPose JSON): BODY_25
// from BlazePose's 33 points, 21 per hand (the same order in both), and the
// 70 face points (68 iBUG points + 2 pupils) picked from the 468-point mesh.
#include <optional>
#include <vector>

#include "host/io/detections_json.hpp"
#include "host/detect/face_mesh_ibug.hpp"
#include "host/detect/holistic_detector.hpp"

namespace vkm::host::detect {

// kOpenPoseKeypoints values: BODY_25, left hand, right hand, face.
std::vector<Keypoint> openpose_keypoints(const PersonLandmarks& person);
// BODY_25 world points (metres, relative to the mid-hip) from BlazePose's world landmarks.
std::vector<Eigen::Vector3f> openpose_world(const PersonLandmarks& person);
// The detections the rest of the pipeline reads (keypoints, boxes, world
// points), one per person whose body keypoints make a box.
std::vector<PersonDetection> person_detections(const std::vector<PersonLandmarks>& people);

}  // namespace vkm::host::detect
