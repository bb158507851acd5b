#include "host/detect/image_roi.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace vkm::host::detect {

double rotation_between(cv::Point2d p0, cv::Point2d p1, double target) {
  const double r = target - std::atan2(-(p1.y - p0.y), p1.x - p0.x);
  return r - 2 * M_PI * std::floor((r + M_PI) / (2 * M_PI));
}

Roi transform_roi(Roi roi, double scale, double shift_x, double shift_y, bool square_long) {
  const double c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  roi.cx += roi.w * shift_x * c - roi.h * shift_y * s;
  roi.cy += roi.w * shift_x * s + roi.h * shift_y * c;
  if (square_long) roi.w = roi.h = std::max(roi.w, roi.h);
  roi.w *= scale, roi.h *= scale;
  return roi;
}

cv::Point2d TensorCrop::to_image(cv::Point2d t) const {
  const cv::Matx33d inv = image_to_tensor.inv();
  const cv::Vec3d p = inv * cv::Vec3d(t.x, t.y, 1.0);
  return {p[0] / p[2], p[1] / p[2]};
}

double TensorCrop::tensor_px_per_image_px() const {
  return std::hypot(image_to_tensor(0, 0), image_to_tensor(1, 0));
}

TensorCrop crop_to_tensor(const cv::Mat& rgb, Roi roi, int size, bool keep_aspect, Border border, float lo, float hi) {
  if (keep_aspect) roi.w = roi.h = std::max(roi.w, roi.h);  // square tensors: the letterbox pads the short side
  TensorCrop crop;
  crop.roi = roi;
  // Rectangle corners in the order cv::boxPoints gives (bottom-left, top-left,
  // top-right, bottom-right of the unrotated box), to the tensor's corners.
  const double c = std::cos(roi.rotation), s = std::sin(roi.rotation);
  auto corner = [&](double u, double v) {  // u, v in units of half width / half height
    const double x = u * roi.w / 2, y = v * roi.h / 2;
    return cv::Point2f(float(roi.cx + x * c - y * s), float(roi.cy + x * s + y * c));
  };
  const cv::Point2f from[4] = {corner(-1, 1), corner(-1, -1), corner(1, -1), corner(1, 1)};
  const float n = float(size);
  const cv::Point2f to[4] = {{0, n}, {0, 0}, {n, 0}, {n, n}};
  const cv::Mat m = cv::getPerspectiveTransform(from, to);
  m.convertTo(cv::Mat(3, 3, CV_64F, crop.image_to_tensor.val), CV_64F);
  cv::Mat warped;
  cv::warpPerspective(rgb, warped, m, cv::Size(size, size), cv::INTER_LINEAR,
                      border == Border::zero ? cv::BORDER_CONSTANT : cv::BORDER_REPLICATE, cv::Scalar::all(0));
  crop.nhwc.resize(std::size_t(size) * size * 3);
  const float step = (hi - lo) / 255.f;
  for (int y = 0; y < size; ++y) {
    const uint8_t* row = warped.ptr<uint8_t>(y);
    for (int i = 0; i < size * 3; ++i) crop.nhwc[std::size_t(y) * size * 3 + i] = row[i] * step + lo;
  }
  return crop;
}

}  // namespace vkm::host::detect
