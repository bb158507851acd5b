// Integration by optimisation: synthetic recovery. The default model is posed
// with known parameters, its keypoints projected (with noise and missing
// points), and the fit without a regressed start must find the body again.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <random>

#include "host/fit/body_fitter.hpp"
#include "smplx/forward.hpp"

namespace vkm::host::fit {
namespace {

const smplx::Model& default_model() {
  static const smplx::Model model = smplx::load_model(std::string(VKMOCAP_SOURCE_DIR) + "/data/smplx_default.npz");
  return model;
}

// Vertices of the full model (CPU reference forward, pose correctives included).
Eigen::MatrixXd vertices(const BodyParams& c) {
  const smplx::Model& m = default_model();
  smplx::Params<double> p = smplx::Params<double>::zeros(1, m.num_betas(), m.num_expression(), 45);
  p.global_orient.row(0) = c.global_orient.cast<double>().transpose();
  p.body_pose.row(0) = c.body_pose.cast<double>().transpose();
  p.left_hand_pose.row(0) = c.left_hand_pose.cast<double>().transpose();
  p.right_hand_pose.row(0) = c.right_hand_pose.cast<double>().transpose();
  p.betas.row(0).head(10) = c.betas.cast<double>().transpose();
  p.jaw_pose.row(0) = c.jaw_pose.cast<double>().transpose();
  smplx::ForwardOptions o;
  o.use_pca = false;
  return smplx::forward(m, p, o).vertices[0];
}

// Mean distance after the best similarity transform (Procrustes).
double procrustes_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::RowVector3d ca = a.colwise().mean(), cb = b.colwise().mean();
  const Eigen::MatrixXd A = a.rowwise() - ca, B = b.rowwise() - cb;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(A.transpose() * B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixV() * svd.matrixU().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d V = svd.matrixV();
    V.col(2) *= -1;
    R = V * svd.matrixU().transpose();
  }
  const double s = (B * R).cwiseProduct(A).sum() / A.squaredNorm();  // scale of a onto b
  const Eigen::MatrixXd aligned = (s * A * R.transpose());
  return (aligned - B).rowwise().norm().mean();
}

BodyParams known_pose(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  BodyParams c{};
  c.global_orient = Eigen::Vector3f(float(M_PI) + 0.15f * u(rng), 0.3f * u(rng), 0.1f * u(rng));
  c.body_pose.setZero();
  // Shoulders, elbows, hips and knees moved the way people move them.
  auto set = [&](int joint, Eigen::Vector3f aa) { c.body_pose.segment<3>((joint - 1) * 3) = aa; };
  set(16, {0.2f * u(rng), 0.3f * u(rng), -0.6f + 0.3f * u(rng)});  // left shoulder
  set(17, {0.2f * u(rng), 0.3f * u(rng), 0.6f + 0.3f * u(rng)});   // right shoulder
  set(18, {0, -0.6f - 0.3f * u(rng), 0});                           // left elbow (bends to -y)
  set(19, {0, 0.6f + 0.3f * u(rng), 0});                            // right elbow
  set(1, {-0.3f + 0.2f * u(rng), 0, 0.1f * u(rng)});                // left hip
  set(2, {0.1f * u(rng), 0, -0.1f + 0.1f * u(rng)});                // right hip
  set(4, {0.5f + 0.2f * u(rng), 0, 0});                             // left knee
  c.left_hand_pose.setZero(), c.right_hand_pose.setZero();
  for (int i = 0; i < 45; ++i) c.left_hand_pose[i] = 0.2f * u(rng), c.right_hand_pose[i] = 0.2f * u(rng);
  for (int i = 0; i < 10; ++i) c.betas[i] = 0.8f * u(rng);
  c.jaw_pose = Eigen::Vector3f(0.25f + 0.05f * u(rng), 0, 0);  // mouth open
  return c;
}

TEST(BodyFitter, RecoversAKnownPoseFromNoisyKeypoints) {
  BodyFitter fitter(default_model());
  for (uint32_t seed : {1u, 2u, 3u}) {
    const BodyParams truth = known_pose(seed);
    const Eigen::Vector3d camera(320, 300, 260);  // pixels per metre, image position of the origin
    const auto points = fitter.project(truth, camera);
    std::mt19937 rng(100 + seed);
    std::normal_distribution<double> noise(0, 1.5);
    std::uniform_real_distribution<double> coin(0, 1);
    FitInput in;
    in.keypoints.resize(kOpenPoseKeypoints);
    for (int k = 0; k < points.rows(); ++k) {
      Keypoint& kp = in.keypoints[BodyFitter::keypoint_index(k)];
      kp = {float(points(k, 0) + noise(rng)), float(points(k, 1) + noise(rng)), coin(rng) < 0.1 ? 0.f : 0.9f};
    }
    const FitResult fit = fitter.fit(in);
    const Eigen::MatrixXd v_fit = vertices(fit.params), v_true = vertices(truth);
    const double v2v = procrustes_error(v_fit, v_true);
    std::cout << "seed " << seed << ": 2D error " << fit.initial_error_px << " -> " << fit.stage1_error_px << " -> "
              << fit.stage2_error_px << " px, V2V after Procrustes " << v2v * 1000 << " mm, " << fit.iterations
              << " iterations, " << fit.ms << " ms\n";
    if (std::getenv("VKMOCAP_FIT_DIAG")) {
      for (int i = 0; i < 3; ++i) std::cout << " global " << truth.global_orient[i] << "/" << fit.params.global_orient[i];
      std::cout << "\n";
      for (int j = 1; j <= 21; ++j) {
        const Eigen::Vector3f a = truth.body_pose.segment<3>((j - 1) * 3), b = fit.params.body_pose.segment<3>((j - 1) * 3);
        if ((a - b).norm() > 0.3) std::cout << "  joint " << j << " truth " << a.transpose() << " fit " << b.transpose() << "\n";
      }
      BodyParams mix = fit.params;
      mix.betas = truth.betas;
      std::cout << "  V2V with the true betas " << procrustes_error(vertices(mix), v_true) * 1000 << " mm\n";
      mix = truth;
      mix.left_hand_pose = fit.params.left_hand_pose, mix.right_hand_pose = fit.params.right_hand_pose;
      std::cout << "  V2V of the true body with the fitted hands " << procrustes_error(vertices(mix), v_true) * 1000 << " mm\n";
      mix = truth;
      mix.global_orient = fit.params.global_orient;
      std::cout << "  V2V of the true body with the fitted orientation " << procrustes_error(vertices(mix), v_true) * 1000 << " mm\n";
      std::cout << "  betas truth " << truth.betas.transpose() << "\n  betas fit   " << fit.params.betas.transpose() << "\n";
    }
    EXPECT_NEAR(fit.params.jaw_pose[0], truth.jaw_pose[0], 0.1) << "the jaw opening, from the face keypoints";
    EXPECT_LT(fit.stage2_error_px, 4.0);
    EXPECT_LE(fit.stage2_error_px, fit.stage1_error_px + 0.05) << "stage 2 must not undo stage 1";
    // 2D keypoints leave limb depth ambiguous (an elbow bent toward the camera only foreshortens
    // the forearm): 34-78 mm is what the fit reaches on these seeds.
    EXPECT_LT(v2v, 0.1) << "vertex error after Procrustes, metres";
    EXPECT_LT(fit.stage2_error_px, fit.initial_error_px / 5);
  }
}

// What a detector would report for `truth` seen by `camera`: every model
// keypoint projected, with Gaussian noise of `px_noise` pixels, at confidence
// 0.9, and the 25 BODY_25 points in 3D relative to the mid-hip (as
// BlazePose's world landmarks are), with `metres_noise` metres per axis.
FitInput detections_of(const BodyFitter& fitter, const BodyParams& truth, const Eigen::Vector3d& camera, std::mt19937& rng,
                       double px_noise, double metres_noise) {
  const auto points = fitter.project(truth, camera);
  const Eigen::MatrixXd world = fitter.points_3d(truth).topRows(25);
  std::normal_distribution<double> px(0, px_noise), metres(0, metres_noise);
  FitInput in;
  in.keypoints.resize(kOpenPoseKeypoints);
  for (int k = 0; k < points.rows(); ++k)
    in.keypoints[BodyFitter::keypoint_index(k)] = {float(points(k, 0) + px(rng)), float(points(k, 1) + px(rng)), 0.9f};
  for (int k = 0; k < 25; ++k)
    in.world.push_back((world.row(k) - world.row(8)).transpose().cast<float>() +
                       Eigen::Vector3f(float(metres(rng)), float(metres(rng)), float(metres(rng))));
  return in;
}

TEST(BodyFitter, WorldPointsResolveTheDepthOf2dKeypoints) {
  // The same recovery with BlazePose-like 3D body points (relative to the
  // mid-hip, 1 cm noise) added: the limbs' depth is no longer a guess.
  BodyFitter fitter(default_model());
  for (uint32_t seed : {1u, 2u, 3u}) {
    const BodyParams truth = known_pose(seed);
    std::mt19937 rng(200 + seed);
    FitInput in = detections_of(fitter, truth, {320, 300, 260}, rng, 1.5, 0.01);
    const FitResult with_world = fitter.fit(in);
    in.world.clear();
    const FitResult without = fitter.fit(in);
    const Eigen::MatrixXd v_true = vertices(truth);
    const double v2v_world = procrustes_error(vertices(with_world.params), v_true);
    const double v2v_2d = procrustes_error(vertices(without.params), v_true);
    std::cout << "seed " << seed << ": V2V after Procrustes " << v2v_2d * 1000 << " mm from 2D keypoints, "
              << v2v_world * 1000 << " mm with 3D points, 2D error " << with_world.stage2_error_px << " px, "
              << with_world.ms << " ms\n";
    EXPECT_LT(v2v_world, 0.045);
    EXPECT_LT(v2v_world, v2v_2d);
    EXPECT_LT(with_world.stage2_error_px, 4.0);
  }
}

// A walker's pose: arms hanging and swinging, legs in stride (seeded).
BodyParams walking_pose(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  BodyParams c{};
  c.global_orient = Eigen::Vector3f(float(M_PI), 0.2f * u(rng), 0);
  c.body_pose.setZero();
  const float swing = u(rng);
  auto set = [&](int joint, Eigen::Vector3f aa) { c.body_pose.segment<3>((joint - 1) * 3) = aa; };
  set(16, {-0.4f * swing, 0, -1.0f + 0.15f * u(rng)});  // left shoulder: arm down, swinging
  set(17, {0.4f * swing, 0, 1.0f + 0.15f * u(rng)});    // right shoulder
  set(18, {0, -0.5f + 0.2f * u(rng), 0});               // left elbow
  set(19, {0, 0.5f + 0.2f * u(rng), 0});                // right elbow
  set(1, {0.5f * swing, 0, 0.05f});                     // left hip
  set(2, {-0.5f * swing, 0, -0.05f});                   // right hip
  set(4, {0.4f + 0.3f * u(rng), 0, 0});                 // left knee
  set(5, {0.4f + 0.3f * u(rng), 0, 0});                 // right knee
  c.left_hand_pose.setZero(), c.right_hand_pose.setZero();
  c.betas.setZero();
  return c;
}

TEST(BodyFitter, FitsAWalkerFromNoStart) {
  // No regressed pose: from the mean pose's outstretched arms a limb can
  // settle the wrong way round and stay there (here, from the mean pose
  // alone, a leg folded up); the fit also starts with the arms down and keeps
  // that result where it explains the keypoints and 3D points clearly better
  // (FitResult::data_cost below 0.8 times the mean pose's).
  BodyFitter fitter(default_model());
  // At four sizes in the image, 170, 340, 510 and 850 px tall: with the 2D
  // term in pixels in every stage, the larger three failed 1, 3 and 6 seeds
  // of 8 (limbs folded or the wrong way round; FitWeights::coarse_px_per_m).
  for (double px_per_m : {100.0, 200.0, 300.0, 500.0}) {
    for (uint32_t seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
      const BodyParams truth = walking_pose(seed);
      std::mt19937 rng(300 + seed);
      const FitInput in = detections_of(fitter, truth, {px_per_m, 320, 240}, rng, 2.0, 0.03);
      Eigen::MatrixXd joints = fitter.points_3d(truth).topRows(25);
      joints = joints.rowwise() - joints.row(8).eval();
      FitOptions o;
      o.time_budget_s = 100;  // iteration budget only, so timing cannot change which start is kept
      const FitResult fit = fitter.fit(in, o);
      Eigen::MatrixXd fitted = fitter.points_3d(fit.params).topRows(25);
      fitted = fitted.rowwise() - fitted.row(8).eval();
      const Eigen::VectorXd error = (fitted - joints).rowwise().norm();
      std::cout << px_per_m << " px/m seed " << seed << ": BODY_25 error (root-relative) mean " << error.mean() * 1000 << " mm, worst "
                << error.maxCoeff() * 1000 << " mm, data cost " << fit.data_cost << ", " << fit.ms << " ms\n";
      // (From the mean pose alone, before the arms-down start, seeds 5 and 8 ended with a leg folded
      // up at 100 and 200 px/m, 1.2-1.3 m off.)
      EXPECT_LT(error.maxCoeff(), 0.1) << px_per_m << " px/m, seed " << seed << ": no limb the wrong way round";
      EXPECT_LT(error.mean(), 0.03) << px_per_m << " px/m, seed " << seed;
    }
  }
}

TEST(BodyFitter, IsDeterministic) {
  BodyFitter fitter(default_model());
  const BodyParams truth = known_pose(9);
  const auto points = fitter.project(truth, {300, 250, 250});
  FitInput in;
  in.keypoints.resize(kOpenPoseKeypoints);
  for (int k = 0; k < points.rows(); ++k)
    in.keypoints[BodyFitter::keypoint_index(k)] = {float(points(k, 0)), float(points(k, 1)), 1.f};
  FitOptions o;
  o.time_budget_s = 100;  // iteration budget only, so timing cannot change the result
  const FitResult a = fitter.fit(in, o), b = fitter.fit(in, o);
  EXPECT_EQ(a.params.body_pose, b.params.body_pose);
  EXPECT_EQ(a.camera, b.camera);
}

}  // namespace
}  // namespace vkm::host::fit
