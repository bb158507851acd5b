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
      const float z0 = v(i0, 2), z1 = v(i1, 2), z2 = v(i2, 2);
      const float shade0 = shade[i0], shade1 = shade[i1], shade2 = shade[i2];
      // Twice the signed area; either winding is drawn (no culling, as the pipeline).
      const float area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
      if (!(std::abs(area) > 1e-12f)) continue;  // degenerate (or NaN)
      const int left = std::max(0, int(std::ceil(std::min({x0, x1, x2}) - 0.5f)));
      const int right = std::min(width - 1, int(std::floor(std::max({x0, x1, x2}) - 0.5f)));
      const int top = std::max(0, int(std::ceil(std::min({y0, y1, y2}) - 0.5f)));
      const int bottom = std::min(height - 1, int(std::floor(std::max({y0, y1, y2}) - 0.5f)));
      for (int y = top; y <= bottom; ++y) {
        const float py = y + 0.5f;
        // The row's pixels the triangle can cover: where each edge function
        // has the area's sign, solved for px (a thin triangle across the
        // image covers a few pixels of each row of its bounding box). One
        // pixel of margin each side; the exact test below decides.
        // Edge function of edge a -> b at (px, py): (ax - px)(by - py) - (bx - px)(ay - py) = slope px + offset.
        struct Edge {
          float slope, offset;
        };
        auto edge = [&](float ax, float ay, float bx, float by) {
          return Edge{(ay - py) - (by - py), ax * (by - py) - bx * (ay - py)};
        };
        const Edge e0 = edge(x1, y1, x2, y2), e1 = edge(x2, y2, x0, y0), e2 = edge(x0, y0, x1, y1);
        float lo = float(left), hi = float(right) + 1.0f;
        bool outside = false;
        for (const Edge& e : {e0, e1, e2}) {
          const float s = area > 0 ? e.slope : -e.slope, o = area > 0 ? e.offset : -e.offset;  // s px + o >= 0 inside
          if (s > 0) lo = std::max(lo, -o / s);
          else if (s < 0) hi = std::min(hi, -o / s);
          else if (o < 0) outside = true;  // parallel to the row and outside
        }
        if (outside || !(hi >= lo - 2.0f)) continue;  // (also NaN)
        const int span_left = std::max(left, int(std::floor(lo - 0.5f)) - 1);
        const int span_right = std::min(right, int(std::ceil(hi - 0.5f)) + 1);
        // Barycentric weights of the pixel centres along the row: w = (slope px + offset) / area.
        const float inv_area = 1.0f / area;
        const float s0 = e0.slope * inv_area, o0 = e0.offset * inv_area;
        const float s1 = e1.slope * inv_area, o1 = e1.offset * inv_area;
        float* depth_row = &depth[std::size_t(y) * width];
        cv::Vec4b* image_row = image.ptr<cv::Vec4b>(y);
        for (int x = span_left; x <= span_right; ++x) {
          const float px = x + 0.5f;
          const float w0 = s0 * px + o0, w1 = s1 * px + o1, w2 = 1.0f - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float z = w0 * z0 + w1 * z1 + w2 * z2;
          if (!(z < depth_row[x])) continue;
          depth_row[x] = z;
          const float s = w0 * shade0 + w1 * shade1 + w2 * shade2;
          const Eigen::Vector3f rgb = kMeshColor * s + kMeshAmbient;
          auto to_byte = [](float c) { return uchar(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); };
          image_row[x] = {to_byte(rgb.z()), to_byte(rgb.y()), to_byte(rgb.x()), 255};
        }
      }
    }
  }
  return image;
}

}  // namespace vkm::host::render
