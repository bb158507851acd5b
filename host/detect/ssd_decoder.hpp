#pragma once
// MediaPipe's SSD detector outputs to detections: anchors (SsdAnchorsCalculator
// with fixed-size anchors), box and keypoint decoding relative to the anchor
// centres, sigmoid scores, and weighted non-maximum suppression.
#include <opencv2/core.hpp>

#include <vector>

#include "host/detect/image_roi.hpp"

namespace vkm::host::detect {

struct Anchor {
  float x = 0, y = 0;  // centre, in [0, 1] of the tensor
};

// Two anchors per layer and location; consecutive layers with the same stride
// share a feature map (their anchors are interleaved per location).
std::vector<Anchor> ssd_anchors(int input_size, const std::vector<int>& strides);

struct Detection {
  float score = 0;
  cv::Rect2d box;                      // image pixels (axis-aligned in the tensor's frame)
  std::vector<cv::Point2d> keypoints;  // image pixels
};

struct DecodeOptions {
  int input_size = 0;
  int keypoints = 0;
  float min_score = 0.5f;
};

// raw: anchors x (4 + 2 * keypoints) regressors; logits: one per anchor.
// Results are mapped from the tensor to the image through `crop`.
std::vector<Detection> decode_detections(const std::vector<float>& raw, const std::vector<float>& logits,
                                         const std::vector<Anchor>& anchors, const DecodeOptions& options,
                                         const TensorCrop& crop);

double iou(const cv::Rect2d& a, const cv::Rect2d& b);

// MediaPipe's WEIGHTED suppression: the best detection absorbs every one that
// overlaps it by more than `iou_threshold`; its box and keypoints become the
// score-weighted mean of the group, its score stays the best one.
std::vector<Detection> weighted_nms(std::vector<Detection> detections, double iou_threshold);

}  // namespace vkm::host::detect
