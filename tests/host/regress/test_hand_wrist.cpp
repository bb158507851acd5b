// The hand module's outputs un-mirrored as the reference does, and its wrist
// in the image (the wrist network's target without detected keypoints) equal
// to the long way round: the reference hand module's own SMPL-X call (its
// mirrored-space body pose, fingers and betas) through the full CPU forward
// pass (equal to the smplx package), the wrist relative to the right index1
// joint, and the hand camera conversions that reproduce FrankMocap
// (test_weak_perspective.cpp). The data are the reference hand module's
// outputs on three crops, left and right.
#include <gtest/gtest.h>

#include "host/regress/hand_wrist.hpp"
#include "host/regress/regression.hpp"
#include "host/regress/weak_perspective.hpp"
#include "smplx/forward.hpp"
#include "tests/frankmocap_golden.hpp"
#include "tests/golden.hpp"

namespace vkm::host::regress {
namespace {

// The reference hand module's SMPL-X call for hand c, in the network's
// (mirrored) space: its body pose, fingers and betas, and the raw camera.
Eigen::Vector2d wrist_the_long_way(const smplx::Model& model, formats::NpzFile& g, std::size_t c, bool left,
                                   const HandEstimate& h) {
  smplx::Params<double> p = smplx::Params<double>::zeros(1, model.num_betas(), model.num_expression(), 45);
  p.body_pose.row(0) = test::golden_row<63>(g.at("smplx_body_pose"), c).cast<double>().transpose();
  p.right_hand_pose.row(0) = test::golden_row<45>(g.at("smplx_right_hand_pose"), c).cast<double>().transpose();
  p.betas.leftCols(10) = test::golden_row<10>(g.at("smplx_betas"), c).cast<double>().transpose();
  smplx::ForwardOptions o;
  o.use_pca = false;
  const smplx::Output<double> out = smplx::forward(model, p, o);
  const Eigen::RowVector3d shifted = out.joints[0].row(smplx::kRightWrist) - out.joints[0].row(smplx::kRightHandFirst);
  Points pts(1, 3);
  pts.row(0) = shifted.cast<float>();
  Points crop = camera_to_crop(pts, test::golden_row<3>(g.at("net_output_61"), c), CameraModel::hand);
  if (left) crop(0, 0) = -crop(0, 0);  // the crop was mirrored about its centre
  const Points image = crop_to_image(crop, h.crop_scale_ratio, h.crop_top_left);
  return Eigen::Vector2d(image(0, 0), image(0, 1));
}

TEST(HandWrist, ClosedFormEqualsTheHandModulesForwardPassAndCamera) {
  const smplx::Model model = smplx::load_model((test::golden_dir() / "smplx" / "SMPLX_NEUTRAL.npz").string());
  formats::NpzFile g = test::frankmocap_golden("regress_hand_crops.npz");
  formats::NpzFile crops = test::frankmocap_golden("crop_hand.npz");
  const std::size_t n = g.at("pred_camera").shape[0];
  ASSERT_GE(n, 2u);
  int lefts = 0;
  for (std::size_t c = 0; c < n; ++c) {
    const bool left = crops.at("is_left").values[c] != 0;
    lefts += left;
    // The network's 61 outputs, un-mirrored as the reference does.
    models::RowMatrixF out61(1, 61);
    out61.row(0) = test::golden_row<61>(g.at("net_output_61"), c).transpose();
    HandEstimate h = hand_estimate_from_output(out61, 0, left);
    EXPECT_LE((h.camera - test::golden_row<3>(g.at("pred_camera"), c)).norm(), 1e-6f) << c;
    EXPECT_LE((h.global_orient - test::golden_row<3>(g.at("pred_hand_pose"), c)).norm(), 1e-6f) << c;
    EXPECT_LE((h.fingers - test::golden_row<45>(g.at("pred_hand_pose"), c, 3)).norm(), 1e-5f) << c;
    EXPECT_LE((h.betas - test::golden_row<10>(g.at("pred_hand_betas"), c)).norm(), 1e-6f) << c;
    h.crop_scale_ratio = g.at("bbox_scale_ratio").values[c];
    h.crop_top_left = Eigen::Vector2d(g.at("bbox_top_left").values[2 * c], g.at("bbox_top_left").values[2 * c + 1]);
    const Eigen::Vector2d got = hand_wrist_in_image(model, h, left);
    const Eigen::Vector2d want = wrist_the_long_way(model, g, c, left, h);
    EXPECT_LE((got - want).norm(), 1e-3 * (1 + want.norm())) << "hand " << c << (left ? " (left)" : " (right)");
    // And it moves with the camera: another translation moves the wrist by 112 s dt / ratio.
    HandEstimate moved = h;
    moved.camera[1] += 0.1f;
    const double dx = (hand_wrist_in_image(model, moved, left) - got).x();
    EXPECT_NEAR(dx, 112.0 * h.camera[0] * 0.1 / h.crop_scale_ratio, 1e-3 * (1 + std::abs(dx)));
  }
  EXPECT_GE(lefts, 1);
  EXPECT_LT(lefts, int(n));
}

}  // namespace
}  // namespace vkm::host::regress
