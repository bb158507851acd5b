// Smoothing: the One-Euro filter's behaviour, axis-angle wrapping, the
// per-track smoother, and a synthetic sequence through the whole pipeline
// where the smoothed fit must be closer to the truth than per-frame fits.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <numeric>
#include <random>

#include "host/body_params.hpp"
#include "host/fit/body_fitter.hpp"
#include "host/pipeline.hpp"
#include "host/regress/weak_perspective.hpp"
#include "host/smooth/motion_smoother.hpp"
#include "host/smooth/offline_smoother.hpp"
#include "host/smooth/one_euro.hpp"
#include "host/smooth/whittaker.hpp"
#include "host/smooth/window_smoother.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::host::smooth {
namespace {

Eigen::VectorXd scalar(double v) { return Eigen::VectorXd::Constant(1, v); }

Eigen::Matrix3d rotation(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  return angle < 1e-12 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

TEST(OneEuroFilter, PassesAConstantAndTheFirstSample) {
  OneEuroFilter f({1.0, 0.5, 1.0});
  EXPECT_DOUBLE_EQ(f.filter(scalar(3.5), 0.0)[0], 3.5);
  for (int i = 1; i < 50; ++i) EXPECT_NEAR(f.filter(scalar(3.5), i / 30.0)[0], 3.5, 1e-12);
}

TEST(OneEuroFilter, RemovesMostNoiseAtRestAndFollowsARampWithLittleLag) {
  // Noise the size of a fit's frame-to-frame scatter in quaternion
  // components (0.01, about 1 degree): too little speed to raise the cut-off.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.01);
  OneEuroFilter f({1.0, 0.5, 1.0});
  double raw_sq = 0, out_sq = 0;
  for (int i = 0; i < 600; ++i) {
    const double x = noise(rng), y = f.filter(scalar(x), i / 30.0)[0];
    if (i >= 30) raw_sq += x * x, out_sq += y * y;
  }
  EXPECT_LT(std::sqrt(out_sq / raw_sq), 0.35) << "at rest, 1 Hz at 30 fps keeps about a third of white noise";
  // A ramp of 2 units/s: a fixed 1 Hz low-pass lags by 1/(2 pi fc) s (0.32 units);
  // the speed term raises the cut-off and shortens the lag.
  OneEuroFilter ramp({1.0, 0.5, 1.0});
  double lag = 0;
  for (int i = 0; i < 120; ++i) lag = 2 * i / 30.0 - ramp.filter(scalar(2 * i / 30.0), i / 30.0)[0];
  EXPECT_GT(lag, 0);
  EXPECT_LT(lag, 0.2);
}

TEST(OneEuroFilter, RestartsWhenTimeDoesNotAdvance) {
  OneEuroFilter f;
  f.filter(scalar(0), 0.0);
  f.filter(scalar(0), 0.1);
  EXPECT_DOUBLE_EQ(f.filter(scalar(7), 0.1)[0], 7.0);
}

TEST(AxisAngle, WrapsToTheShortFormOfTheSameRotation) {
  for (const Eigen::Vector3f& v : {Eigen::Vector3f(0, 0, 135), Eigen::Vector3f(3.5f, -1, 0.2f),
                                   Eigen::Vector3f(-20, 5, 3), Eigen::Vector3f(0.1f, 0.2f, 0.3f)}) {
    Eigen::Vector3f w = v;
    host::wrap_axis_angle(w.data());
    EXPECT_LE(w.norm(), float(std::numbers::pi) + 1e-5f);
    const Eigen::Matrix3d a = rotation(v.cast<double>()),
                          b = rotation(w.cast<double>());
    EXPECT_LT((a - b).norm(), 2e-4) << v.transpose();
  }
}

PersonResult still_person(const Eigen::Vector3f& orient, double tx) {
  PersonResult p;
  p.detection.track_id = 3;
  p.body_crop.scale_ratio = 1.0;
  p.body_crop.top_left = {0, 0};
  p.params.global_orient = orient;
  p.params.body_pose.setZero();
  p.params.body_pose_72.setZero();
  p.params.left_hand_pose.setZero(), p.params.right_hand_pose.setZero();
  p.params.betas.setZero();
  p.body_camera = regress::body_camera_from_image(Eigen::Vector3d(400, tx, 200), 1.0, {0, 0});
  return p;
}

TEST(MotionSmoother, SmoothsAcrossTheAxisAngleFlipAtPi) {
  // A body turned half round, its fit alternating between the two axis-angle
  // forms of nearly the same rotation (axis z and -z at ~pi): the filtered
  // rotation must stay next to both, not average them to the identity.
  MotionSmoother smoother(smoother_settings(SmoothLevel::strong));
  for (int f = 0; f < 30; ++f) {
    const float angle = float(std::numbers::pi) - 0.02f;
    std::vector<PersonResult> people{still_person(Eigen::Vector3f(0, 0, f % 2 ? angle : -angle), 300)};
    smoother.smooth(people, f / 30.0);
    const Eigen::Matrix3d out = rotation(people[0].params.global_orient.cast<double>());
    const Eigen::Matrix3d truth = rotation(Eigen::Vector3d(0, 0, angle));
    EXPECT_LT(Eigen::AngleAxisd(out.transpose() * truth).angle(), 0.05) << "frame " << f;
    EXPECT_LE(people[0].params.global_orient.norm(), float(std::numbers::pi) + 1e-5f);
  }
}

TEST(MotionSmoother, OneShapePerTrackAndLessCameraNoise) {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0, 3);
  MotionSmoother smoother(smoother_settings(SmoothLevel::light));
  double raw_sq = 0, out_sq = 0;
  Eigen::Matrix<float, 10, 1> betas_sum = Eigen::Matrix<float, 10, 1>::Zero();
  for (int f = 0; f < 90; ++f) {
    const double tx = 300 + noise(rng);
    std::vector<PersonResult> people{still_person(Eigen::Vector3f(float(std::numbers::pi), 0, 0), tx)};
    people[0].params.betas.setConstant(float(noise(rng)));
    betas_sum += people[0].params.betas;
    smoother.smooth(people, f / 30.0);
    const Eigen::Vector3d S_T = regress::body_camera_in_image(people[0].body_camera, 1.0, {0, 0});
    EXPECT_NEAR(S_T[0], 400, 1e-3) << "a steady scale stays";
    if (f >= 10) raw_sq += (tx - 300) * (tx - 300), out_sq += (S_T[1] - 300) * (S_T[1] - 300);
    EXPECT_LT((people[0].params.betas - betas_sum / float(f + 1)).norm(), 1e-4) << "betas: the track's running mean";
  }
  EXPECT_LT(std::sqrt(out_sq / raw_sq), 0.7);
}

// The Whittaker smoother's defining property, checked from outside: its output
// x = A^-1 y, A = I + lambda D^T D, is the minimiser of |x - y|^2 +
// lambda |D x|^2, so the gradient x - y + lambda D^T D x is zero at it.
Eigen::VectorXd smoothed(const std::vector<int>& offsets, const Eigen::VectorXd& y, double lambda) {
  // Every sample's smoothed value: the weights with that sample as the centre.
  Eigen::VectorXd x(y.size());
  for (std::size_t c = 0; c < offsets.size(); ++c) {
    std::vector<int> shifted;
    for (int o : offsets) shifted.push_back(o - offsets[c]);
    x[Eigen::Index(c)] = WindowSmoother::centre_weights(shifted, lambda).dot(y);
  }
  return x;
}

TEST(WindowSmoother, WeightsMinimiseClosenessPlusAcceleration) {
  const std::vector<int> offsets = {-4, -3, -2, -1, 0, 1, 2, 3, 4};
  const double lambda = 0.35;
  const Eigen::VectorXd w = WindowSmoother::centre_weights(offsets, lambda);
  EXPECT_NEAR(w.sum(), 1.0, 1e-12) << "a constant is kept";
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(w[i], w[8 - i], 1e-12) << "zero phase: symmetric weights";
  Eigen::VectorXd y(9);
  for (int i = 0; i < 9; ++i) y[i] = std::sin(1.3 * i) + 0.2 * i * i;
  const Eigen::VectorXd x = smoothed(offsets, y, lambda);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(7, 9);
  for (int i = 0; i < 7; ++i) D(i, i) = 1, D(i, i + 1) = -2, D(i, i + 2) = 1;
  const Eigen::VectorXd gradient = x - y + lambda * D.transpose() * (D * x);
  EXPECT_LT(gradient.norm(), 1e-9);
  EXPECT_LT((D * x).norm(), 0.8 * (D * y).norm()) << "the acceleration falls (to 0.64 here)";
  // With gaps (a track unseen for a frame) and at a track's end (no future
  // frames), a line is kept exactly: its divided differences are zero.
  for (const std::vector<int>& o : {std::vector<int>{-4, -3, -1, 0, 2}, std::vector<int>{-3, -2, -1, 0}}) {
    const Eigen::VectorXd wo = WindowSmoother::centre_weights(o, 10.0);
    double value = 0;
    for (std::size_t i = 0; i < o.size(); ++i) value += wo[Eigen::Index(i)] * (1 + 2 * o[i]);
    EXPECT_NEAR(value, 1.0, 1e-9);
  }
  EXPECT_NEAR(WindowSmoother::centre_weights({0}, lambda)[0], 1.0, 1e-12);
  EXPECT_NEAR(WindowSmoother::centre_weights({-1, 0}, lambda)[1], 1.0, 1e-12) << "two frames: nothing to penalise";
  // The alternating sequence, all noise at the highest frequency: the
  // response 1 / (1 + 16 lambda) in the middle of a long window.
  std::vector<int> long_window;
  for (int o = -12; o <= 12; ++o) long_window.push_back(o);
  const Eigen::VectorXd wl = WindowSmoother::centre_weights(long_window, lambda);
  double alternating = 0;
  for (int i = 0; i < 25; ++i) alternating += wl[i] * ((i % 2) ? -1.0 : 1.0);
  EXPECT_NEAR(alternating, 1 / (1 + 16 * lambda), 1e-5);  // the window's ends: 2e-6
}

TEST(WindowSmoother, KeepsItsResponseInHertzAcrossFrameRates) {
  // lambda scaled as fps^4, as both offline windows do (0.2 at 10 frames/s
  // is the keypoint window's): a 1 Hz swing sampled at 10 and at 30
  // frames/s comes out with the same amplitude (97%); a 3 Hz wobble is cut
  // below half at both (0.42 and 0.30: the scaling is exact only well below
  // the frame rate).
  for (double hz : {1.0, 3.0}) {
    std::vector<double> gains;
    for (double fps : {10.0, 30.0}) {
      const int half = offline_half_window(fps) + 10;
      std::vector<int> offsets;
      for (int o = -half; o <= half; ++o) offsets.push_back(o);
      const Eigen::VectorXd w = WindowSmoother::centre_weights(offsets, 0.2 * std::pow(fps / 10, 4));
      double gain = 0;
      for (int i = 0; i < int(offsets.size()); ++i) gain += w[i] * std::cos(2 * std::numbers::pi * hz * offsets[std::size_t(i)] / fps);
      gains.push_back(gain);
    }
    if (hz == 1.0) {
      EXPECT_NEAR(gains[0], gains[1], 0.01);
      EXPECT_GT(gains[0], 0.96);
    } else {
      EXPECT_LT(std::max(gains[0], gains[1]), 0.45);
    }
  }
  EXPECT_EQ(offline_half_window(10), 4);
  EXPECT_EQ(offline_half_window(30), 12);
  EXPECT_EQ(offline_half_window(1000), 32) << "a bogus frame rate does not make a huge window";
}

TEST(WindowSmoother, DelaysByHalfAWindowAndReturnsEveryFrameInOrder) {
  WindowSmoother window(2, 0.35);
  std::vector<int> out;
  for (int f = 0; f < 7; ++f) {
    FrameResult frame;
    frame.index = f;
    // Track 4 in every frame, track 5 from frame 3 on.
    frame.people.push_back(still_person(Eigen::Vector3f(3.0f, 0, 0.01f * float(f)), 300 + f));
    frame.people.back().detection.track_id = 4;
    if (f >= 3) frame.people.push_back(still_person(Eigen::Vector3f(3.0f, 0.1f, 0), 100)),
                frame.people.back().detection.track_id = 5;
    window.push(std::move(frame));
    while (auto ready = window.pop()) {
      EXPECT_EQ(ready->index, f - 2) << "out half a window (2 frames) later";
      out.push_back(ready->index);
      // A steady translation ramp is a line: kept exactly.
      const Eigen::Vector3d S_T = regress::body_camera_in_image(ready->people[0].body_camera, 1.0, {0, 0});
      EXPECT_NEAR(S_T[1], 300 + ready->index, 1e-4);
      EXPECT_NEAR(ready->people[0].params.global_orient[2], 0.01f * float(ready->index), 1e-5);
    }
  }
  while (auto ready = window.pop(true)) out.push_back(ready->index);
  EXPECT_EQ(out, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
}

TEST(Whittaker, WeightlessSamplesDoNotPullAndLinesAreKept) {
  const std::vector<int> offsets = {-2, -1, 0, 1, 2};
  // The sample at -1 weighs nothing: a wild value there changes nothing.
  const Eigen::VectorXd w = (Eigen::VectorXd(5) << 1, 0, 1, 1, 0.5).finished();
  const std::optional<Eigen::VectorXd> c = whittaker_centre_weights(offsets, w, 0.3);
  ASSERT_TRUE(c);
  EXPECT_EQ((*c)[1], 0.0);
  EXPECT_NEAR(c->sum(), 1.0, 1e-12);
  double line = 0;
  for (int i = 0; i < 5; ++i) line += (*c)[i] * (3 - 2 * offsets[std::size_t(i)]);
  EXPECT_NEAR(line, 3.0, 1e-9) << "a line is kept whatever the weights";
  // The centre itself unseen: filled in from its neighbours (still a line).
  const std::optional<Eigen::VectorXd> fill = whittaker_centre_weights(offsets, (Eigen::VectorXd(5) << 1, 1, 0, 1, 1).finished(), 0.3);
  ASSERT_TRUE(fill);
  EXPECT_EQ((*fill)[2], 0.0);
  // Nothing to smooth toward: one weighted sample of several, or no centre.
  EXPECT_FALSE(whittaker_centre_weights(offsets, (Eigen::VectorXd(5) << 0, 0, 1, 0, 0).finished(), 0.3));
  EXPECT_FALSE(whittaker_centre_weights({-1, 1}, Eigen::VectorXd::Ones(2), 0.3));
  EXPECT_FALSE(whittaker_centre_weights(offsets, Eigen::VectorXd::Ones(4), 0.3));
  EXPECT_TRUE(whittaker_centre_weights({0}, Eigen::VectorXd::Ones(1), 0.3));
  // Bad input gives nothing rather than infinities.
  EXPECT_FALSE(whittaker_centre_weights({-1, -1, 0}, Eigen::VectorXd::Ones(3), 0.3)) << "a repeated offset";
  EXPECT_FALSE(whittaker_centre_weights({-1, 0, 1}, (Eigen::VectorXd(3) << 1, -1, 1).finished(), 0.3));
  EXPECT_FALSE(whittaker_centre_weights({-1, 0, 1}, (Eigen::VectorXd(3) << 1, NAN, 1).finished(), 0.3));
  EXPECT_FALSE(whittaker_centre_weights({-1, 0, 1}, Eigen::VectorXd::Ones(3), -1));
  const std::optional<Eigen::VectorXd> none = whittaker_centre_weights({-1, 0, 1}, Eigen::VectorXd::Ones(3), 0);
  ASSERT_TRUE(none);
  EXPECT_EQ(*none, Eigen::Vector3d(0, 1, 0)) << "lambda 0: the sample itself";
}

// The banded solve against a dense one, at awkward sizes: windows of 1 to
// 13 samples and 49 (60 frames/s), gaps, weights of 0 (the centre's too),
// lambdas up to those of 60 frames/s (0.17 * 6^4 = 220) with small weights,
// where an unpivoted factorisation loses the most; the robust smoother's
// several right-hand sides against the dense solution too.
TEST(Whittaker, BandedSolveEqualsADenseOneAtAwkwardSizes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int n : {1, 2, 3, 4, 5, 6, 7, 9, 13, 49}) {
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<int> offsets;
      int o = 0;
      for (int i = 0; i < n; ++i) offsets.push_back(o), o += 1 + (u(rng) < 0.2 ? 2 : 0);  // a few gaps
      const int centre = int(u(rng) * n) % n;
      for (int& v : offsets) v -= offsets[std::size_t(centre)];
      Eigen::VectorXd w(n);
      const bool steep = trial >= 3;  // 60 frames/s: lambda 220, confidences near 0.05
      for (int i = 0; i < n; ++i) w[i] = u(rng) < 0.25 ? 0.0 : steep ? 0.05 + 0.05 * u(rng) : 0.1 + u(rng);
      const double lambda = steep ? 220 : 0.05 + 3 * u(rng);
      const std::optional<Eigen::VectorXd> c = whittaker_centre_weights(offsets, w, lambda);
      if ((w.array() > 0).count() < std::min(n, 2)) {
        EXPECT_FALSE(c);
        continue;
      }
      ASSERT_TRUE(c) << n;
      Eigen::MatrixXd A = w.asDiagonal();
      for (int i = 1; i + 1 < n; ++i) {
        const double h1 = offsets[std::size_t(i)] - offsets[std::size_t(i - 1)], h2 = offsets[std::size_t(i + 1)] - offsets[std::size_t(i)];
        Eigen::RowVectorXd d = Eigen::RowVectorXd::Zero(n);
        d[i - 1] = 2 / (h1 * (h1 + h2)), d[i] = -2 / (h1 * h2), d[i + 1] = 2 / (h2 * (h1 + h2));
        A += lambda * d.transpose() * d;
      }
      Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
      e[centre] = 1;
      const Eigen::VectorXd dense = w.asDiagonal() * A.ldlt().solve(e);
      EXPECT_LT((*c - dense).cwiseAbs().maxCoeff(), 1e-8 * (1 + dense.cwiseAbs().maxCoeff())) << "n " << n << " trial " << trial;
      // Two columns at once (robust_whittaker_centre's points), no reweighting: W y through A^-1.
      Eigen::MatrixXd y(n, 2);
      for (int i = 0; i < n; ++i) y.row(i) << 10 * u(rng), -5 * u(rng);
      const std::optional<Eigen::VectorXd> r = robust_whittaker_centre(offsets, w, lambda, y, 0);
      ASSERT_TRUE(r);
      const Eigen::Vector2d expected = A.ldlt().solve(w.asDiagonal() * y).row(centre).transpose();
      EXPECT_LT((*r - expected).cwiseAbs().maxCoeff(), 1e-8 * (1 + expected.cwiseAbs().maxCoeff())) << "n " << n;
    }
  }
}

