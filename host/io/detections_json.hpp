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

#include "host/person.hpp"

namespace vkm::host::io {

std::vector<PersonDetection> read_bbox_json(const std::string& path);
std::vector<PersonDetection> read_openpose_json(const std::string& path);

// OpenPose's JSON format (version 1.3): 2D keypoints as x, y, confidence.
void write_openpose_json(const std::string& path, const std::vector<PersonDetection>& people);


}  // namespace vkm::host::io
