// The wrist integration network's pieces: the arm's conventions (with_arm
// keeps the hand's global rotation, mirroring is an involution), the arm-only
// optimisation reaching its targets, mirrored bodies giving mirrored results,
// and the trained default weights (setup's data/wrist_default.npz) on arms
// they never saw: new sampled arms, left arms, and targets up to half an arm
// length away.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "host/integrate/copy_paste.hpp"
#include "host/integrate/wrist_integrator.hpp"
#include "host/integrate/wrist_training.hpp"
#include "host/regress/hand_wrist.hpp"
#include "host/regress/weak_perspective.hpp"
#include "models/rotations.hpp"
#include "smplx/default_model.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::host::integrate {
namespace {

const smplx::Model& model() {
  static const smplx::Model m = smplx::make_default_model();
  return m;
}

BodyParams mirrored(const BodyParams& b) {
  // Reflect in the sagittal plane: each rotation's axis-angle (x, y, z) -> (x, -y, -z), left and right swapped.
  BodyParams m = b;
  m.global_orient = mirror_axis_angle(b.global_orient);
  static const int pairs[][2] = {{1, 2}, {4, 5}, {7, 8}, {10, 11}, {13, 14}, {16, 17}, {18, 19}, {20, 21}};
  for (int j = 1; j <= 21; ++j) m.body_pose.segment<3>(3 * (j - 1)) = mirror_axis_angle(b.body_pose.segment<3>(3 * (j - 1)));
  for (const auto& p : pairs) {
    const Eigen::Vector3f a = m.body_pose.segment<3>(3 * (p[0] - 1));
    m.body_pose.segment<3>(3 * (p[0] - 1)) = m.body_pose.segment<3>(3 * (p[1] - 1));
    m.body_pose.segment<3>(3 * (p[1] - 1)) = a;
  }
  m.body_pose_72.segment<63>(3) = m.body_pose;
  m.body_pose_72.head<3>() = m.global_orient;
  return m;
}

TEST(WristArm, WithArmKeepsTheHandsGlobalRotationAndChangesNothingElse) {
  std::mt19937 rng(4);
  const BodyParams b = sample_body(rng);
  for (smplx::Side side : {smplx::Side::right, smplx::Side::left}) {
    const Eigen::Matrix3f hand = hand_global(b, side);
    ArmPose arm = arm_of(b, side);
    arm.shoulder_global += Eigen::Vector3f(0.2f, -0.1f, 0.3f);
    arm.elbow_local += Eigen::Vector3f(0.f, 0.4f, 0.f);
    const BodyParams moved = with_arm(b, side, arm, hand);
    EXPECT_LT((hand_global(moved, side) - hand).cwiseAbs().maxCoeff(), 1e-5f);
    EXPECT_LT((arm_of(moved, side).shoulder_global - arm.shoulder_global).norm(), 1e-5f);
    const ArmJoints j = arm_joints(side);
    for (int k = 1; k <= 21; ++k) {
      if (k != j.shoulder && k != j.elbow && k != j.wrist) {
        EXPECT_EQ(moved.body_pose.segment<3>(3 * (k - 1)), b.body_pose.segment<3>(3 * (k - 1))) << k;
      }
    }
    EXPECT_EQ(mirror(mirror(arm)).shoulder_global, arm.shoulder_global);
  }
}

TEST(WristArm, TheArmOnlyOptimisationFollowsTheShiftedHand) {
  const fit::ArmFitter arms(model());
  std::mt19937 rng(5);
  int close = 0;
  for (int k = 0; k < 20; ++k) {
    const BodyParams b = sample_body(rng);
    const fit::Camera camera(100, 112, 112);
    const double reach = camera[0] * arms.arm_length(b, smplx::Side::right);
    const Eigen::Vector2d shift = 0.3 * reach * Eigen::Vector2d(std::cos(k), std::sin(k));
    const BodyParams fitted = arms.fit(b, camera, smplx::Side::right, shift);
    const double before = shift.norm();
    const double after = (arms.wrist(fitted, camera, smplx::Side::right) - arms.wrist(b, camera, smplx::Side::right) - shift).norm();
    EXPECT_LT(after, before);
    close += after < 0.25 * before;
    // Only the right shoulder and elbow move.
    for (int j = 1; j <= 21; ++j) {
      if (j != smplx::kRightShoulder && j != smplx::kRightElbow) {
        EXPECT_EQ(fitted.body_pose.segment<3>(3 * (j - 1)), b.body_pose.segment<3>(3 * (j - 1)));
      }
    }
  }
  EXPECT_GE(close, 15);
}

// The training target is the change of the arm in the network's view; two
// arms on either side of half a turn from the view's reference (where the
// axis-angle wraps) must give a small change, not one of nearly a whole turn.
TEST(WristArm, TheChangeAcrossHalfATurnIsSmall) {
  const ArmView view{smplx::Side::right, false};
  const Eigen::Vector3f axis = Eigen::Vector3f(0.38f, -0.05f, 0.92f).normalized();
  const ArmPose rest;
  const Eigen::Vector3f rest_view = encode_arm(rest, {0, 0}, view).head<3>();
  WristOutput to_a = WristOutput::Zero();
  to_a.head<3>() = 3.05f * axis - rest_view;
  const ArmPose a = decode_arm(rest, to_a, view);
  ASSERT_LT((encode_arm(a, {0, 0}, view).head<3>() - 3.05f * axis).norm(), 1e-4f);
  WristOutput step = WristOutput::Zero();
  step.head<3>() = 0.15f * axis;
  step[4] = 0.1f;  // the elbow's bend
  const ArmPose b = decode_arm(a, step, view);  // at 3.2 rad: its axis-angle wraps to the opposite axis
  EXPECT_GT((encode_arm(b, {0, 0}, view).head<3>() - 3.05f * axis).norm(), 5.f);
  const WristOutput change = arm_change(a, b, view);
  EXPECT_LT((change - step).norm(), 1e-4f);
  const ArmPose back = decode_arm(a, change, view);
  const Eigen::Matrix3f want = models::axis_angle_to_matrix(b.shoulder_global);
  EXPECT_LT((models::axis_angle_to_matrix(back.shoulder_global) - want).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_LT((back.elbow_local - b.elbow_local).norm(), 1e-5f);
}

class WristNetworkTest : public test::VulkanTest {};

TEST_F(WristNetworkTest, AMirroredBodyGivesTheMirroredResult) {
  WristNetwork net(ctx(), model(), models::MlpWeights::initial(kWristNetworkSizes, 2));
  std::mt19937 rng(6);
  const BodyParams b = sample_body(rng), m = mirrored(b);
  const fit::Camera camera(100, 112, 112), mirrored_camera(100, 224 - 112, 112);  // image x -> 224 - x
  const Eigen::Vector2d target(150, 90);
  const std::vector<BodyParams> out =
      net.apply({{b, camera, smplx::Side::right, target}, {m, mirrored_camera, smplx::Side::left, {224 - 150, 90}}});
  const ArmPose right = arm_of(out[0], smplx::Side::right), left = arm_of(out[1], smplx::Side::left);
  // Equal to float rounding (a wrong mirror is off by tenths of a radian and tens of pixels).
  EXPECT_LT((mirror(right).shoulder_global - left.shoulder_global).norm(), 1e-3f);
  EXPECT_LT((mirror(right).elbow_local - left.elbow_local).norm(), 1e-3f);
  // The mirrored body's wrist lands at the mirrored place.
  const Eigen::Vector2d wr = net.arms().wrist(out[0], camera, smplx::Side::right);
  const Eigen::Vector2d wl = net.arms().wrist(out[1], mirrored_camera, smplx::Side::left);
  EXPECT_NEAR(wr.x(), 224 - wl.x(), 0.02);
  EXPECT_NEAR(wr.y(), wl.y(), 0.02);
  EXPECT_GT((wr - net.arms().wrist(b, camera, smplx::Side::right)).norm(), 1.0);  // the arm did move
}

TEST_F(WristNetworkTest, TheDefaultWeightsMoveUnseenArmsToAThirdOfTheDistance) {
  const std::string weights = VKMOCAP_SOURCE_DIR "/data/wrist_default.npz";
  if (!std::filesystem::exists(weights)) GTEST_SKIP() << "no " << weights << " (scripts/setup.sh trains it)";
  const smplx::Model m = smplx::load_model(VKMOCAP_SOURCE_DIR "/data/smplx_default.npz");
  WristNetwork net(ctx(), m, weights);
  // Arms the training never saw: another seed, right arms and, mirrored, left arms of the same bodies.
  WristDataOptions data;
  data.samples = 0;
  data.seed = 987654;
  std::mt19937 rng(data.seed);
  for (int k = 0; k < 150; ++k) data.poses.push_back(sample_body(rng));
  for (BodyParams& b : data.poses) b = mirrored(mirrored(b));
  // Left arms of mirrored bodies are the right arms' twins.
  std::vector<BodyParams> twins;
  for (const BodyParams& b : data.poses) twins.push_back(mirrored(b));
  data.poses.insert(data.poses.end(), twins.begin(), twins.end());
  const std::vector<WristSample> cases = make_wrist_samples(net.arms(), data);
  std::vector<WristSample> right, left;
  for (const WristSample& s : cases) (s.side == smplx::Side::right ? right : left).push_back(s);
  for (const auto* set : {&right, &left}) {
    const WristEvaluation e = evaluate_wrist_network(net, *set);
    std::cout << (set == &right ? "right" : "left") << " arms: copy-paste " << e.before_mean << " (median "
              << e.before_median << "), FM-WI " << e.network_mean << " (" << e.network_median << "), optimiser "
              << e.optimiser_mean << " (" << e.optimiser_median << ") arm lengths\n";
    EXPECT_LT(e.network_mean, e.before_mean / 3);
    EXPECT_LT(e.network_median, e.before_median / 3);
  }
}

// A person as the regression stage leaves it: the body module's rotations of
// a sampled body, and a right hand whose module sees it `shift` away from
// where copy-paste puts the wrist (its crop placed so that its camera says so).
PersonResult regressed_person(const smplx::Model& m, const fit::ArmFitter& arms, const BodyParams& body,
                              const Eigen::Vector2d& shift, Eigen::Vector2d& hand_module_wrist) {
  PersonResult p;
  Estimates e;
  for (int j = 0; j < 24; ++j)
    e.body.rotmat[j] = j < 22 ? models::axis_angle_to_matrix(body.body_pose_72.segment<3>(3 * j)) : Eigen::Matrix3f::Identity();
  e.body.betas.setZero();
  e.body.camera = Eigen::Vector3f(0.9f, 0.05f, -0.1f);
  p.body_camera = e.body.camera;
  p.body_crop.scale_ratio = 0.5;
  p.body_crop.top_left = cv::Point(40, 30);
  HandEstimate hand;
  hand.global_orient = models::matrix_to_axis_angle(hand_global(body, smplx::Side::right));
  hand.fingers.setZero();
  hand.camera = Eigen::Vector3f(1.1f, 0.02f, 0.03f);
  hand.crop_scale_ratio = 2.0;
  e.right = hand;
  const BodyParams pasted = copy_paste(e);
  const fit::Camera camera = regress::body_camera_in_image(e.body.camera, 0.5, Eigen::Vector2d(40, 30));
  hand_module_wrist = arms.wrist(pasted, camera, smplx::Side::right) + shift;
  e.right->crop_top_left = hand_module_wrist - regress::hand_wrist_in_image(m, *e.right, false);
  EXPECT_LT((regress::hand_wrist_in_image(m, *e.right, false) - hand_module_wrist).norm(), 1e-6);
  p.estimates = e;
  p.detection.keypoints.resize(kOpenPoseKeypoints);
  return p;
}

TEST_F(WristNetworkTest, TheIntegratorMovesEachWristToTheChosenTarget) {
  const std::string weights = VKMOCAP_SOURCE_DIR "/data/wrist_default.npz";
  if (!std::filesystem::exists(weights)) GTEST_SKIP() << "no " << weights << " (scripts/setup.sh trains it)";
  const smplx::Model m = smplx::load_model(VKMOCAP_SOURCE_DIR "/data/smplx_default.npz");
  WristNetwork net(ctx(), m, weights);
  const fit::ArmFitter& arms = net.arms();
  const fit::Camera camera = regress::body_camera_in_image(Eigen::Vector3f(0.9f, 0.05f, -0.1f), 0.5, Eigen::Vector2d(40, 30));
  auto wrist = [&](const BodyParams& b) { return arms.wrist(b, camera, smplx::Side::right); };
  std::mt19937 rng(31);
  StageTimer timer;
  double before = 0, after_hand = 0, after_detected = 0;
  const int n = 12;
  for (int k = 0; k < n; ++k) {
    const BodyParams body = sample_body(rng);
    const double reach = camera[0] * arms.arm_length(body, smplx::Side::right);
    const Eigen::Vector2d shift = 0.25 * reach * Eigen::Vector2d(std::cos(0.7 * k), std::sin(0.7 * k));
    Eigen::Vector2d hand_module;
    const PersonResult person = regressed_person(m, arms, body, shift, hand_module);
    const BodyParams pasted = copy_paste(*person.estimates);
    const Eigen::Vector2d pasted_wrist = wrist(pasted), detected = pasted_wrist - shift;  // the other way
    ASSERT_LT((pasted_wrist + shift - hand_module).norm(), 1e-3);
    PersonResult seen = person;
    seen.detection.keypoints[kRightHandFirst] = {float(detected.x()), float(detected.y()), 0.9f};
    auto integrated = [&](WristTarget target, const PersonResult& p) {
      WristIntegrator integrator(ctx(), m, weights, target);
      std::vector<PersonResult> people = {p};
      integrator.integrate(people, timer);
      return people[0].params;
    };
    // What the network does with one target: the integrator's result must be exactly that.
    auto network_to = [&](const Eigen::Vector2d& target) {
      return net.apply({{pasted, camera, smplx::Side::right, target}})[0];
    };
    const BodyParams to_hand = network_to(hand_module), to_detected = network_to(detected);
    auto same = [](const BodyParams& a, const BodyParams& b) { return (a.body_pose - b.body_pose).cwiseAbs().maxCoeff() < 1e-6f; };
    // Without a detected wrist: auto and hand-module follow the hand module, keypoints leaves copy-paste's arm.
    EXPECT_TRUE(same(integrated(WristTarget::automatic, person), to_hand)) << k;
    EXPECT_TRUE(same(integrated(WristTarget::hand_module, person), to_hand)) << k;
    EXPECT_EQ(integrated(WristTarget::keypoints, person).body_pose, pasted.body_pose) << k;
    // With one: auto and keypoints follow the detector, hand-module still the hand module.
    EXPECT_TRUE(same(integrated(WristTarget::automatic, seen), to_detected)) << k;
    EXPECT_TRUE(same(integrated(WristTarget::keypoints, seen), to_detected)) << k;
    EXPECT_TRUE(same(integrated(WristTarget::hand_module, seen), to_hand)) << k;
    before += shift.norm() / n;
    after_hand += (wrist(to_hand) - hand_module).norm() / n;
    after_detected += (wrist(to_detected) - detected).norm() / n;
  }
  // And the arms do go there: on average within half the distance (some targets are out of the arm's reach).
  std::cout << "wrist to target: copy-paste " << before << " px, FM-WI to the hand module's " << after_hand
            << " px, to the detected " << after_detected << " px\n";
  EXPECT_LT(after_hand, 0.5 * before);
  EXPECT_LT(after_detected, 0.5 * before);
}

}  // namespace
}  // namespace vkm::host::integrate