TEST(Whittaker, RobustSmoothingIgnoresAnOutlierAndKeepsLines) {
  const std::vector<int> offsets = {-4, -3, -2, -1, 0, 1, 2, 3, 4};
  const Eigen::VectorXd w = Eigen::VectorXd::Constant(9, 0.9);
  // Points along a line in 2D, one of them misplaced by 30 px (a detector's
  // bad frame next to the centre).
  Eigen::MatrixXd y(9, 2);
  for (int i = 0; i < 9; ++i) y.row(i) << 100 + 3 * offsets[std::size_t(i)], 50 - offsets[std::size_t(i)];
  const Eigen::Vector2d on_line(100, 50);
  const std::optional<Eigen::VectorXd> line = robust_whittaker_centre(offsets, w, 0.3, y);
  ASSERT_TRUE(line);
  EXPECT_NEAR(((*line) - on_line).norm(), 0, 1e-9) << "a line is kept";
  y(5, 1) += 30;
  const Eigen::VectorXd c = *whittaker_centre_weights(offsets, w, 0.3);
  const Eigen::Vector2d linear = y.transpose() * c;
  const std::optional<Eigen::VectorXd> robust = robust_whittaker_centre(offsets, w, 0.3, y);
  ASSERT_TRUE(robust);
  EXPECT_GT((linear - on_line).norm(), 3.0) << "the squared distances follow the outlier";
  EXPECT_LT(((*robust) - on_line).norm(), 0.3 * (linear - on_line).norm()) << "the absolute ones much less";
  // No reweighing passes: the linear smoother's value.
  EXPECT_NEAR(((*robust_whittaker_centre(offsets, w, 0.3, y, 0)) - linear).norm(), 0, 1e-9);
  // The centre itself misplaced: smoothed back toward its neighbours' line.
  Eigen::MatrixXd centre_off = y;
  centre_off.row(5) = y.row(5) - Eigen::RowVector2d(0, 30);  // only the centre off the line
  centre_off(4, 1) += 30;
  const Eigen::Vector2d linear_centre = centre_off.transpose() * c;
  const std::optional<Eigen::VectorXd> robust_centre = robust_whittaker_centre(offsets, w, 0.3, centre_off);
  ASSERT_TRUE(robust_centre);
  EXPECT_GT((linear_centre - on_line).norm(), 10.0);
  EXPECT_LT(((*robust_centre) - on_line).norm(), 0.3 * (linear_centre - on_line).norm());
  // Weights act as in the linear smoother: samples of weight 0 are not read
  // (they may hold anything) and the centre unseen is filled in.
  Eigen::VectorXd holes = w;
  holes[5] = 0, holes[1] = 0;
  Eigen::MatrixXd garbage = y;
  garbage.row(5).setConstant(NAN), garbage.row(1).setConstant(1e30);
  const std::optional<Eigen::VectorXd> skipped = robust_whittaker_centre(offsets, holes, 0.3, garbage);
  ASSERT_TRUE(skipped);
  EXPECT_NEAR(((*skipped) - on_line).norm(), 0, 1e-6) << "without the outlier: the line";
  holes[4] = 0;
  const std::optional<Eigen::VectorXd> filled = robust_whittaker_centre(offsets, holes, 0.3, garbage);
  ASSERT_TRUE(filled);
  EXPECT_NEAR(((*filled) - on_line).norm(), 0, 1e-6) << "the centre unseen: filled in from the line";
  // Bad input: nothing.
  EXPECT_FALSE(robust_whittaker_centre(offsets, w, 0.3, y.topRows(8)));
  EXPECT_FALSE(robust_whittaker_centre(offsets, w, -1, y));
  EXPECT_FALSE(robust_whittaker_centre(offsets, w, 0.3, y, -1));
  EXPECT_FALSE(robust_whittaker_centre(offsets, w, 0.3, garbage)) << "a non-finite point that weighs";
  EXPECT_FALSE(robust_whittaker_centre({-1, -1, 0}, Eigen::VectorXd::Ones(3), 0.3, y.topRows(3)));
  EXPECT_EQ(*robust_whittaker_centre({-1, 0, 1}, Eigen::VectorXd::Ones(3), 0, y.topRows(3)), Eigen::VectorXd(y.row(1).transpose()))
      << "lambda 0: the sample itself";
}

