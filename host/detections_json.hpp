#pragma once
// Boxes and keypoints from JSON files, the formats FrankMocap and OpenPose write:
//  FrankMocap bbox JSON: {"body_bbox_list": [[x, y, w, h], ...],
//                         "hand_bbox_list": [{"left_hand": [x, y, w, h], "right_hand": [...]}, ...]}
//  OpenPose JSON: {"people": [{"pose_keypoints_2d": [x, y, c] * 25,
//                  "hand_left_keypoints_2d": 21 * 3, "hand_right_keypoints_2d": 21 * 3,
//                  "face_keypoints_2d": 70 * 3}, ...]}
// Boxes from keypoints: the body keypoints' extent grown by 10% of its long side
// (the skeleton misses the top of the head and the feet), and each hand's extent
// (the hand crop adds its own margin). Errors name the file.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "host/crops.hpp"

namespace vkm::host {

struct Keypoint {
  float x = 0, y = 0, confidence = 0;
};

struct PersonDetection {
  Box body;
  std::optional<Box> left_hand, right_hand;
  // OpenPose order: BODY_25, left hand 21, right hand 21, face 70 (empty when not given).
  std::vector<Keypoint> keypoints;
  // BODY_25 points in metres relative to the mid-hip, image axes (x right, y
  // down, z away from the camera), when the detector gives them (BlazePose's
  // world landmarks); empty otherwise. Confidences are the keypoints'.
  std::vector<Eigen::Vector3f> world;
};

constexpr std::size_t kOpenPoseKeypoints = 25 + 21 + 21 + 70;

std::vector<PersonDetection> read_bbox_json(const std::string& path);
std::vector<PersonDetection> read_openpose_json(const std::string& path);

// A person from OpenPose-ordered keypoints: the body box from the body
// keypoints (grown 10%), hand boxes from the hand keypoints; none without a body.
std::optional<PersonDetection> detection_from_keypoints(std::vector<Keypoint> keypoints);
// OpenPose's JSON format (version 1.3): 2D keypoints as x, y, confidence.
void write_openpose_json(const std::string& path, const std::vector<PersonDetection>& people);

// Box of the keypoints with confidence above `threshold`, or nothing.
std::optional<Box> box_of(const std::vector<Keypoint>& points, std::size_t first, std::size_t count, float threshold);

}  // namespace vkm::host
