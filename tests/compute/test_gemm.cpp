// GEMM kernels (every variant) against Eigen on random matrices of awkward
// sizes, with both bias modes, activations and leading dimensions.
#include <gtest/gtest.h>

#include <array>

#include <Eigen/Dense>

#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/gemm.hpp"
#include "compute/gemv.hpp"
#include "compute/sequence.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Case {
  uint32_t M, N, K;
  BiasMode bias;
  Activation act;
};

std::vector<GemmVariant> variants_for(const DeviceInfo& device) {
  std::vector<GemmVariant> v;
  GemmVariant tiled;
  tiled.kind = GemmVariant::Kind::tiled;
  v.push_back(tiled);
  v.push_back(GemmVariant::parse("tiled:8:4:2:8"));
  v.push_back(GemmVariant::parse("lanes:8:6:2"));
  v.push_back(GemmVariant::parse("lanes:5:3:3"));
  if (device.subgroup_shuffle) {
    std::string s = std::to_string(device.subgroup_size);
    v.push_back(GemmVariant::parse("bcast:" + s + ":4:4"));
    v.push_back(GemmVariant::parse("bcast:" + s + ":1:3"));
    v.push_back(GemmVariant::parse("quads:" + s + ":" + std::to_string(std::min(8u, device.subgroup_size))));
    v.push_back(GemmVariant::parse("quads:" + s + ":3"));
  }
  return v;
}

class GemmTest : public test::VulkanTest, public ::testing::WithParamInterface<Case> {};

TEST_P(GemmTest, MatchesEigenForEveryVariant) {
  const Case c = GetParam();
  RowMatrix a = Eigen::Map<RowMatrix>(test::random_floats(size_t(c.M) * c.K, c.M).data(), c.M, c.K);
  RowMatrix b = Eigen::Map<RowMatrix>(test::random_floats(size_t(c.K) * c.N, c.N + 7).data(), c.K, c.N);
  std::vector<float> bias = test::random_floats(std::max(c.M, c.N), 99);
  RowMatrix expected = a * b;
  for (uint32_t m = 0; m < c.M; ++m)
    for (uint32_t n = 0; n < c.N; ++n) {
      float& e = expected(m, n);
      if (c.bias == BiasMode::per_row) e += bias[m];
      if (c.bias == BiasMode::per_column) e += bias[n];
      if (c.act == Activation::relu) e = std::max(e, 0.f);
      if (c.act == Activation::relu6) e = std::clamp(e, 0.f, 6.f);
    }
  Tensor ta = Tensor::from<float>(ctx(), std::span<const float>(a.data(), a.size()));
  Tensor tb = Tensor::from<float>(ctx(), std::span<const float>(b.data(), b.size()));
  Tensor tbias = Tensor::from<float>(ctx(), bias);
  for (const GemmVariant& variant : variants_for(ctx().device().info()))
  for (bool panels : {false, true}) {
    Gemm gemm(ctx(), variant);
    Tensor tc = Tensor::of<float>(ctx(), size_t(c.M) * c.N);
    Sequence seq(ctx());
    // Panels of the variant's own width, and of an unrelated width (any P is valid).
    uint32_t P = panels ? (c.N % 2 ? variant.panel_width() : 5) : 0;
    Tensor tb_packed = Tensor::from<float>(ctx(), panels ? pack_b_panels(b.data(), c.K, c.N, P) : std::vector<float>(1));
    gemm.record(seq, ta, panels ? tb_packed : tb, &tbias, tc, {c.M, c.N, c.K, 0, 0, 0, P}, c.bias, c.act);
    seq.submit();
    std::vector<float> got = tc.download<float>();
    float scale = std::sqrt(float(c.K)) + 1.f;  // typical magnitude of a dot product of uniform values
    float worst = 0;
    for (uint32_t i = 0; i < c.M * c.N; ++i)
      worst = std::max(worst, std::fabs(got[i] - expected.data()[i]) / scale);
    EXPECT_LT(worst, 1e-5f) << "variant " << variant.describe() << (panels ? " with B panels" : "");
  }
}