// A tracked person whose keypoint 4 walks right along a line (x = 100 + 3 f)
// with +-2 px of alternating noise, keypoint 7 unseen on odd frames; the 3D
// body point 4, the face mesh, the irises and the body box carry the same
// alternating noise; 3D points only from frame 2 on (BlazePose's may be
// missing), a left-hand box on even frames. Keypoint 10 stands still at
// (80, 90) but for frame 6, where the detector put it 40 px off.
PersonDetection walker(int f, int track_id) {
  PersonDetection d;
  d.track_id = track_id;
  const float noise = f % 2 ? 2.0f : -2.0f;
  d.body = {10.0 + f + 0.5 * noise, 20, 50, 100};
  d.keypoints.assign(kBodyKeypoints, Keypoint{});
  d.keypoints[4] = {100.0f + 3.0f * float(f) + noise, 50, 0.9f};
  d.keypoints[7] = f % 2 ? Keypoint{500, 500, 0} : Keypoint{60, 70, 0.8f};
  d.keypoints[10] = {80, f == 6 ? 130.0f : 90.0f, 0.9f};
  if (f >= 2) {
    d.world.assign(kBodyKeypoints, Eigen::Vector3f::Zero());
    d.world[4] = Eigen::Vector3f(0.1f * float(f) + 0.01f * noise, 0, 0);
  }
  d.face_mesh.assign(3, Keypoint{200.0f + noise, 40, 0.7f});
  d.iris.assign(kIrisKeypoints, Keypoint{210.0f - noise, 45, 0.7f});
  if (f % 2 == 0) d.left_hand = Box{300.0 + f, 60, 20, 20};
  return d;
}

