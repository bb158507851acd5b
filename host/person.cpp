#include "host/person.hpp"

#include <algorithm>

namespace vkm::host {

std::optional<Box> box_of(const std::vector<Keypoint>& pts, std::size_t first, std::size_t count, float threshold) {
  float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
  int n = 0;
  for (std::size_t i = first; i < first + count && i < pts.size(); ++i)
    if (pts[i].confidence > threshold) {
      x0 = std::min(x0, pts[i].x), y0 = std::min(y0, pts[i].y), x1 = std::max(x1, pts[i].x), y1 = std::max(y1, pts[i].y);
      ++n;
    }
  if (n < 2 || x1 - x0 < 1 || y1 - y0 < 1) return std::nullopt;
  return Box{x0, y0, x1 - x0, y1 - y0};
}

std::optional<PersonDetection> detection_from_keypoints(std::vector<Keypoint> keypoints) {
  keypoints.resize(kOpenPoseKeypoints);
  PersonDetection p;
  p.keypoints = std::move(keypoints);
  std::optional<Box> body = box_of(p.keypoints, 0, kBodyKeypoints, 0.05f);
  if (!body) return std::nullopt;
  const double grow = 0.1 * std::max(body->w, body->h);
  p.body = {body->x - grow, body->y - grow, body->w + 2 * grow, body->h + 2 * grow};
  p.left_hand = box_of(p.keypoints, kLeftHandFirst, kHandKeypoints, 0.05f);
  p.right_hand = box_of(p.keypoints, kRightHandFirst, kHandKeypoints, 0.05f);
  return p;
}

}  // namespace vkm::host
