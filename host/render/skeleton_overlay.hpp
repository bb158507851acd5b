#pragma once
// Draws OpenPose-ordered keypoints over a frame: the BODY_25 limbs, the hand
// skeletons and the face points.
#include <opencv2/core.hpp>

#include <vector>

#include "host/io/detections_json.hpp"

namespace vkm::host::render {

cv::Mat draw_skeletons(const cv::Mat& bgr, const std::vector<PersonDetection>& people, float min_confidence = 0.3f);

}  // namespace vkm::host::render
