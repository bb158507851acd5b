#include "host/detect/landmark_rois.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vkm::host::detect {
namespace {

cv::Point2d centre(const cv::Rect2d& b) { return {b.x + b.width / 2, b.y + b.height / 2}; }

}  // namespace

Roi pose_roi(cv::Point2d hip, cv::Point2d scale_point) {
  const double size = 2 * cv::norm(scale_point - hip);
  return transform_roi({hip.x, hip.y, size, size, rotation_between(hip, scale_point, M_PI / 2)}, 1.25);
}

Roi hand_roi_from_palm(const Detection& palm) {
  const cv::Point2d c = centre(palm.box);
  return transform_roi({c.x, c.y, palm.box.width, palm.box.height,
                        rotation_between(palm.keypoints.at(0), palm.keypoints.at(2), M_PI / 2)},
                       2.6, 0, -0.5);
}

Roi hand_roi_from_pose(cv::Point2d wrist, cv::Point2d index, cv::Point2d pinky) {
  const cv::Point2d middle = (2 * index + pinky) / 3;
  const double size = 2 * cv::norm(middle - wrist);
  return transform_roi({middle.x, middle.y, size, size, rotation_between(wrist, middle, M_PI / 2)}, 2.7, 0, -0.1);
}

Roi face_roi_from_pose(const std::vector<cv::Point2d>& p) {
  double x0 = p.at(0).x, y0 = p[0].y, x1 = x0, y1 = y0;
  for (std::size_t k = 1; k <= 10; ++k)
    x0 = std::min(x0, p.at(k).x), y0 = std::min(y0, p[k].y), x1 = std::max(x1, p[k].x), y1 = std::max(y1, p[k].y);
  const cv::Rect2d box(x0, y0, x1 - x0, y1 - y0);
  const cv::Point2d c = centre(box);
  return transform_roi({c.x, c.y, box.width, box.height, rotation_between(p[5], p[2], 0)}, 3.0);
}

Roi face_roi_from_detection(const Detection& face) {
  const cv::Point2d c = centre(face.box);
  return transform_roi({c.x, c.y, face.box.width, face.box.height,
                        rotation_between(face.keypoints.at(0), face.keypoints.at(1), 0)},
                       1.5);
}

Roi face_roi_from_mesh(const std::vector<cv::Point2d>& mesh) {
  if (mesh.size() < 468) throw std::invalid_argument("face_roi_from_mesh: needs the 468 mesh points");
  double x0 = mesh[0].x, y0 = mesh[0].y, x1 = x0, y1 = y0;
  for (const cv::Point2d& p : mesh) x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  const cv::Rect2d box(x0, y0, x1 - x0, y1 - y0);
  const cv::Point2d c = centre(box);
  return transform_roi({c.x, c.y, box.width, box.height, rotation_between(mesh[33], mesh[263], 0)}, 1.5);
}

}  // namespace vkm::host::detect