TEST(KeypointWindow, SmoothsEachTrackInTheWindowByConfidence) {
  KeypointWindow window(3, 1.0);
  std::vector<int> out;
  // The frames where the window reaches 3 frames each side of the track
  // (frame 8 is empty: the track has a gap there; frames run 0..11).
  const auto inside = [](int f) { return f >= 3 && f <= 5; };
  auto check = [&](KeypointWindow::Ready& r) {
    const int f = r.frame.index;
    out.push_back(f);
    if (f == 8) {
      EXPECT_TRUE(r.people.empty());
      return;
    }
    ASSERT_EQ(r.people.size(), 2u);
    EXPECT_EQ(r.frame.detections.size(), 2u) << "the frame's detections stay as detected";
    EXPECT_EQ(r.frame.detections[0].keypoints[4].x, walker(f, 1).keypoints[4].x);
    const PersonDetection& p = r.people[0];
    const float noise = 2;
    // Inside the sequence the alternating noise mostly goes (the linear
    // smoother's response to it is 1 / (1 + 16 lambda) in a long window; the
    // keypoints' and 3D points' robust one keeps a little more); at the ends
    // and next to the gap less, but it still falls.
    const float keep = inside(f) ? 0.25f : 1.0f, keep_robust = inside(f) ? 0.4f : 1.0f;
    EXPECT_LT(std::abs(p.keypoints[4].x - (100.0f + 3.0f * float(f))), keep_robust * noise) << "frame " << f;
    // The misplaced frame hardly pulls its neighbours: the linear smoother
    // would move frames 5 and 7 by 10 and 12 px of its 40.
    if (f != 6) {
      EXPECT_LT(std::abs(p.keypoints[10].y - 90), f == 5 || f == 7 ? 1.0f : 2.0f) << "frame " << f;
    }
    EXPECT_EQ(p.keypoints[4].confidence, 0.9f);
    if (f % 2) {
      EXPECT_EQ(p.keypoints[7].x, 500) << "unseen in this frame: left as it was";
      EXPECT_EQ(p.keypoints[7].confidence, 0);
    } else {
      EXPECT_NEAR(p.keypoints[7].x, 60, 1e-3) << "the unseen frames' (500, 500) do not pull";
    }
    if (f >= 2) {
      ASSERT_EQ(p.world.size(), kBodyKeypoints);
      EXPECT_LT(std::abs(p.world[4].x() - 0.1f * float(f)), keep_robust * 0.01f * noise) << "frame " << f;
    } else {
      EXPECT_TRUE(p.world.empty()) << "no 3D points here: none made up";
    }
    EXPECT_LT(std::abs(p.face_mesh[2].x - 200), keep * noise) << "frame " << f;
    EXPECT_LT(std::abs(p.iris[9].x - 210), keep * noise) << "frame " << f;
    EXPECT_LT(std::abs(p.body.x - (10.0 + f)), keep * 0.5 * noise) << "frame " << f;
    EXPECT_EQ(p.left_hand.has_value(), f % 2 == 0) << "a hand box only where the frame has one";
    if (p.left_hand) {
      EXPECT_NEAR(p.left_hand->x, 300.0 + f, 1e-9) << "a box moving steadily is kept";
    }
    // The untracked person passes unchanged.
    EXPECT_EQ(r.people[1].keypoints[4].x, walker(f, -1).keypoints[4].x);
  };
  for (int f = 0; f < 12; ++f) {
    FrameResult frame;
    frame.index = f;
    if (f != 8) frame.detections = {walker(f, 1), walker(f, -1)};
    std::vector<PersonDetection> people = frame.detections;
    window.push(std::move(frame), std::move(people));
    while (auto ready = window.pop()) {
      EXPECT_EQ(ready->frame.index, f - 3) << "out half a window later";
      check(*ready);
    }
  }
  while (auto ready = window.pop(true)) check(*ready);
  std::vector<int> all(12);
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(out, all);
}

