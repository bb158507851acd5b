// Copy-paste integration reproduces the reference (../shared/golden/frankmocap/copy_paste.npz);
// the optimiser's warm starts weigh their temporal term by warm_pose.
#include <gtest/gtest.h>

#include "host/integrate/copy_paste.hpp"
#include "host/integrate/optimize_integrator.hpp"
#include "tests/frankmocap_golden.hpp"

namespace vkm::host::integrate {
namespace {

TEST(CopyPaste, ReproducesTheReference) {
  formats::NpzFile g = test::frankmocap_golden("copy_paste.npz");
  const std::size_t cases = g.at("body_betas").dim(0);
  ASSERT_EQ(cases, 7u);
  for (std::size_t c = 0; c < cases; ++c) {
    Estimates in;
    for (int j = 0; j < 24; ++j) {
      Eigen::Matrix<float, 9, 1> r = test::golden_row<9>(g.at("body_rotmat"), c, 9 * j);
      in.body.rotmat[j] = Eigen::Map<Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(r.data());
    }
    in.body.betas = test::golden_row<10>(g.at("body_betas"), c);
    if (g.at("has_right_hand").values[c])
      in.right = HandEstimate{test::golden_row<3>(g.at("right_hand_pose48"), c), test::golden_row<45>(g.at("right_hand_pose48"), c, 3)};
    if (g.at("has_left_hand").values[c])
      in.left = HandEstimate{test::golden_row<3>(g.at("left_hand_pose48"), c), test::golden_row<45>(g.at("left_hand_pose48"), c, 3)};
    BodyParams r = copy_paste(in);
    EXPECT_LT((r.body_pose_72 - test::golden_row<72>(g.at("pred_body_pose"), c)).cwiseAbs().maxCoeff(), 1e-5) << "case " << c;
    EXPECT_LT((r.global_orient - test::golden_row<3>(g.at("smplx_global_orient"), c)).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LT((r.body_pose - test::golden_row<63>(g.at("smplx_body_pose"), c)).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LT((r.right_hand_pose - test::golden_row<45>(g.at("smplx_right_hand_pose"), c)).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LT((r.left_hand_pose - test::golden_row<45>(g.at("smplx_left_hand_pose"), c)).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LT((r.betas - test::golden_row<10>(g.at("smplx_betas"), c)).cwiseAbs().maxCoeff(), 1e-6);
    Eigen::Matrix<float, 9, 1> rw = test::golden_row<9>(g.at("right_wrist_local_rotmat"), c), lw = test::golden_row<9>(g.at("left_wrist_local_rotmat"), c);
    EXPECT_LT((Eigen::Map<Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(rw.data()) - r.right_wrist_local).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LT((Eigen::Map<Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(lw.data()) - r.left_wrist_local).cwiseAbs().maxCoeff(), 1e-5);
  }
}

// A tracked person seen in two frames, the right elbow bent in the second:
// the second frame's fit starts from the first's, and warm_pose (not pose)
// says how hard it holds on to that pose.
TEST(OptimizeIntegrator, WarmStartsHoldThePreviousPoseByWarmPose) {
  const smplx::Model model = smplx::load_model(std::string(VKMOCAP_SOURCE_DIR) + "/data/smplx_default.npz");
  const fit::BodyFitter projector(model);
  const Eigen::Vector3d camera(400, 320, 240);
  BodyParams standing{};
  standing.global_orient = Eigen::Vector3f(float(M_PI), 0, 0);  // upright in the image (y down)
  standing.body_pose.setZero(), standing.left_hand_pose.setZero(), standing.right_hand_pose.setZero();
  standing.betas.setZero(), standing.jaw_pose.setZero(), standing.expression.setZero();
  BodyParams bent = standing;
  bent.body_pose.segment<3>((19 - 1) * 3) = Eigen::Vector3f(0, 1.2f, 0);  // right elbow
  auto person = [&](const BodyParams& pose) {
    PersonResult r;
    r.detection.track_id = 0;
    r.body_crop.scale_ratio = 1;
    const auto points = projector.project(pose, camera);
    r.detection.keypoints.assign(kOpenPoseKeypoints, Keypoint{});
    for (int k = 0; k < 25; ++k)  // the body alone
      r.detection.keypoints[std::size_t(fit::BodyFitter::keypoint_index(k))] = {float(points(k, 0)), float(points(k, 1)), 0.9f};
    return r;
  };
  const auto right_elbow = [](const BodyParams& p) { return p.body_pose.segment<3>((19 - 1) * 3); };
  auto fit_both = [&](double warm_pose, BodyParams& first) {
    fit::FitOptions options;
    options.weights.warm_pose = warm_pose;
    options.time_budget_s = 1e6;  // never cut short by the clock: the two first frames fit alike
    OptimizeIntegrator integrator(model, options);
    StageTimer timer;
    std::vector<PersonResult> frame = {person(standing)};
    integrator.integrate(frame, timer);
    first = frame[0].params;
    frame = {person(bent)};
    integrator.integrate(frame, timer);
    return frame[0].params;
  };
  BodyParams first_loose, first_stiff;
  const BodyParams loose = fit_both(3, first_loose), stiff = fit_both(1e5, first_stiff);
  EXPECT_EQ(first_loose.body_pose, first_stiff.body_pose) << "the first frame is a cold start: warm_pose plays no part";
  EXPECT_LT((right_elbow(stiff) - right_elbow(first_stiff)).norm(), 0.05) << "held at the previous frame's pose";
  EXPECT_GT((right_elbow(loose) - right_elbow(first_loose)).norm(), 0.5) << "free to follow the keypoints";
}

}  // namespace
}  // namespace vkm::host::integrate
