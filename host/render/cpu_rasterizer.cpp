#include "host/render/cpu_rasterizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vkm::host::render {

MeshVertices vertex_normals(const MeshVertices& v, const MeshFaces& faces) {
  MeshVertices normals = MeshVertices::Zero(v.rows(), 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3f a = v.row(faces(f, 0)), b = v.row(faces(f, 1)), c = v.row(faces(f, 2));
    const Eigen::Vector3f n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) normals.row(faces(f, k)) += n.transpose();
  }
  return normals;
}

cv::Mat rasterize_on_cpu(const std::vector<MeshVertices>& meshes, const MeshFaces& faces, int width, int height) {
  cv::Mat image(height, width, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  std::vector<float> depth(std::size_t(width) * height, std::numeric_limits<float>::infinity());
  for (const MeshVertices& v : meshes) {
    const MeshVertices normals = vertex_normals(v, faces);
    std::vector<float> shade(v.rows());
    for (Eigen::Index i = 0; i < v.rows(); ++i) shade[i] = shade_of(normals.row(i).transpose());
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
      const int i0 = faces(f, 0), i1 = faces(f, 1), i2 = faces(f, 2);
      const float x0 = v(i0, 0), y0 = v(i0, 1), x1 = v(i1, 0), y1 = v(i1, 1), x2 = v(i2, 0), y2 = v(i2, 1);
      // Twice the signed area; either winding is drawn (no culling, as the pipeline).
      const float area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
      if (!(std::abs(area) > 1e-12f)) continue;  // degenerate (or NaN)
      const int left = std::max(0, int(std::ceil(std::min({x0, x1, x2}) - 0.5f)));
      const int right = std::min(width - 1, int(std::floor(std::max({x0, x1, x2}) - 0.5f)));
      const int top = std::max(0, int(std::ceil(std::min({y0, y1, y2}) - 0.5f)));
      const int bottom = std::min(height - 1, int(std::floor(std::max({y0, y1, y2}) - 0.5f)));
      for (int y = top; y <= bottom; ++y) {
        const float py = y + 0.5f;
        for (int x = left; x <= right; ++x) {
          const float px = x + 0.5f;
          // Barycentric weights of the pixel centre (edge functions over the area).
          const float w0 = ((x1 - px) * (y2 - py) - (x2 - px) * (y1 - py)) / area;
          const float w1 = ((x2 - px) * (y0 - py) - (x0 - px) * (y2 - py)) / area;
          const float w2 = 1.0f - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float z = w0 * v(i0, 2) + w1 * v(i1, 2) + w2 * v(i2, 2);
          float& nearest = depth[std::size_t(y) * width + x];
          if (!(z < nearest)) continue;
          nearest = z;
          const float s = w0 * shade[i0] + w1 * shade[i1] + w2 * shade[i2];
          const Eigen::Vector3f rgb = kMeshColor * s + kMeshAmbient;
          auto to_byte = [](float c) { return uchar(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); };
          image.at<cv::Vec4b>(y, x) = {to_byte(rgb.z()), to_byte(rgb.y()), to_byte(rgb.x()), 255};
        }
      }
    }
  }
  return image;
}

}  // namespace vkm::host::render
