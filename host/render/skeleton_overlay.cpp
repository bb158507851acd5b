#include "host/render/skeleton_overlay.hpp"

#include <opencv2/imgproc.hpp>

#include <utility>

namespace vkm::host::render {
namespace {

// BODY_25 limbs (OpenPose's pairs).
constexpr std::pair<int, int> kBody[] = {{1, 8}, {1, 2}, {1, 5}, {2, 3}, {3, 4}, {5, 6}, {6, 7}, {8, 9},
                                         {9, 10}, {10, 11}, {8, 12}, {12, 13}, {13, 14}, {1, 0}, {0, 15}, {15, 17},
                                         {0, 16}, {16, 18}, {14, 19}, {19, 20}, {14, 21}, {11, 22}, {22, 23}, {11, 24}};
// Hand: wrist to each finger's four joints.
constexpr std::pair<int, int> kHand[] = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {0, 5}, {5, 6}, {6, 7}, {7, 8},
                                         {0, 9}, {9, 10}, {10, 11}, {11, 12}, {0, 13}, {13, 14}, {14, 15},
                                         {15, 16}, {0, 17}, {17, 18}, {18, 19}, {19, 20}};

}  // namespace

cv::Mat draw_skeletons(const cv::Mat& bgr, const std::vector<PersonDetection>& people, float min_conf) {
  cv::Mat out = bgr.clone();
  auto line = [&](const std::vector<Keypoint>& k, int a, int b, cv::Scalar colour, int width) {
    if (k[a].confidence < min_conf || k[b].confidence < min_conf) return;
    cv::line(out, {int(std::lround(k[a].x)), int(std::lround(k[a].y))}, {int(std::lround(k[b].x)), int(std::lround(k[b].y))},
             colour, width, cv::LINE_AA);
  };
  for (const PersonDetection& p : people) {
    const auto& k = p.keypoints;
    if (k.size() < kOpenPoseKeypoints) continue;
    // Line widths and dots scale with the person, so that small people stay readable.
    const int thick = std::max(1, int(std::lround(p.body.h / 250.0)));
    for (std::size_t i = 0; i < std::size(kBody); ++i) {
      // Hue around the wheel per limb, as OpenPose draws them.
      const double t = double(i) / std::size(kBody);
      const cv::Scalar colour(255 * (1 - t), 255 * std::abs(0.5 - t) * 2, 255 * t);
      line(k, kBody[i].first, kBody[i].second, colour, 2 * thick);
    }
    for (int i = 0; i < 25; ++i)
      if (k[i].confidence >= min_conf) cv::circle(out, {int(k[i].x), int(k[i].y)}, thick + 1, {0, 0, 255}, -1, cv::LINE_AA);
    for (int side = 0; side < 2; ++side)
      for (auto [a, b] : kHand) line(k, 25 + 21 * side + a, 25 + 21 * side + b, side ? cv::Scalar(0, 200, 255) : cv::Scalar(255, 200, 0), thick);
    for (int i = 67; i < 67 + 70; ++i)
      if (k[i].confidence >= min_conf) cv::circle(out, {int(k[i].x), int(k[i].y)}, thick, {255, 255, 255}, -1, cv::LINE_AA);
  }
  return out;
}

}  // namespace vkm::host::render
