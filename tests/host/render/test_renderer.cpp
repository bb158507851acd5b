// Off-screen rendering with the Vulkan graphics pipeline: coverage, depth
// order, and a clean validation layer.
#include <gtest/gtest.h>

#include "host/render/mesh_renderer.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::host::render {
namespace {

class RendererTest : public test::VulkanTest {};

// A quad from (x0, y0) to (x1, y1); its depth goes from z0 (left) to z1 (right).
MeshVertices quad(float x0, float y0, float x1, float y1, float z0, float z1) {
  MeshVertices v(4, 3);
  v << x0, y0, z0, x1, y0, z1, x1, y1, z1, x0, y1, z0;
  return v;
}

TEST_F(RendererTest, DrawsCoverageAndKeepsTheNearestSurface) {
  MeshFaces faces(2, 3);
  faces << 0, 1, 2, 0, 2, 3;
  MeshRenderer renderer(ctx(), 64, 48);
  // A flat quad facing the camera (bright) and a tilted one (darker), overlapping in x 30..40.
  MeshVertices flat = quad(10, 10, 40, 30, 0.0f, 0.0f);
  MeshVertices tilted = quad(30, 10, 60, 30, -5.0f, 25.0f);  // nearer than the flat one on its left part
  cv::Mat image = renderer.render({flat, tilted}, faces);
  ASSERT_EQ(image.type(), CV_8UC4);
  ASSERT_EQ(image.size(), cv::Size(64, 48));
  auto at = [&](int x, int y) { return image.at<cv::Vec4b>(y, x); };
  EXPECT_EQ(at(2, 2)[3], 0);        // background
  EXPECT_EQ(at(20, 20)[3], 255);    // flat quad only
  EXPECT_EQ(at(55, 20)[3], 255);    // tilted quad only
  EXPECT_EQ(at(20, 40)[3], 0);      // below both
  // Where both cover, the tilted quad is nearer (z < 0 around x = 31): its darker shade shows.
  EXPECT_EQ(at(31, 20), at(55, 20));
  EXPECT_NE(at(31, 20), at(20, 20));
  // Further right the flat quad (z = 0) is nearer than the tilted one (z > 0 past x = 35).
  EXPECT_EQ(at(39, 20), at(20, 20));
}

}  // namespace
}  // namespace vkm::host::render

// ---- Crops on the device ----
#include <opencv2/imgcodecs.hpp>

#include "host/regress/device_crops.hpp"

namespace vkm::host::render {
namespace {

class DeviceCropTest : public test::VulkanTest {};

TEST_F(DeviceCropTest, AllCropsOfAFrameInOneDispatchMatchTheHostCrops) {
  cv::Mat image = cv::imread("/usr/share/doc/opencv-doc/examples/data/messi5.jpg");
  ASSERT_FALSE(image.empty());
  const Box bodies[] = {{65, 61, 395, 281}, {401.3, 203.7, 146.9, 138.2}};
  const std::pair<Box, bool> hands[] = {{{66.7, 84.2, 40.9, 28.3}, false}, {{337.4, 149.6, 40.2, 33.9}, true},
                                        {{505.0, 296.0, 43.0, 46.0}, true}};
  std::vector<regress::CropWindow> windows;
  std::vector<std::vector<float>> expected;
  for (const Box& b : bodies) {
    regress::BodyCrop c;
    ASSERT_TRUE(regress::crop_body(image, b, c));
    windows.push_back(regress::body_window(c, image.size()));
    expected.push_back(c.input);
  }
  for (auto [b, left] : hands) {
    regress::HandCrop c;
    ASSERT_TRUE(regress::crop_hand(image, b, left, c));
    windows.push_back(regress::hand_window(c));
    expected.push_back(c.input);
  }
  regress::DeviceCropper cropper(ctx());
  cropper.upload_frame(image);
  const std::size_t N = windows.size(), plane = 224 * 224;
  Tensor input = Tensor::of<float>(ctx(), 3 * N * plane);
  cropper.crop(windows, input);
  std::vector<float> got = input.download<float>();  // [3][N][224][224]
  for (std::size_t i = 0; i < N; ++i) {
    const float step = i < 2 ? 1 / 255.f / 0.224f : 1 / 255.f / 0.5f;  // one 8-bit step, normalised
    double worst = 0;
    std::size_t differing = 0;
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t k = 0; k < plane; ++k) {
        double d = std::abs(got[(c * N + i) * plane + k] - expected[i][c * plane + k]);
        worst = std::max(worst, d);
        differing += d > 1e-5;
      }
    // The kernel follows OpenCV's fixed-point arithmetic; the sample positions are computed in
    // float (OpenCV: double), which moves a weight by one unit now and then.
    EXPECT_LE(worst, 1.01 * step + 1e-6) << "crop " << i;
    EXPECT_LT(double(differing) / (3 * plane), 0.01) << "crop " << i << ": " << differing << " values differ";
  }
}

}  // namespace
}  // namespace vkm::host::render
