// Off-screen rendering on both paths, the Vulkan graphics pipeline and the
// host rasterizer: coverage, depth order, the same image from both, and a
// clean validation layer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "compute/context.hpp"
#include "host/render/mesh_renderer.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::host::render {
namespace {

class RendererTest : public test::VulkanTest, public ::testing::WithParamInterface<RenderPath> {
 protected:
  void SetUp() override {
    test::VulkanTest::SetUp();
    // lavapipe at 16 lanes (LLVM 15, AMD Zen 5) crashes compiling graphics
    // pipelines (cpu_rasterizer.hpp); CTest runs these again at 8 lanes.
    const char* lanes = std::getenv("LP_NATIVE_VECTOR_WIDTH");
    if (GetParam() == RenderPath::vulkan && ctx().device().is_cpu() && lanes && std::string(lanes) == "512")
      GTEST_SKIP() << "lavapipe's graphics pipelines at 16 lanes: run by renderer_vulkan_8_lanes";
  }
};

// A quad from (x0, y0) to (x1, y1); its depth goes from z0 (left) to z1 (right).
MeshVertices quad(float x0, float y0, float x1, float y1, float z0, float z1) {
  MeshVertices v(4, 3);
  v << x0, y0, z0, x1, y0, z1, x1, y1, z1, x0, y1, z0;
  return v;
}

TEST_P(RendererTest, DrawsCoverageAndKeepsTheNearestSurface) {
  MeshFaces faces(2, 3);
  faces << 0, 1, 2, 0, 2, 3;
  MeshRenderer renderer(ctx(), 64, 48, GetParam());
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

// A bumpy sheet (a height field of many small triangles, some seen edge-on)
// drawn by both paths: the same pixels, to a shade step inside and a pixel
// along the edges.
TEST_P(RendererTest, BothPathsDrawTheSameImage) {
  if (GetParam() == RenderPath::cpu) GTEST_SKIP() << "compares the Vulkan path with the host's";
  const int n = 23, width = 97, height = 61;
  MeshVertices v(n * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      v.row(i * n + j) << 5.3f + 3.9f * j, 3.1f + 2.4f * i, 4.0f * std::sin(0.7f * i) * std::cos(0.5f * j);
  MeshFaces faces(2 * (n - 1) * (n - 1), 3);
  for (int i = 0, f = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      faces.row(f++) << i * n + j, i * n + j + 1, (i + 1) * n + j + 1;
      faces.row(f++) << i * n + j, (i + 1) * n + j + 1, (i + 1) * n + j;
    }
  MeshVertices behind = v;
  behind.col(0).array() += 9.0f, behind.col(2).array() += 1.5f;
  const cv::Mat gpu = MeshRenderer(ctx(), width, height, RenderPath::vulkan).render({v, behind}, faces);
  const cv::Mat cpu = MeshRenderer(ctx(), width, height, RenderPath::cpu).render({v, behind}, faces);
  int coverage_differs = 0, shade_differs = 0, drawn = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const cv::Vec4b a = gpu.at<cv::Vec4b>(y, x), b = cpu.at<cv::Vec4b>(y, x);
      drawn += b[3] == 255;
      if (a[3] != b[3]) ++coverage_differs;
      else if (a[3] == 255)
        for (int c = 0; c < 3; ++c) shade_differs += std::abs(int(a[c]) - int(b[c])) > 2;
    }
  EXPECT_GT(drawn, width * height / 2);
  EXPECT_LE(coverage_differs, 2 * (width + height)) << "pixels drawn by one path only";
  EXPECT_LE(shade_differs, drawn / 50) << "pixels whose colour differs by more than 2 steps";
}

INSTANTIATE_TEST_SUITE_P(Paths, RendererTest, ::testing::Values(RenderPath::vulkan, RenderPath::cpu),
                         [](const auto& info) { return info.param == RenderPath::vulkan ? "vulkan" : "cpu"; });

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
