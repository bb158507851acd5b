// TrackMemory (what later stages keep per track, and when they forget it)
// and TrackShape (one shape per track).
#include <gtest/gtest.h>

#include "host/smooth/track_shape.hpp"
#include "host/track/track_memory.hpp"

namespace vkm::host {
namespace {

TEST(TrackMemory, RemembersTracksWithinPatienceAndForgetsOlderOnes) {
  track::TrackMemory<int> memory(2.0);
  memory.seen(7, 0.0) = 70;
  memory.seen(8, 1.0) = 80;
  memory.forget_stale(2.0);  // 7 last seen 2.0 ago: still within patience
  ASSERT_NE(memory.find(7), nullptr);
  EXPECT_EQ(*memory.find(7), 70);
  memory.forget_stale(2.5);  // 7: 2.5 ago, gone; 8: 1.5 ago, kept
  EXPECT_EQ(memory.find(7), nullptr);
  ASSERT_NE(memory.find(8), nullptr);
  EXPECT_EQ(*memory.find(8), 80);
  EXPECT_EQ(memory.find(9), nullptr);
  EXPECT_EQ(memory.size(), 1u);
}

TEST(TrackMemory, SeeingATrackKeepsItsStateAndRenewsIt) {
  track::TrackMemory<int> memory(1.0);
  int made = 0;
  auto make = [&made] { return ++made * 100; };
  EXPECT_EQ(memory.seen(3, 0.0, make), 100);
  memory.seen(3, 0.0, make) += 1;  // the same state, not a new one
  EXPECT_EQ(made, 1);
  memory.seen(3, 0.9, make);
  memory.forget_stale(1.8);  // 0.9 since it was last seen
  ASSERT_NE(memory.find(3), nullptr);
  EXPECT_EQ(*memory.find(3), 101);
  memory.forget_stale(5.0);
  EXPECT_EQ(memory.seen(3, 5.0, make), 200);  // came back too late: starts over
}

TEST(TrackMemory, TimeRunningBackwardsForgetsEverything) {
  track::TrackMemory<int> memory(10.0);
  memory.seen(1, 5.0) = 1;
  memory.forget_stale(0.0);  // a new sequence
  EXPECT_EQ(memory.find(1), nullptr);
}

TEST(TrackShape, IsTheRunningMeanOfTheBetas) {
  smooth::TrackShape shape;
  EXPECT_TRUE(shape.mean().isZero());
  Eigen::Matrix<float, 10, 1> a = Eigen::Matrix<float, 10, 1>::LinSpaced(-1, 1), b = Eigen::Matrix<float, 10, 1>::Constant(0.5f);
  shape.add(a);
  EXPECT_TRUE(shape.mean().isApprox(a));
  shape.add(b);
  shape.add(b);
  EXPECT_EQ(shape.count(), 3);
  EXPECT_TRUE(shape.mean().isApprox((a + 2 * b) / 3, 1e-6f));
}

}  // namespace
}  // namespace vkm::host
