// FrankMocap's regressors on Vulkan against PyTorch (torchvision's ResNet-50
// and the heads' math) on full random checkpoints made at test time by
// tests/fixtures/make_regressor_reference.py.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include "models/checkpoint.hpp"
#include "models/heads.hpp"
#include "models/regressors.hpp"
#include "models/rotations.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::models {
namespace {

std::string fixture(const std::string& name) {
  const char* dir = std::getenv("VKMOCAP_FIXTURES");
  return std::string(dir ? dir : "fixtures") + "/" + name;
}

RowMatrixF as_rows(const io::NpyArray& a) {
  const std::size_t rows = a.dim(0), cols = a.size() / rows;
  RowMatrixF m(rows, cols);
  for (std::size_t i = 0; i < a.size(); ++i) m.data()[i] = float(a.values[i]);
  return m;
}

std::vector<float> as_floats(const io::NpyArray& a) { return std::vector<float>(a.values.begin(), a.values.end()); }

double relative_error(const RowMatrixF& got, const RowMatrixF& want) {
  EXPECT_EQ(got.rows(), want.rows());
  EXPECT_EQ(got.cols(), want.cols());
  if (got.rows() != want.rows() || got.cols() != want.cols()) return 1e9;
  return double((got - want).cwiseAbs().maxCoeff()) / std::max(1e-12, double(want.cwiseAbs().maxCoeff()));
}

class RegressorTest : public test::VulkanTest {
 protected:
  static const io::NpzFile& reference() {
    static io::NpzFile ref = io::read_npz(fixture("regressor_reference.npz"));
    return ref;
  }
};

TEST_F(RegressorTest, BodyModuleMatchesPyTorch) {
  BodyRegressor body(ctx(), io::load_checkpoint(fixture("body_full_random.pt")));
  const io::NpyArray& x = reference().at("body_input");
  BodyOutput out = body.run(as_floats(x), uint32_t(x.dim(0)));
  EXPECT_LT(relative_error(out.feature_2048, as_rows(reference().at("body_feature"))), 1e-4) << "ResNet-50 features";
  EXPECT_LT(relative_error(out.pose6d, as_rows(reference().at("body_pose6d"))), 1e-4);
  EXPECT_LT(relative_error(out.betas, as_rows(reference().at("body_betas"))), 1e-4);
  EXPECT_LT(relative_error(out.camera, as_rows(reference().at("body_camera"))), 1e-4);
  // The rotation kernels agree with the CPU conversions of the same 6-D values.
  for (Eigen::Index b = 0; b < out.pose6d.rows(); ++b)
    for (int j = 0; j < 24; ++j) {
      Eigen::Matrix3f R = rotations::rot6d_to_matrix(out.pose6d.row(b).data() + 6 * j);
      for (int k = 0; k < 9; ++k) ASSERT_NEAR(out.rotmat[(b * 24 + j) * 9 + k], R(k / 3, k % 3), 1e-5);
      Eigen::Vector3f aa = rotations::matrix_to_axis_angle(R);
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(out.axis_angle_72(b, 3 * j + k), aa[k], 2e-4);
    }
  // A second run (same batch, recorded sequence reused) gives the same result.
  BodyOutput again = body.run(as_floats(x), uint32_t(x.dim(0)));
  EXPECT_EQ(again.pose6d, out.pose6d);
}

TEST_F(RegressorTest, HandModuleMatchesPyTorch) {
  std::vector<float> mean = read_hand_mean_pose(fixture("mean_mano_params.pkl"));  // a real numpy pickle
  HandRegressor hand(ctx(), io::load_checkpoint(fixture("hand_full_random.pth")), mean);  // legacy format
  const io::NpyArray& x = reference().at("hand_input");
  HandOutput out = hand.run(as_floats(x), uint32_t(x.dim(0)));
  EXPECT_LT(relative_error(out.feature_2048, as_rows(reference().at("hand_feature"))), 1e-4) << "ResNet-50 features";
  EXPECT_LT(relative_error(out.output_61, as_rows(reference().at("hand_output_61"))), 1e-4);
}

}  // namespace
}  // namespace vkm::models

namespace vkm::models {
namespace {

TEST(RegressCli, WritesTheModulesOutputs) {
  const io::NpzFile ref = io::read_npz(fixture("regressor_reference.npz"));
  const std::string out = (std::filesystem::temp_directory_path() / "vkmocap_regress.npz").string();
  std::string body = std::string(VKMOCAP_BINARY) + " regress --module body --checkpoint " +
                     fixture("body_full_random.pt") + " --input " + fixture("body_input.npy") + " --out " + out +
                     " > /dev/null";
  ASSERT_EQ(std::system(body.c_str()), 0) << body;
  io::NpzFile got = io::read_npz(out);
  EXPECT_EQ(got.at("pred_rotmat").shape, (std::vector<std::size_t>{2, 24, 3, 3}));
  EXPECT_EQ(got.at("smplx_body_pose").shape, (std::vector<std::size_t>{2, 63}));
  EXPECT_LT(relative_error(as_rows(got.at("pred_betas")), as_rows(ref.at("body_betas"))), 1e-4);
  EXPECT_LT(relative_error(as_rows(got.at("pred_camera")), as_rows(ref.at("body_camera"))), 1e-4);
  std::string hand = std::string(VKMOCAP_BINARY) + " regress --module hand --checkpoint " +
                     fixture("hand_full_random.pth") + " --input " + fixture("hand_input.npy") + " --hand-mean " +
                     fixture("mean_mano_params.pkl") + " --out " + out + " > /dev/null";
  ASSERT_EQ(std::system(hand.c_str()), 0) << hand;
  got = io::read_npz(out);
  EXPECT_LT(relative_error(as_rows(got.at("output_61")), as_rows(ref.at("hand_output_61"))), 1e-4);
  // A bad input is a clear error (exit 1), not a crash.
  std::string bad = std::string(VKMOCAP_BINARY) + " regress --module body --checkpoint " + fixture("body_input.npy") +
                    " --input " + fixture("body_input.npy") + " --out " + out + " 2> /dev/null";
  int status = std::system(bad.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
}

}  // namespace
}  // namespace vkm::models