INSTANTIATE_TEST_SUITE_P(
    AwkwardShapes, GemmTest,
    ::testing::Values(Case{1, 1, 1, BiasMode::none, Activation::none},
                      Case{1, 1000, 2048, BiasMode::per_column, Activation::none},  // a fully connected layer
                      Case{7, 13, 5, BiasMode::per_row, Activation::relu},
                      Case{33, 65, 17, BiasMode::per_column, Activation::relu6},
                      Case{64, 49, 256, BiasMode::per_row, Activation::relu},  // a 1x1 conv at 7x7
                      Case{129, 127, 63, BiasMode::none, Activation::none},
                      Case{200, 3, 300, BiasMode::per_column, Activation::none},
                      Case{5, 300, 0 + 1, BiasMode::per_row, Activation::relu},
                      // Shapes the quads kernel takes (N and K multiples of 4), with edge tiles:
                      Case{37, 132, 64, BiasMode::per_row, Activation::relu},
                      Case{8, 16, 4, BiasMode::none, Activation::none},
                      Case{300, 196, 48, BiasMode::per_row, Activation::relu6}));

class GemmLayoutTest : public test::VulkanTest {};

TEST_F(GemmLayoutTest, QuadsTakesPaddedRowsWithATail) {
  // K not a multiple of 4 in rows padded to 4 (A's last quad reaches into
  // the padding, which holds garbage), C wider than N.
  const uint32_t M = 21, N = 44, K = 30, lda = 32, ldb = 48, ldc = 52;
  if (!ctx().device().info().runs_shuffle_kernels()) GTEST_SKIP() << "no subgroup shuffles";
  std::vector<float> a = test::random_floats(M * lda, 8), b = test::random_floats(K * ldb, 9);
  for (uint32_t m = 0; m < M; ++m) a[m * lda + K] = a[m * lda + K + 1] = 1e30f;  // the padding
  std::vector<float> bias = test::random_floats(M, 10);
  Tensor ta = Tensor::from<float>(ctx(), a), tb = Tensor::from<float>(ctx(), b), tbias = Tensor::from<float>(ctx(), bias);
  Tensor tc = Tensor::of<float>(ctx(), M * ldc);
  const std::string s = std::to_string(ctx().device().info().subgroup_size);
  Gemm gemm(ctx(), GemmVariant::parse("quads:" + s + ":4"));
  Sequence seq(ctx());
  gemm.record(seq, ta, tb, &tbias, tc, {M, N, K, lda, ldb, ldc}, BiasMode::per_row, Activation::relu);
  seq.submit();
  std::vector<float> c = tc.download<float>();
  for (uint32_t m = 0; m < M; ++m)
    for (uint32_t n = 0; n < N; ++n) {
      double e = bias[m];
      for (uint32_t k = 0; k < K; ++k) e += double(a[m * lda + k]) * b[k * ldb + n];
      ASSERT_NEAR(c[m * ldc + n], std::max(e, 0.0), 1e-5) << m << "," << n;
    }
}

TEST_F(GemmLayoutTest, LeadingDimensionsSelectSubmatrices) {
  // C[0:M, 0:N] of a wider matrix from sub-blocks of wider A and B.
  const uint32_t M = 19, N = 23, K = 11, lda = 20, ldb = 30, ldc = 40;
  std::vector<float> a = test::random_floats(M * lda, 5), b = test::random_floats(K * ldb, 6);
  Tensor ta = Tensor::from<float>(ctx(), a), tb = Tensor::from<float>(ctx(), b);
  std::vector<float> sentinel(M * ldc, -7.f);
  Tensor tc = Tensor::from<float>(ctx(), sentinel);
  Gemm gemm(ctx());
  Sequence seq(ctx());
  gemm.record(seq, ta, tb, nullptr, tc, {M, N, K, lda, ldb, ldc});
  seq.submit();
  std::vector<float> c = tc.download<float>();
  for (uint32_t m = 0; m < M; ++m)
    for (uint32_t n = 0; n < ldc; ++n) {
      if (n >= N) {
        ASSERT_EQ(c[m * ldc + n], -7.f);  // outside the result: untouched
        continue;
      }
      double e = 0;
      for (uint32_t k = 0; k < K; ++k) e += double(a[m * lda + k]) * b[k * ldb + n];
      ASSERT_NEAR(c[m * ldc + n], e, 1e-5);
    }
}

