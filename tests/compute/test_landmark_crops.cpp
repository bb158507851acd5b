// The kernels of MediaPipe's landmark-crop operators against CPU references
// written from the operators' definitions, on awkward sizes, and against
// geometry: a crop around a turned rectangle maps onto that rectangle.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "compute/landmark_crops.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm {
namespace {

using Matrix = std::array<double, 16>;  // row-major 4 x 4

// Landmarks2TransformMatrix (version 2), in double precision.
Matrix crop_matrix(const std::vector<float>& landmarks, uint32_t stride, const std::vector<uint32_t>& subset,
                   const LandmarkCrop& c) {
  auto pt = [&](uint32_t i) { return std::array<double, 2>{landmarks[i * stride], landmarks[i * stride + 1]}; };
  const auto l = pt(c.left), r = pt(c.right);
  const double rotation = c.target_rotation - std::atan2(r[1] - l[1], r[0] - l[0]);
  const double cr = std::cos(rotation), sr = std::sin(rotation);
  double lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30};
  for (uint32_t i : subset) {
    const auto q = pt(i);
    const double turned[2] = {cr * q[0] - sr * q[1], sr * q[0] + cr * q[1]};
    for (int a = 0; a < 2; ++a) lo[a] = std::min(lo[a], turned[a]), hi[a] = std::max(hi[a], turned[a]);
  }
  const double mid[2] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2};
  const double centre[2] = {cr * mid[0] + sr * mid[1], -sr * mid[0] + cr * mid[1]};
  const double sx = c.scale_x * (hi[0] - lo[0]) / c.output_w, sy = c.scale_y * (hi[1] - lo[1]) / c.output_h;
  // T(centre) R(-rotation) S(sx, sy) T(-w/2, -h/2)
  const double a = cr * sx, b = sr * sy, cc = -sr * sx, d = cr * sy;
  const double tx = centre[0] - a * c.output_w / 2 - b * c.output_h / 2;
  const double ty = centre[1] - cc * c.output_w / 2 - d * c.output_h / 2;
  return {a, b, 0, tx, cc, d, 0, ty, 0, 0, 1, 0, 0, 0, 0, 1};
}

class LandmarkCropsTest : public test::VulkanTest {
 protected:
  std::vector<float> run(const std::function<void(Sequence&, const Tensor&)>& record, std::size_t out_floats) {
    Tensor out = Tensor::of<float>(ctx(), out_floats);
    Sequence seq(ctx());
    seq.fill(out, 0x7fc00000u);  // NaN: every output value must be written
    record(seq, out);
    seq.submit();
    return out.download<float>();
  }
  std::vector<float> matrix_of(const std::vector<float>& landmarks, uint32_t count, uint32_t stride,
                               const std::vector<uint32_t>& subset, const LandmarkCrop& crop) {
    Tensor tl = Tensor::from<float>(ctx(), landmarks), ts = Tensor::from<uint32_t>(ctx(), subset);
    return run([&](Sequence& s, const Tensor& o) {
      record_landmarks_to_transform_matrix(ctx(), s, tl, count, stride, ts, uint32_t(subset.size()), crop, o);
    }, 16);
  }
};

TEST_F(LandmarkCropsTest, MatrixMatchesTheReference) {
  // 37 landmarks of 3 coordinates, 11 of them in the subset, rotated crops.
  const uint32_t count = 37, stride = 3;
  std::vector<float> landmarks = test::random_floats(count * stride, 3);
  for (float& v : landmarks) v = 20.f + 15.f * v;
  const std::vector<uint32_t> subset = {3, 36, 0, 17, 5, 8, 21, 22, 30, 11, 2};
  for (float target : {0.f, 0.4f, -2.5f}) {
    LandmarkCrop crop;
    crop.left = 4, crop.right = 29, crop.target_rotation = target;
    crop.scale_x = 1.5f, crop.scale_y = 1.25f, crop.output_w = 16, crop.output_h = 12;
    const std::vector<float> got = matrix_of(landmarks, count, stride, subset, crop);
    const Matrix want = crop_matrix(landmarks, stride, subset, crop);
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(got[std::size_t(k)], want[std::size_t(k)], 2e-4 * (1 + std::abs(want[std::size_t(k)]))) << k;
  }
}

TEST_F(LandmarkCropsTest, DegenerateInputsGiveAFiniteMatrix) {
  // The two rotation landmarks in one place (a collapsed mesh): the crop is
  // turned by the target alone, not by atan(0, 0); and a subset index past the
  // landmarks is skipped, not read.
  const std::vector<float> landmarks = {5, 5, 5, 5, 9, 7, 1, 2};
  LandmarkCrop crop;
  crop.left = 0, crop.right = 1, crop.output_w = 4, crop.output_h = 4;
  const std::vector<float> m = matrix_of(landmarks, 4, 2, {0, 2, 3, 1000}, crop);
  const Matrix want = crop_matrix(landmarks, 2, {0, 2, 3}, crop);
  for (int k = 0; k < 16; ++k) {
    ASSERT_TRUE(std::isfinite(m[std::size_t(k)])) << k;
    EXPECT_NEAR(m[std::size_t(k)], want[std::size_t(k)], 1e-4) << k;
  }
}