TEST(OfflineSmoother, EstimatesEachFrameOnceFromItsSmoothedPeopleAndKeepsOrder) {
  std::vector<int> estimated;
  OfflineSmoother offline(10, [&](const FrameResult& f, const std::vector<PersonDetection>& people) {
    estimated.push_back(f.index);
    std::vector<PersonResult> results;
    for (const PersonDetection& d : people) {
      PersonResult r = still_person(Eigen::Vector3f(0, 0, 0.01f * float(f.index)), 300 + 2 * f.index);
      r.detection = d;
      results.push_back(r);
    }
    return results;
  });
  std::vector<int> out;
  for (int f = 0; f < 12; ++f) {
    FrameResult frame;
    frame.index = f;
    frame.detections = {walker(f, 1)};
    for (FrameResult& r : offline.push(frame, frame.detections)) {
      // At 10 frames/s both windows are 4 frames each side.
      EXPECT_EQ(r.index, f - 8);
      out.push_back(r.index);
    }
  }
  for (FrameResult& r : offline.finish()) {
    out.push_back(r.index);
    ASSERT_EQ(r.people.size(), 1u);
    EXPECT_LT(std::abs(r.people[0].detection.keypoints[4].x - (100.0f + 3.0f * float(r.index))), 2.0f);
    // A steady ramp of the camera and the orientation: kept.
    EXPECT_NEAR(regress::body_camera_in_image(r.people[0].body_camera, 1.0, {0, 0})[1], 300 + 2 * r.index, 1e-3);
  }
  std::vector<int> all(12);
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(out, all);
  EXPECT_EQ(estimated, all) << "every frame estimated once, in order";
}

