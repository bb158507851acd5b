// The CPU reference forward pass reproduces every golden case of the
// reference implementation, in double (1e-7 m) and float (1e-5 m).
#include <gtest/gtest.h>

#include "models/formats/npz.hpp"
#include "smplx/forward.hpp"
#include "smplx/params_file.hpp"
#include "tests/golden.hpp"
#include <sys/wait.h>

namespace vkm::smplx {
namespace {

const Model& golden_model() {
  static Model model = load_model((test::golden_dir() / "smplx" / "SMPLX_NEUTRAL.npz").string());
  return model;
}

std::vector<std::string> case_names() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(test::golden_dir() / "smplx"))
    if (e.path().filename().string().rfind("case", 0) == 0) names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

template <class S>
double max_abs_difference(const std::vector<RowMatrix<S>>& got, const formats::NpyArray& expected) {
  double worst = 0;
  std::size_t i = 0;
  for (const auto& m : got)
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) worst = std::max(worst, std::abs(double(m(r, c)) - expected.values.at(i++)));
  EXPECT_EQ(i, expected.values.size());
  return worst;
}

class GoldenCase : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenCase, DoubleMatchesReference) {
  std::string path = (test::golden_dir() / "smplx" / (GetParam() + ".npz")).string();
  formats::NpzFile file = formats::read_npz(path);
  CaseFile c = case_from_npz(file, path);
  Output<double> out = forward(golden_model(), c.params, c.options);
  EXPECT_LT(max_abs_difference(out.vertices, file.at("vertices")), 1e-7);
  EXPECT_LT(max_abs_difference(out.joints, file.at("joints")), 1e-7);
  EXPECT_LT(max_abs_difference(out.v_shaped, file.at("v_shaped")), 1e-7);
  std::vector<RowMatrix<double>> pose = {out.full_pose};
  EXPECT_LT(max_abs_difference(pose, file.at("full_pose")), 1e-9);
}

TEST_P(GoldenCase, FloatMatchesReference) {
  static ModelData<float> model = golden_model().cast<float>();
  std::string path = (test::golden_dir() / "smplx" / (GetParam() + ".npz")).string();
  formats::NpzFile file = formats::read_npz(path);
  CaseFile c = case_from_npz(file, path);
  Params<float> p = c.params.cast<float>();
  Output<float> out = forward(model, p, c.options);
  EXPECT_LT(max_abs_difference(out.vertices, file.at("vertices")), 1e-5);
  EXPECT_LT(max_abs_difference(out.joints, file.at("joints")), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Golden, GoldenCase, ::testing::ValuesIn(case_names()));

TEST(SmplxCpu, ContourRowFollowsTheNeckYaw) {
  std::vector<Eigen::Matrix3d> R(kJoints, Eigen::Matrix3d::Identity());
  EXPECT_EQ(contour_row(R), 0);
  auto yaw = [](double deg) { return rodrigues<double>(Eigen::Vector3d(0, deg * M_PI / 180, 0)); };
  R[0] = yaw(-60);  // atan2(M[2,0], ...) of a -60 deg yaw is +60 -> clamped to 39
  EXPECT_EQ(contour_row(R), 39);
  R[0] = yaw(20);
  EXPECT_EQ(contour_row(R), 39 + 20);
  R[0] = yaw(70);
  EXPECT_EQ(contour_row(R), 78);
}

TEST(SmplxCpu, OpenPoseMapSizes) {
  EXPECT_EQ(openpose_joint_map(false).size(), 118u);
  EXPECT_EQ(openpose_joint_map(true).size(), 135u);
  EXPECT_EQ(openpose_joint_map(false)[0], 55);  // nose vertex
  EXPECT_EQ(openpose_joint_map(false)[4], kRightWrist);
}

}  // namespace
}  // namespace vkm::smplx

// ---- The Vulkan forward pass against the same golden cases ----
#include "smplx/vulkan_forward.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::smplx {
namespace {

class VulkanGoldenCase : public test::VulkanTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(VulkanGoldenCase, MatchesReference) {
  static ModelData<float> model = golden_model().cast<float>();
  std::string path = (test::golden_dir() / "smplx" / (GetParam() + ".npz")).string();
  formats::NpzFile file = formats::read_npz(path);
  CaseFile c = case_from_npz(file, path);
  VulkanForward vulkan(ctx(), model, c.options);
  Output<float> out = vulkan.forward(c.params.cast<float>());
  EXPECT_LT(max_abs_difference(out.vertices, file.at("vertices")), 1e-5);
  EXPECT_LT(max_abs_difference(out.joints, file.at("joints")), 1e-5);
  // A second call with the same batch reuses the recorded sequence.
  Output<float> again = vulkan.forward(c.params.cast<float>());
  EXPECT_LT(max_abs_difference(again.joints, file.at("joints")), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Golden, VulkanGoldenCase, ::testing::ValuesIn(case_names()));

}  // namespace
}  // namespace vkm::smplx

// ---- `vkmocap smplx eval` writes what the golden case holds ----
namespace vkm::smplx {
namespace {

TEST(SmplxCli, EvalWritesVerticesAndJoints) {
  for (std::string backend : {"cpu", "vulkan"}) {
    std::string case_path = (test::golden_dir() / "smplx" / "case06_full45_mean_contour_b3_neckyaw.npz").string();
    std::string out = (std::filesystem::temp_directory_path() / ("vkmocap_cli_eval_" + backend + ".npz")).string();
    std::string cmd = std::string(VKMOCAP_BINARY) + " smplx eval --model " +
                      (test::golden_dir() / "smplx" / "SMPLX_NEUTRAL.npz").string() + " --params " + case_path +
                      " --out " + out + " --backend " + backend + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    formats::NpzFile got = formats::read_npz(out), expected = formats::read_npz(case_path);
    ASSERT_EQ(got.at("vertices").shape, expected.at("vertices").shape);
    ASSERT_EQ(got.at("joints").shape, expected.at("joints").shape);
    double worst = 0;
    for (std::size_t i = 0; i < got.at("joints").values.size(); ++i)
      worst = std::max(worst, std::abs(got.at("joints").values[i] - expected.at("joints").values[i]));
    EXPECT_LT(worst, backend == "cpu" ? 1e-7 : 1e-5) << backend;
  }
}

TEST(SmplxCli, BadModelFileIsAnErrorNotACrash) {
  std::string cmd = std::string(VKMOCAP_BINARY) + " smplx eval --model /etc/hostname --out /tmp/x.npz 2>/dev/null";
  int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
}

}  // namespace
}  // namespace vkm::smplx
