#pragma once
// What the detection stage knows about one person in one frame, and what every
// later stage reads: the body box, optional hand boxes, OpenPose-ordered 2D
// keypoints, the detector's 3D body points, and a track id.
#include <Eigen/Dense>

#include <cstddef>
#include <optional>
#include <vector>

namespace vkm::host {

struct Box {
  double x = 0, y = 0, w = 0, h = 0;  // top-left corner and size, pixels
};

struct Keypoint {
  float x = 0, y = 0, confidence = 0;
};

// OpenPose order: BODY_25, left hand 21, right hand 21, face 70.
constexpr std::size_t kBodyKeypoints = 25, kHandKeypoints = 21, kFaceKeypoints = 70;
constexpr std::size_t kLeftHandFirst = kBodyKeypoints, kRightHandFirst = kLeftHandFirst + kHandKeypoints;
constexpr std::size_t kFaceFirst = kRightHandFirst + kHandKeypoints;
constexpr std::size_t kOpenPoseKeypoints = kFaceFirst + kFaceKeypoints;
constexpr std::size_t kFaceMeshKeypoints = 468;
constexpr std::size_t kIrisKeypoints = 10;

struct PersonDetection {
  Box body;
  std::optional<Box> left_hand, right_hand;
  // OpenPose order (kOpenPoseKeypoints values; empty when only boxes are given).
  std::vector<Keypoint> keypoints;
  // BODY_25 points in metres relative to the mid-hip, image axes (x right, y
  // down, z away from the camera), when the detector gives them (BlazePose's
  // world landmarks); empty otherwise. Confidences are the keypoints'.
  std::vector<Eigen::Vector3f> world;
  // MediaPipe's 468 face-mesh points (image pixels, the face's presence as
  // confidence) when built-in detection found the face; empty otherwise.
  std::vector<Keypoint> face_mesh;
  // MediaPipe's iris points (kIrisKeypoints: the subject's right eye's 5, then
  // the left eye's; the centre first) where the face mesh model gives them.
  std::vector<Keypoint> iris;
  // The same person across the frames of a video (-1: not tracked).
  int track_id = -1;
};

// Box of the keypoints [first, first + count) with confidence above `threshold`,
// or nothing when fewer than two points or a degenerate extent remain.
std::optional<Box> box_of(const std::vector<Keypoint>& points, std::size_t first, std::size_t count, float threshold);

// A person from OpenPose-ordered keypoints: the body box from the body
// keypoints grown by 10% of its long side (the skeleton misses the top of the
// head and the feet), hand boxes from the hand keypoints; none without a body.
std::optional<PersonDetection> detection_from_keypoints(std::vector<Keypoint> keypoints);

}  // namespace vkm::host
