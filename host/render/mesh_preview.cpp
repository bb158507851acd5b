#include "host/render/mesh_preview.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vkm::host::render {

cv::Mat mesh_preview(const Vertices& vertices, const Faces& faces, int width, int height, double yaw_degrees) {
  const double yaw = yaw_degrees * M_PI / 180;
  Eigen::Matrix3d R;
  R << std::cos(yaw), 0, std::sin(yaw), 0, 1, 0, -std::sin(yaw), 0, std::cos(yaw);
  Vertices v = vertices * R.transpose();
  Eigen::Vector3d lo = v.colwise().minCoeff(), hi = v.colwise().maxCoeff();
  const double scale = 0.9 * std::min(width / std::max(hi.x() - lo.x(), 1e-6), height / std::max(hi.y() - lo.y(), 1e-6));
  const Eigen::Vector3d centre = (lo + hi) / 2;
  auto to_pixel = [&](const Eigen::Vector3d& p) {
    return cv::Point2f(float(width / 2.0 + (p.x() - centre.x()) * scale), float(height / 2.0 - (p.y() - centre.y()) * scale));
  };
  // Far faces first; each face is shaded by its normal against a light from the viewer's upper left.
  std::vector<int> order(faces.rows());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> depth(faces.rows());
  for (int f = 0; f < faces.rows(); ++f) depth[f] = v(faces(f, 0), 2) + v(faces(f, 1), 2) + v(faces(f, 2), 2);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return depth[a] < depth[b]; });
  const Eigen::Vector3d light = Eigen::Vector3d(-0.4, 0.5, 1).normalized();
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int f : order) {
    Eigen::Vector3d a = v.row(faces(f, 0)), b = v.row(faces(f, 1)), c = v.row(faces(f, 2));
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12 || n.z() <= 0) continue;  // back faces
    double shade = 0.25 + 0.75 * std::max(0.0, n.normalized().dot(light));
    cv::Point pts[3] = {to_pixel(a), to_pixel(b), to_pixel(c)};
    cv::fillConvexPoly(image, pts, 3, cv::Scalar(120 + 100 * shade, 140 + 90 * shade, 200 * shade + 40), cv::LINE_AA);
  }
  return image;
}

}  // namespace vkm::host::render