// The synthetic sequence: the default model walks in place facing the
// camera, arms and legs swinging at 1 Hz, turning slowly, for 2 s at 30 fps.
// As the built-in detector does, each frame gives 2D keypoints (2 px noise)
// and BlazePose-like 3D body points relative to the mid-hip (3 cm noise):
// without those, a limb's swing toward or away from the camera is a guess
// that noise flips from frame to frame, and the test would measure that
// ambiguity instead of noise. The whole pipeline fits every frame (FM-OPT
// from the keypoints alone) without and with smoothing.
class SyntheticSequence : public test::VulkanTest {};

BodyParams walking_pose(double t) {
  BodyParams c{};
  // Upright (model y up is image y down), facing the camera, turning +- 0.2 rad.
  const Eigen::AngleAxisd orient(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(0.2 * std::sin(0.5 * t), Eigen::Vector3d::UnitY()));
  c.global_orient = (orient.axis() * orient.angle()).cast<float>();
  c.body_pose.setZero();
  c.left_hand_pose.setZero(), c.right_hand_pose.setZero();
  c.betas.setZero();
  c.betas[0] = 0.5f;
  const float s = float(std::sin(2 * std::numbers::pi * t)), k = float(std::cos(2 * std::numbers::pi * t));
  auto set = [&](int joint, Eigen::Vector3f aa) { c.body_pose.segment<3>((joint - 1) * 3) = aa; };
  set(1, {0.5f * s, 0, 0.05f});                   // left hip
  set(2, {-0.5f * s, 0, -0.05f});                 // right hip
  set(4, {0.4f + 0.3f * k, 0, 0});                // left knee
  set(5, {0.4f - 0.3f * k, 0, 0});                // right knee
  set(16, {-0.4f * s, 0, -1.1f});                 // left shoulder: arm down, swinging
  set(17, {0.4f * s, 0, 1.1f});                   // right shoulder
  set(18, {0, -0.4f - 0.2f * s, 0});              // left elbow
  set(19, {0, 0.4f - 0.2f * s, 0});               // right elbow
  c.body_pose_72.setZero();
  c.body_pose_72.head<3>() = c.global_orient;
  c.body_pose_72.segment<63>(3) = c.body_pose;
  return c;
}

