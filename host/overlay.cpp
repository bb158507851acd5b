#include "host/overlay.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace vkm::host {
namespace {

// BGRA layer (alpha 0 = nothing drawn) over the frame, beside the frame.
cv::Mat side_by_side(const cv::Mat& image, const cv::Mat& layer) {
  cv::Mat drawn = image.clone();
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec4b& c = layer.at<cv::Vec4b>(y, x);
      if (c[3] == 0) continue;
      cv::Vec3b& p = drawn.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uchar>(0.85 * c[k] + 0.15 * p[k]);
    }
  cv::Mat both;
  cv::hconcat(image, drawn, both);
  return both;
}

cv::Mat software_layer(const cv::Size& size, const std::vector<PersonResult>& people, const MeshFaces& faces) {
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
  // Camera on the -z side: the farthest first.
  std::sort(tris.begin(), tris.end(), [](const Tri& a, const Tri& b) { return a.depth > b.depth; });
  cv::Mat layer = cv::Mat::zeros(size, CV_8UC4);
  for (const Tri& t : tris) {
    const double s = 0.35 + 0.65 * t.shade;
    cv::fillConvexPoly(layer, t.pts, 3, cv::Scalar(200 * s + 30, 170 * s + 30, 120 * s + 20, 255), cv::LINE_8, 2);
  }
  return layer;
}

}  // namespace

cv::Mat render_overlay(const cv::Mat& image, const std::vector<PersonResult>& people, const MeshFaces& faces,
                       MeshRenderer* renderer) {
  if (!renderer) return side_by_side(image, software_layer(image.size(), people, faces));
  std::vector<MeshVertices> meshes;
  for (const PersonResult& p : people) meshes.push_back(p.vertices);
  return side_by_side(image, meshes.empty() ? cv::Mat(cv::Mat::zeros(image.size(), CV_8UC4)) : renderer->render(meshes, faces));
}

}  // namespace vkm::host
