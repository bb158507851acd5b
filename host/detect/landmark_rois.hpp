#pragma once
// The crops MediaPipe's graphs derive from a detection or from landmarks,
// each as the golden README states it.
#include <opencv2/core.hpp>

#include <vector>

#include "host/detect/image_roi.hpp"
#include "host/detect/ssd_decoder.hpp"

namespace vkm::host::detect {

// Pose: centre kp0 (mid-hip), size 2|kp1 - kp0| turned so kp0 -> kp1 points up, x 1.25.
Roi pose_roi(cv::Point2d hip_centre, cv::Point2d scale_point);
// Hand from a palm detection: rotation kp0 -> kp2 (wrist -> middle finger) up,
// shifted half its height toward the fingers, square, x 2.6.
Roi hand_roi_from_palm(const Detection& palm);
// Hand from the pose (holistic): the middle finger's base estimated as
// (2 index + pinky) / 3, a square of twice its distance to the wrist turned
// wrist -> middle up, x 2.7, shifted 0.1 toward the fingers.
Roi hand_roi_from_pose(cv::Point2d wrist, cv::Point2d index, cv::Point2d pinky);
// Face from pose points 0-10 (holistic): their box, eyes (5 -> 2) level, x 3.
Roi face_roi_from_pose(const std::vector<cv::Point2d>& points_0_to_10);
// Face mesh crop from a face detection: its box, eyes (kp0 -> kp1) level, square, x 1.5.
Roi face_roi_from_detection(const Detection& face);
// The next frame's face mesh crop from this frame's mesh (MediaPipe's face
// tracking): the 468 points' box, eye corners 33 -> 263 level, square, x 1.5.
Roi face_roi_from_mesh(const std::vector<cv::Point2d>& mesh);

}  // namespace vkm::host::detect