TEST_F(LandmarkCropsTest, CropAroundATurnedRectangleMapsOntoIt) {
  // The corners of a 40 x 20 rectangle turned by 0.6 rad about (50, 30); its
  // long side runs from landmark 0 to landmark 1. With scale 1 the crop's
  // corners (0,0), (w,0), (0,h), (w,h) land on the rectangle's corners.
  const double angle = 0.6, half_w = 20, half_h = 10;
  const double ux = std::cos(angle), uy = std::sin(angle);
  auto corner = [&](double sx, double sy) {
    return std::array<double, 2>{50 + sx * half_w * ux - sy * half_h * uy, 30 + sx * half_w * uy + sy * half_h * ux};
  };
  const std::array<std::array<double, 2>, 4> corners = {corner(-1, -1), corner(1, -1), corner(-1, 1), corner(1, 1)};
  std::vector<float> landmarks;
  for (const auto& c : corners) landmarks.push_back(float(c[0])), landmarks.push_back(float(c[1]));
  LandmarkCrop crop;
  crop.left = 0, crop.right = 1, crop.output_w = 8, crop.output_h = 4;
  const std::vector<float> m = matrix_of(landmarks, 4, 2, {0, 1, 2, 3}, crop);
  const double out[4][2] = {{0, 0}, {8, 0}, {0, 4}, {8, 4}};
  for (int k = 0; k < 4; ++k) {
    const double x = m[0] * out[k][0] + m[1] * out[k][1] + m[3], y = m[4] * out[k][0] + m[5] * out[k][1] + m[7];
    EXPECT_NEAR(x, corners[std::size_t(k)][0], 1e-3) << k;
    EXPECT_NEAR(y, corners[std::size_t(k)][1], 1e-3) << k;
  }
}

TEST_F(LandmarkCropsTest, BilinearCropMatchesTheReference) {
  // A 5 x 7 x 9 feature map, a 6 x 11 crop turned and partly outside it.
  const Chw is{5, 7, 9};
  const uint32_t oh = 6, ow = 11;
  const std::vector<float> x = test::random_floats(is.size(), 5);
  const std::vector<float> m = {0.55f, -0.3f, 0.f, 1.2f, 0.25f, 0.7f, 0.f, -0.8f, 0, 0, 1, 0, 0, 0, 0, 1};
  Tensor tx = Tensor::from<float>(ctx(), x), tm = Tensor::from<float>(ctx(), m);
  const std::vector<float> y = run([&](Sequence& s, const Tensor& o) {
    record_transform_tensor_bilinear(ctx(), s, tx, is, tm, o, oh, ow);
  }, std::size_t(is.c) * oh * ow);
  auto at = [&](uint32_t c, int row, int col) -> double {
    if (row < 0 || col < 0 || row >= int(is.h) || col >= int(is.w)) return 0;
    return x[(std::size_t(c) * is.h + std::size_t(row)) * is.w + std::size_t(col)];
  };
  int inside = 0;
  for (uint32_t c = 0; c < is.c; ++c)
    for (uint32_t j = 0; j < oh; ++j)
      for (uint32_t i = 0; i < ow; ++i) {
        // Pixel centres to pixel centres: M (i + 1/2, j + 1/2) - 1/2.
        const double sx = m[0] * (i + 0.5) + m[1] * (j + 0.5) + m[3] - 0.5;
        const double sy = m[4] * (i + 0.5) + m[5] * (j + 0.5) + m[7] - 0.5;
        double want = 0;
        if (sx >= 0 && sx <= is.w - 1 && sy >= 0 && sy <= is.h - 1) {
          const int x0 = int(std::floor(sx)), y0 = int(std::floor(sy));
          const double tx = sx - x0, ty = sy - y0;
          want = (1 - ty) * ((1 - tx) * at(c, y0, x0) + tx * at(c, y0, x0 + 1)) +
                 ty * ((1 - tx) * at(c, y0 + 1, x0) + tx * at(c, y0 + 1, x0 + 1));
          ++inside;
        }
        ASSERT_NEAR(y[(std::size_t(c) * oh + j) * ow + i], want, 1e-5) << c << " " << j << " " << i;
      }
  EXPECT_GT(inside, int(is.c * oh * ow / 4));  // the test samples inside and outside
  EXPECT_LT(inside, int(is.c * oh * ow));
}

TEST_F(LandmarkCropsTest, LandmarksGoThroughTheMatrixAndKeepDepth) {
  for (uint32_t stride : {2u, 3u}) {
    const uint32_t count = 71;
    const std::vector<float> x = test::random_floats(count * stride, 7);
    const std::vector<float> m = {1.5f, -0.5f, 0.f, 4.f, 0.25f, 2.f, 0.f, -3.f, 0, 0, 1, 0, 0, 0, 0, 1};
    Tensor tx = Tensor::from<float>(ctx(), x), tm = Tensor::from<float>(ctx(), m);
    const std::vector<float> y = run([&](Sequence& s, const Tensor& o) {
      record_transform_landmarks(ctx(), s, tx, count, stride, tm, o);
    }, count * stride);
    for (uint32_t k = 0; k < count; ++k) {
      const float u = x[k * stride], v = x[k * stride + 1];
      EXPECT_NEAR(y[k * stride], m[0] * u + m[1] * v + m[3], 1e-5);
      EXPECT_NEAR(y[k * stride + 1], m[4] * u + m[5] * v + m[7], 1e-5);
      if (stride == 3) {
        EXPECT_EQ(y[k * stride + 2], x[k * stride + 2]);
      }
    }
  }
}

}  // namespace
}  // namespace vkm
