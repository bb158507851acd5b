#include "host/render/overlay.hpp"

#include <opencv2/imgproc.hpp>

namespace vkm::host::render {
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

}  // namespace

cv::Mat render_overlay(const cv::Mat& image, const std::vector<PersonResult>& people, const MeshFaces& faces,
                       MeshRenderer& renderer) {
  std::vector<MeshVertices> meshes;
  for (const PersonResult& p : people) meshes.push_back(p.vertices);
  return side_by_side(image, meshes.empty() ? cv::Mat(cv::Mat::zeros(image.size(), CV_8UC4)) : renderer.render(meshes, faces));
}

}  // namespace vkm::host::render
