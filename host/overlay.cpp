#include "host/overlay.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <numeric>

namespace vkm::host {

cv::Mat render_overlay(const cv::Mat& image, const std::vector<PersonResult>& people,
                       const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>& faces) {
  cv::Mat drawn = image.clone();
  struct Tri {
    float depth;
    cv::Point pts[3];
    float shade;
  };
  std::vector<Tri> tris;
  for (const PersonResult& p : people) {
    const auto& v = p.vertices;
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
      Eigen::Vector3f a = v.row(faces(f, 0)), b = v.row(faces(f, 1)), c = v.row(faces(f, 2));
      Eigen::Vector3f n = (b - a).cross(c - a);
      if (n.norm() < 1e-9f) continue;
      Tri t;
      t.depth = a.z() + b.z() + c.z();
      t.shade = std::abs(n.normalized().z());
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f& q = k == 0 ? a : k == 1 ? b : c;
        t.pts[k] = cv::Point(int(std::lround(q.x() * 4)), int(std::lround(q.y() * 4)));  // 2 bits of subpixel
      }
      tris.push_back(t);
    }
  }
  // Camera on the -z side: draw the farthest first.
  std::sort(tris.begin(), tris.end(), [](const Tri& a, const Tri& b) { return a.depth > b.depth; });
  cv::Mat layer = drawn.clone();
  for (const Tri& t : tris) {
    const double s = 0.35 + 0.65 * t.shade;
    cv::fillConvexPoly(layer, t.pts, 3, cv::Scalar(200 * s + 30, 170 * s + 30, 120 * s + 20), cv::LINE_AA, 2);
  }
  cv::addWeighted(layer, 0.85, drawn, 0.15, 0, drawn);
  cv::Mat both;
  cv::hconcat(image, drawn, both);
  return both;
}

}  // namespace vkm::host