TEST_F(GemmLayoutTest, ResidualIsAddedBeforeTheActivation) {
  // N = 29 goes to bcast/lanes/tiled only, N = 36 (multiples of 4) to quads too.
  for (const auto [M, N, K] : {std::array<uint32_t, 3>{37, 29, 13}, std::array<uint32_t, 3>{21, 36, 12}}) {
    std::vector<float> a = test::random_floats(M * K, 31), b = test::random_floats(K * N, 32),
                       r = test::random_floats(M * N, 33), bias = test::random_floats(M, 34);
    Tensor ta = Tensor::from<float>(ctx(), a), tb = Tensor::from<float>(ctx(), b), tr = Tensor::from<float>(ctx(), r);
    Tensor tbias = Tensor::from<float>(ctx(), bias);
    for (const GemmVariant& variant : variants_for(ctx().device().info())) {
      Gemm gemm(ctx(), variant);
      Tensor tc = Tensor::of<float>(ctx(), M * N);
      Sequence seq(ctx());
      gemm.record(seq, ta, tb, &tbias, tc, {M, N, K}, BiasMode::per_row, Activation::relu, &tr);
      seq.submit();
      std::vector<float> c = tc.download<float>();
      for (uint32_t m = 0; m < M; ++m)
        for (uint32_t n = 0; n < N; ++n) {
          double e = bias[m] + r[m * N + n];
          for (uint32_t k = 0; k < K; ++k) e += double(a[m * K + k]) * b[k * N + n];
          ASSERT_NEAR(c[m * N + n], std::max(e, 0.0), 1e-5) << variant.describe() << " N " << N;
        }
    }
  }
}

// PReLU in the epilogue, one slope per row, after bias and residual; shapes
// the quads kernel takes (N % 4 == 0) and shapes only the others take.
TEST_F(GemmLayoutTest, PReluUsesOneSlopePerRow) {
  for (const auto [M, N, K] : {std::array<uint32_t, 3>{37, 29, 13}, std::array<uint32_t, 3>{19, 36, 20}}) {
    std::vector<float> a = test::random_floats(M * K, 41), b = test::random_floats(K * N, 42),
                       r = test::random_floats(M * N, 43), bias = test::random_floats(M, 44),
                       slopes = test::random_floats(M, 45);
    Tensor ta = Tensor::from<float>(ctx(), a), tb = Tensor::from<float>(ctx(), b), tr = Tensor::from<float>(ctx(), r);
    Tensor tbias = Tensor::from<float>(ctx(), bias), tslopes = Tensor::from<float>(ctx(), slopes);
    for (const GemmVariant& variant : variants_for(ctx().device().info()))
      for (bool residual : {false, true}) {
        Gemm gemm(ctx(), variant);
        Tensor tc = Tensor::of<float>(ctx(), M * N);
        Sequence seq(ctx());
        gemm.record(seq, ta, tb, &tbias, tc, {M, N, K}, BiasMode::per_row, Activation::prelu, residual ? &tr : nullptr,
                    &tslopes);
        seq.submit();
        std::vector<float> c = tc.download<float>();
        int negative = 0;
        for (uint32_t m = 0; m < M; ++m)
          for (uint32_t n = 0; n < N; ++n) {
            double e = bias[m] + (residual ? r[m * N + n] : 0.f);
            for (uint32_t k = 0; k < K; ++k) e += double(a[m * K + k]) * b[k * N + n];
            negative += e < 0;
            if (e < 0) e *= slopes[m];
            ASSERT_NEAR(c[m * N + n], e, 1e-5) << variant.describe() << " M " << M << " N " << N;
          }
        EXPECT_GT(negative, int(M * N / 4)) << "the case exercises the negative side";
      }
  }
}

