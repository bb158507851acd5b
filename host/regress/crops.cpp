#include "host/regress/crops.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace vkm::host::regress {
namespace {

// The part of `image` inside [ul, br) on a zero canvas of that size.
cv::Mat canvas_of(const cv::Mat& image, cv::Point ul, cv::Size size) {
  cv::Mat canvas = cv::Mat::zeros(size, image.type());
  cv::Rect in_image = cv::Rect(ul, size) & cv::Rect(0, 0, image.cols, image.rows);
  if (in_image.area() > 0) image(in_image).copyTo(canvas(cv::Rect(in_image.tl() - ul, in_image.size())));
  return canvas;
}

std::vector<float> chw(const cv::Mat& img, const float mean[3], const float stddev[3]) {
  std::vector<float> out(3 * kCropSize * kCropSize);
  for (int y = 0; y < kCropSize; ++y)
    for (int x = 0; x < kCropSize; ++x) {
      const cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c)
        out[(std::size_t(c) * kCropSize + y) * kCropSize + x] = (float(p[c]) / 255.f - mean[c]) / stddev[c];
    }
  return out;
}

}  // namespace

bool body_crop_geometry(const Box& box, BodyCrop& crop) {
  crop.center = {box.x + box.w / 2, box.y + box.h / 2};
  crop.scale = std::max(box.w, box.h) / 200.0 * 1.2;
  const double half = crop.scale * 200.0 / 2;
  crop.ul = {int(std::trunc(crop.center.x - half)), int(std::trunc(crop.center.y - half))};
  crop.br = {int(std::trunc(crop.center.x + half)), int(std::trunc(crop.center.y + half))};
  const cv::Size size(crop.br.x - crop.ul.x, crop.br.y - crop.ul.y);
  if (size.width < 20 || size.height < 20) return false;
  crop.scale_ratio = double(kCropSize) / size.height;
  crop.top_left = crop.ul;
  return true;
}

bool crop_body(const cv::Mat& image, const Box& box, BodyCrop& crop) {
  if (!body_crop_geometry(box, crop)) return false;
  const cv::Size size(crop.br.x - crop.ul.x, crop.br.y - crop.ul.y);
  cv::Mat rgb;
  cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  cv::resize(canvas_of(rgb, crop.ul, size), crop.rgb, cv::Size(kCropSize, kCropSize), 0, 0, cv::INTER_LINEAR);
  static const float mean[3] = {0.485f, 0.456f, 0.406f}, stddev[3] = {0.229f, 0.224f, 0.225f};
  crop.input = chw(crop.rgb, mean, stddev);
  return true;
}

bool hand_crop_geometry(cv::Size image, const Box& box, bool left, HandCrop& crop) {
  int min_x = int(box.x), min_y = int(box.y), width = int(box.w), height = int(box.h);
  int max_x = min_x + width, max_y = min_y + height;
  if (width > height) {
    const int margin = (width - height) / 2;
    min_y = std::max(min_y - margin, 0), max_y = std::min(max_y + margin, image.height);
  } else {
    const int margin = (height - width) / 2;
    min_x = std::max(min_x - margin, 0), max_x = std::min(max_x + margin, image.width);
  }
  const int margin = int(0.3 * (max_y - min_y));
  min_y = std::max(min_y - margin, 0), max_y = std::min(max_y + margin, image.height);
  min_x = std::max(min_x - margin, 0), max_x = std::min(max_x + margin, image.width);
  if (max_x - min_x < 1 || max_y - min_y < 1) return false;
  crop.processed = cv::Rect(min_x, min_y, max_x - min_x, max_y - min_y);
  crop.scale_ratio = double(kCropSize) / std::max(crop.processed.width, crop.processed.height);
  crop.top_left = {min_x, min_y};
  crop.left = left;
  return true;
}

bool crop_hand(const cv::Mat& image, const Box& box, bool left, HandCrop& crop) {
  if (!hand_crop_geometry(image.size(), box, left, crop)) return false;
  const int side = std::max(crop.processed.width, crop.processed.height);
  cv::Mat square = cv::Mat::zeros(side, side, image.type());
  image(crop.processed).copyTo(square(cv::Rect(0, 0, crop.processed.width, crop.processed.height)));
  cv::resize(square, crop.bgr, cv::Size(kCropSize, kCropSize), 0, 0, cv::INTER_LINEAR);
  if (left) cv::flip(crop.bgr, crop.bgr, 1);
  static const float mean[3] = {0.5f, 0.5f, 0.5f}, stddev[3] = {0.5f, 0.5f, 0.5f};
  crop.input = chw(crop.bgr, mean, stddev);
  return true;
}

}  // namespace vkm::host::regress
