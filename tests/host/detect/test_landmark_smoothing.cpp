// The detector's landmark filter (MediaPipe's One-Euro smoothing): a still
// point's noise is held, a fast point is followed with little lag, and the
// filter starts over where its input stops being one sequence.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "host/detect/landmark_smoothing.hpp"

namespace vkm::host::detect {
namespace {

constexpr double kFps = 30;

TEST(LandmarkSmoother, FirstSamplePassesThrough) {
  LandmarkSmoother filter({0.05, 80, 1});
  std::vector<double> v{10, 20, 30};
  filter.apply(0.0, 100, v);
  EXPECT_EQ(v, (std::vector<double>{10, 20, 30}));
  EXPECT_TRUE(filter.started());
}

// A still point with 1 px of noise on an object 200 px across: MediaPipe's
// pose settings keep about a quarter of its motion (more of larger noise,
// which reads as speed).
TEST(LandmarkSmoother, StillPointsHoldStill) {
  LandmarkSmoother filter({0.05, 80, 1});
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0, 1);
  double raw_motion = 0, smoothed_motion = 0, last_raw = 0, last_smoothed = 0;
  for (int f = 0; f < 300; ++f) {
    std::vector<double> v{100 + noise(random)};
    const double raw = v[0];
    filter.apply(f / kFps, 200, v);
    if (f >= 30) raw_motion += std::abs(raw - last_raw), smoothed_motion += std::abs(v[0] - last_smoothed);
    last_raw = raw, last_smoothed = v[0];
  }
  EXPECT_LT(smoothed_motion, 0.4 * raw_motion);
  EXPECT_NEAR(last_smoothed, 100, 1.5);
}

// One object scale a second (200 px/s, 6.7 px a frame): the cut-off rises to
// about 80 Hz and the filter trails the point by under a pixel; without the
// speed term (beta 0) it would trail by over a hundred.
TEST(LandmarkSmoother, FastPointsAreFollowed) {
  for (double beta : {80.0, 0.0}) {
    LandmarkSmoother filter({0.05, beta, 1});
    double lag = 0;
    for (int f = 0; f <= 60; ++f) {
      const double truth = 200 * f / kFps;
      std::vector<double> v{truth, 50};
      filter.apply(f / kFps, 200, v);
      lag = truth - v[0];
      EXPECT_NEAR(v[1], 50, 1e-9) << "a still coordinate stays where it is";
    }
    if (beta > 0) EXPECT_LT(lag, 1.0) << "pixels behind after two seconds";
    else EXPECT_GT(lag, 100.0);
  }
}

TEST(LandmarkSmoother, StartsOverWhereTheSequenceBreaks) {
  LandmarkSmoother filter({0.05, 80, 1});
  std::vector<double> v{0, 0};
  filter.apply(0.0, 100, v);
  v = {10, 10};
  filter.apply(1 / kFps, 100, v);
  EXPECT_LT(v[0], 10) << "smoothed";
  v = {40, 40};
  filter.apply(1 / kFps, 100, v);  // the same time again (a seek): passes through
  EXPECT_EQ(v[0], 40);
  v = {1, 2, 3};
  filter.apply(2 / kFps, 100, v);  // another number of values
  EXPECT_EQ(v, (std::vector<double>{1, 2, 3}));
  v = {1, 2, 0};
  filter.apply(3 / kFps, 0, v);  // no object scale
  EXPECT_EQ(v, (std::vector<double>{1, 2, 0}));
  filter.reset();
  EXPECT_FALSE(filter.started());
  v = {9, 9, 9};
  filter.apply(4 / kFps, 100, v);
  EXPECT_EQ(v, (std::vector<double>{9, 9, 9}));
}

}  // namespace
}  // namespace vkm::host::detect
