// Copy-paste integration reproduces the reference (../shared/golden/frankmocap/copy_paste.npz).
#include <gtest/gtest.h>

#include "host/integrate/copy_paste.hpp"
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

}  // namespace
}  // namespace vkm::host::integrate