TEST_F(GemmLayoutTest, PReluWithoutSlopesIsRefused) {
  Tensor t = Tensor::of<float>(ctx(), 64), few = Tensor::of<float>(ctx(), 2);
  Gemm gemm(ctx());
  Sequence seq(ctx());
  EXPECT_THROW(gemm.record(seq, t, t, nullptr, t, {4, 4, 4}, BiasMode::none, Activation::prelu), Error);
  EXPECT_THROW(gemm.record(seq, t, t, nullptr, t, {4, 4, 4}, BiasMode::none, Activation::prelu, nullptr, &few), Error);
}

TEST_F(GemmLayoutTest, TooSmallTensorsAreRefused) {
  Tensor small = Tensor::of<float>(ctx(), 10);
  Gemm gemm(ctx());
  Sequence seq(ctx());
  EXPECT_THROW(gemm.record(seq, small, small, nullptr, small, {4, 4, 4}), Error);
}

// Fully connected layers at small batches: odd M and K (K not a multiple of
// 4 or of the subgroup), columns past one dispatch's 8.
class GemvTest : public test::VulkanTest {};

TEST_F(GemvTest, MatchesEigenForFewColumns) {
  if (!ctx().device().info().runs_shuffle_kernels()) GTEST_SKIP() << "no subgroup shuffles";
  struct Case {
    uint32_t M, K, N;
    Activation act;
  };
  for (const Case& c : {Case{61, 1085, 1, Activation::none}, Case{1024, 2205, 2, Activation::relu},
                        Case{5, 3, 3, Activation::none}, Case{157, 1024, 11, Activation::relu}}) {
    RowMatrix w = Eigen::Map<RowMatrix>(test::random_floats(std::size_t(c.M) * c.K, c.M).data(), c.M, c.K);
    RowMatrix x = Eigen::Map<RowMatrix>(test::random_floats(std::size_t(c.K) * c.N, c.K).data(), c.K, c.N);
    std::vector<float> bias = test::random_floats(c.M, 7);
    Eigen::MatrixXd want = w.cast<double>() * x.cast<double>();
    for (uint32_t m = 0; m < c.M; ++m)
      for (uint32_t n = 0; n < c.N; ++n) {
        want(m, n) += bias[m];
        if (c.act == Activation::relu) want(m, n) = std::max(want(m, n), 0.0);
      }
    Gemv gemv(ctx(), c.M, c.K, std::span<const float>(w.data(), w.size()), bias);
    Tensor tx = Tensor::from<float>(ctx(), std::span<const float>(x.data(), x.size()));
    Tensor ty = Tensor::of<float>(ctx(), std::size_t(c.M) * c.N);
    Sequence seq(ctx());
    gemv.record(seq, tx, ty, c.N, c.act);
    seq.submit();
    std::vector<float> got = ty.download<float>();
    for (uint32_t m = 0; m < c.M; ++m)
      for (uint32_t n = 0; n < c.N; ++n)
        ASSERT_NEAR(got[m * c.N + n], want(m, n), 1e-5 * (1 + std::abs(want(m, n)))) << c.M << "x" << c.K << "x" << c.N;
  }
}

TEST(GemmVariantText, ParsesAndRejects) {
  EXPECT_EQ(GemmVariant::parse("bcast:8:4:4").describe(), "bcast:8:4:4");
  EXPECT_EQ(GemmVariant::parse("quads:16:8").describe(), "quads:16:8");
  EXPECT_THROW(GemmVariant::parse("quads:8:9"), Error);  // more rows than lanes
  EXPECT_EQ(GemmVariant::parse("tiled:16:16:4:16").describe(), "tiled:16:16:4:16");
  EXPECT_THROW(GemmVariant::parse("lanes:8:0:2"), Error);
  EXPECT_THROW(GemmVariant::parse("fast"), Error);
}

}  // namespace
}  // namespace vkm
