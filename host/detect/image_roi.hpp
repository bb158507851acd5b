#pragma once
// Regions of interest and the image-to-tensor step of MediaPipe's graphs
// (ImageToTensorCalculator, DetectionsToRects, RectTransformation), as the
// golden README describes them. A region is a rotated rectangle in pixels;
// its rotation r makes the rectangle's x axis point along (cos r, sin r) in
// the image (y down), so positive r turns it clockwise on screen.
#include <opencv2/core.hpp>

#include <vector>

namespace vkm::host::detect {

struct Roi {
  double cx = 0, cy = 0, w = 0, h = 0, rotation = 0;
};

// The rotation that turns the direction p0 -> p1 to `target` radians
// (MediaPipe: target - atan2(-(y1 - y0), x1 - x0), normalised to [-pi, pi)).
double rotation_between(cv::Point2d p0, cv::Point2d p1, double target);

// RectTransformation: shift by (shift_x * w, shift_y * h) in the rectangle's
// own frame, make it square on its long side if asked, then scale.
Roi transform_roi(Roi roi, double scale, double shift_x = 0, double shift_y = 0, bool square_long = true);

enum class Border { zero, replicate };

struct TensorCrop {
  std::vector<float> nhwc;      // size x size x 3, RGB, in [lo, hi]
  cv::Matx33d image_to_tensor;  // pixel -> tensor pixel (letterbox included)
  Roi roi;                      // after the letterbox enlargement
  cv::Point2d to_image(cv::Point2d tensor_px) const;
  double tensor_px_per_image_px() const;
};

// Warps `rgb` (8-bit, 3 channels) under `roi` to a size x size tensor with
// INTER_LINEAR; keep_aspect enlarges the ROI to a square first (the letterbox).
TensorCrop crop_to_tensor(const cv::Mat& rgb, Roi roi, int size, bool keep_aspect, Border border, float lo, float hi);

}  // namespace vkm::host::detect
