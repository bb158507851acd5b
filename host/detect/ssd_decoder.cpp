#include "host/detect/ssd_decoder.hpp"

#include <algorithm>
#include <cmath>

namespace vkm::host::detect {

std::vector<Anchor> ssd_anchors(int input_size, const std::vector<int>& strides) {
  std::vector<Anchor> anchors;
  for (std::size_t layer = 0; layer < strides.size();) {
    std::size_t last = layer;
    while (last + 1 < strides.size() && strides[last + 1] == strides[layer]) ++last;
    const int per_location = int(2 * (last - layer + 1));
    const int fm = (input_size + strides[layer] - 1) / strides[layer];
    for (int y = 0; y < fm; ++y)
      for (int x = 0; x < fm; ++x)
        for (int a = 0; a < per_location; ++a) anchors.push_back({(x + 0.5f) / fm, (y + 0.5f) / fm});
    layer = last + 1;
  }
  return anchors;
}

std::vector<Detection> decode_detections(const std::vector<float>& raw, const std::vector<float>& logits,
                                         const std::vector<Anchor>& anchors, const DecodeOptions& o,
                                         const TensorCrop& crop) {
  const std::size_t stride = 4 + 2 * std::size_t(o.keypoints);
  std::vector<Detection> out;
  if (raw.size() < anchors.size() * stride || logits.size() < anchors.size()) return out;
  const double s = o.input_size;
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    const float score = 1.f / (1.f + std::exp(-std::clamp(logits[i], -100.f, 100.f)));
    if (score < o.min_score) continue;
    const float* r = &raw[i * stride];
    // Tensor pixels: centre = raw / S + anchor (in [0, 1]) times S.
    const cv::Point2d centre((r[0] / s + anchors[i].x) * s, (r[1] / s + anchors[i].y) * s);
    // The box's corners mapped to the image, and their axis-aligned bounds
    // (MediaPipe's DetectionProjection: a rotated crop gives a larger box).
    const double w = r[2], h = r[3];
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (int corner = 0; corner < 4; ++corner) {
      const cv::Point2d p = crop.to_image({centre.x + (corner % 2 ? w : -w) / 2, centre.y + (corner / 2 ? h : -h) / 2});
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
    }
    Detection d;
    d.score = score;
    d.box = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
    for (int k = 0; k < o.keypoints; ++k)
      d.keypoints.push_back(crop.to_image({(r[4 + 2 * k] / s + anchors[i].x) * s, (r[5 + 2 * k] / s + anchors[i].y) * s}));
    out.push_back(std::move(d));
  }
  return out;
}

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0;
}

std::vector<Detection> weighted_nms(std::vector<Detection> remaining, double threshold) {
  std::stable_sort(remaining.begin(), remaining.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> kept;
  while (!remaining.empty()) {
    const Detection best = remaining.front();
    std::vector<Detection> rest;
    double total = 0, x = 0, y = 0, w = 0, h = 0;
    std::vector<cv::Point2d> keypoints(best.keypoints.size());
    for (const Detection& d : remaining) {
      if (iou(best.box, d.box) <= threshold && &d != &remaining.front()) {
        rest.push_back(d);
        continue;
      }
      total += d.score;
      x += d.score * d.box.x, y += d.score * d.box.y, w += d.score * d.box.width, h += d.score * d.box.height;
      for (std::size_t k = 0; k < keypoints.size() && k < d.keypoints.size(); ++k) keypoints[k] += d.keypoints[k] * d.score;
    }
    Detection merged = best;
    merged.box = cv::Rect2d(x / total, y / total, w / total, h / total);
    for (auto& k : keypoints) k /= total;
    merged.keypoints = keypoints;
    kept.push_back(std::move(merged));
    remaining = std::move(rest);
  }
  return kept;
}

}  // namespace vkm::host::detect
