// Off-screen rendering with the Vulkan graphics pipeline: coverage, depth
// order, and a clean validation layer.
#include <gtest/gtest.h>

#include "host/mesh_renderer.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::host {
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
}  // namespace vkm::host