TEST_F(SyntheticSequence, SmoothedFitIsCloserToTheTruthThanPerFrameFits) {
  const std::string model_path = std::string(VKMOCAP_SOURCE_DIR) + "/data/smplx_default.npz";
  const smplx::Model model = smplx::load_model(model_path);
  const fit::BodyFitter projector(model);
  const Eigen::Vector3d camera(500, 320, 240);  // pixels per metre, image position of the origin
  const int frames = 60;
  const double fps = 30;
  std::vector<std::vector<PersonDetection>> detections;
  std::vector<Eigen::MatrixXd> truth;  // BODY_25 in model space, root-relative
  std::mt19937 rng(2026);
  std::normal_distribution<double> noise(0, 2.0), metres(0, 0.03);
  for (int f = 0; f < frames; ++f) {
    const BodyParams c = walking_pose(f / fps);
    const auto points = projector.project(c, camera);
    std::vector<Keypoint> kp(kOpenPoseKeypoints);
    for (int k = 0; k < points.rows(); ++k)
      kp[std::size_t(fit::BodyFitter::keypoint_index(k))] = {float(points(k, 0) + noise(rng)),
                                                            float(points(k, 1) + noise(rng)), 0.9f};
    PersonDetection d = *detection_from_keypoints(kp);
    Eigen::MatrixXd j = projector.points_3d(c).topRows(25);
    j = j.rowwise() - j.row(8).eval();
    for (int k = 0; k < 25; ++k)
      d.world.push_back(j.row(k).transpose().cast<float>() +
                        Eigen::Vector3f(float(metres(rng)), float(metres(rng)), float(metres(rng))));
    detections.push_back({d});
    truth.push_back(j);
  }
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  auto run = [&](smooth::SmoothLevel level) {
    PipelineOptions options;
    options.integration = "optimize";
    options.face = false;
    options.smooth = level;
    Pipeline pipeline(ctx(), {model_path, "", "", ""}, options);
    StageTimer timer;
    double error = 0;
    int count = 0;
    auto score = [&](const FrameResult& frame) {
      const int f = frame.index;
      EXPECT_EQ(frame.people.size(), 1u);
      if (frame.people.empty()) return;
      EXPECT_EQ(frame.people[0].detection.track_id, 0);
      Eigen::MatrixXd j = frame.people[0].joints_3d.topRows(25).cast<double>();
      j = j.rowwise() - j.row(8).eval();
      if (f >= 5) error += (j - truth[std::size_t(f)]).rowwise().norm().mean(), ++count;
    };
    // --offline, as `vkmocap run` composes it.
    OfflineSmoother offline(fps, [&](const FrameResult& f, const std::vector<PersonDetection>& people) {
      return pipeline.estimate_tracked(image, people, timer, SequenceTime{f.index / fps});
    });
    auto finished = [&](std::vector<FrameResult> ready) {
      for (FrameResult& r : ready) pipeline.pose(r.people, image.size(), timer), score(r);
    };
    for (int f = 0; f < frames; ++f) {
      FrameResult frame;
      frame.index = f;
      if (level == SmoothLevel::offline) {
        std::vector<PersonDetection> people = detections[std::size_t(f)];
        pipeline.track(people, timer);
        finished(offline.push(std::move(frame), std::move(people)));
      } else {
        frame.people = pipeline.process(image, detections[std::size_t(f)], timer, SequenceTime{f / fps});
        score(frame);
      }
    }
    finished(offline.finish());
    EXPECT_EQ(count, frames - 5);
    return error / count;
  };
  const double per_frame = run(SmoothLevel::none), light = run(SmoothLevel::light), offline = run(SmoothLevel::offline);
  std::cout << "synthetic walk, 2 px noise: mean BODY_25 error (root-relative) per-frame " << per_frame * 1000
            << " mm, light " << light * 1000 << " mm, offline " << offline * 1000 << " mm\n";
  // Zero-phase smoothing removes noise without lag: closer to the truth.
  EXPECT_LT(offline, per_frame);
  // A causal filter lags a 1 Hz swing: it trades accuracy for less jitter
  // (bench/README.md); it must not wreck the fit.
  EXPECT_LT(light, 1.5 * per_frame);
}

}  // namespace
}  // namespace vkm::host::smooth
