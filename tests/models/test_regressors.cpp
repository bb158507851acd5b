// FrankMocap's regressors on Vulkan against PyTorch (torchvision's ResNet-50
// and the heads' math) on full random checkpoints made at test time by
// tests/fixtures/make_regressor_reference.py.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include "models/formats/checkpoint.hpp"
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

RowMatrixF as_rows(const formats::NpyArray& a) {
  const std::size_t rows = a.dim(0), cols = a.size() / rows;
  RowMatrixF m(rows, cols);
  for (std::size_t i = 0; i < a.size(); ++i) m.data()[i] = float(a.values[i]);
  return m;
}

std::vector<float> as_floats(const formats::NpyArray& a) { return std::vector<float>(a.values.begin(), a.values.end()); }

double relative_error(const RowMatrixF& got, const RowMatrixF& want) {
  EXPECT_EQ(got.rows(), want.rows());
  EXPECT_EQ(got.cols(), want.cols());
  if (got.rows() != want.rows() || got.cols() != want.cols()) return 1e9;
  return double((got - want).cwiseAbs().maxCoeff()) / std::max(1e-12, double(want.cwiseAbs().maxCoeff()));
}

class RegressorTest : public test::VulkanTest {
 protected:
  static const formats::NpzFile& reference() {
    static formats::NpzFile ref = formats::read_npz(fixture("regressor_reference.npz"));
    return ref;
  }
};

TEST_F(RegressorTest, BodyModuleMatchesPyTorch) {
  BodyRegressor body(ctx(), formats::load_checkpoint(fixture("body_full_random.pt")));
  const formats::NpyArray& x = reference().at("body_input");
  BodyOutput out = body.run(as_floats(x), uint32_t(x.dim(0)));
  EXPECT_LT(relative_error(out.feature_2048, as_rows(reference().at("body_feature"))), 1e-4) << "ResNet-50 features";
  EXPECT_LT(relative_error(out.pose6d, as_rows(reference().at("body_pose6d"))), 1e-4);
  EXPECT_LT(relative_error(out.betas, as_rows(reference().at("body_betas"))), 1e-4);
  EXPECT_LT(relative_error(out.camera, as_rows(reference().at("body_camera"))), 1e-4);
  // The rotation kernels agree with the CPU conversions of the same 6-D values.
  for (Eigen::Index b = 0; b < out.pose6d.rows(); ++b)
    for (int j = 0; j < 24; ++j) {
      Eigen::Matrix3f R = models::rot6d_to_matrix(out.pose6d.row(b).data() + 6 * j);
      for (int k = 0; k < 9; ++k) ASSERT_NEAR(out.rotmat[(b * 24 + j) * 9 + k], R(k / 3, k % 3), 1e-5);
      Eigen::Vector3f aa = models::matrix_to_axis_angle(R);
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(out.axis_angle_72(b, 3 * j + k), aa[k], 2e-4);
    }
  // A second run (same batch, recorded sequence reused) gives the same result.
  BodyOutput again = body.run(as_floats(x), uint32_t(x.dim(0)));
  EXPECT_EQ(again.pose6d, out.pose6d);
}

TEST_F(RegressorTest, HandModuleMatchesPyTorch) {
  std::vector<float> mean = read_hand_mean_pose(fixture("mean_mano_params.pkl"));  // a real numpy pickle
  HandRegressor hand(ctx(), formats::load_checkpoint(fixture("hand_full_random.pth")), mean);  // legacy format
  const formats::NpyArray& x = reference().at("hand_input");
  HandOutput out = hand.run(as_floats(x), uint32_t(x.dim(0)));
  EXPECT_LT(relative_error(out.feature_2048, as_rows(reference().at("hand_feature"))), 1e-4) << "ResNet-50 features";
  EXPECT_LT(relative_error(out.output_61, as_rows(reference().at("hand_output_61"))), 1e-4);
}

}  // namespace
}  // namespace vkm::models

namespace vkm::models {
namespace {

TEST(RegressCli, WritesTheModulesOutputs) {
  const formats::NpzFile ref = formats::read_npz(fixture("regressor_reference.npz"));
  const std::string out = (std::filesystem::temp_directory_path() / "vkmocap_regress.npz").string();
  std::string body = std::string(VKMOCAP_BINARY) + " regress --module body --checkpoint " +
                     fixture("body_full_random.pt") + " --input " + fixture("body_input.npy") + " --out " + out +
                     " > /dev/null";
  ASSERT_EQ(std::system(body.c_str()), 0) << body;
  formats::NpzFile got = formats::read_npz(out);
  EXPECT_EQ(got.at("pred_rotmat").shape, (std::vector<std::size_t>{2, 24, 3, 3}));
  EXPECT_EQ(got.at("smplx_body_pose").shape, (std::vector<std::size_t>{2, 63}));
  EXPECT_LT(relative_error(as_rows(got.at("pred_betas")), as_rows(ref.at("body_betas"))), 1e-4);
  EXPECT_LT(relative_error(as_rows(got.at("pred_camera")), as_rows(ref.at("body_camera"))), 1e-4);
  std::string hand = std::string(VKMOCAP_BINARY) + " regress --module hand --checkpoint " +
                     fixture("hand_full_random.pth") + " --input " + fixture("hand_input.npy") + " --hand-mean " +
                     fixture("mean_mano_params.pkl") + " --out " + out + " > /dev/null";
  ASSERT_EQ(std::system(hand.c_str()), 0) << hand;
  got = formats::read_npz(out);
  EXPECT_LT(relative_error(as_rows(got.at("output_61")), as_rows(ref.at("hand_output_61"))), 1e-4);
  // A bad input is a clear error (exit 1), not a crash.
  std::string bad = std::string(VKMOCAP_BINARY) + " regress --module body --checkpoint " + fixture("body_input.npy") +
                    " --input " + fixture("body_input.npy") + " --out " + out + " 2> /dev/null";
  int status = std::system(bad.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
}

}  // namespace
}  // namespace vkm::models

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace vkm::models {
namespace {

const char* kMessi = "/usr/share/doc/opencv-doc/examples/data/messi5.jpg";

std::string run_command(const std::string& args) {
  const std::string f = std::getenv("VKMOCAP_FIXTURES") ? std::getenv("VKMOCAP_FIXTURES") : "fixtures";
  return std::string(VKMOCAP_BINARY) + " run --smplx " VKMOCAP_SOURCE_DIR "/../shared/golden/smplx/SMPLX_NEUTRAL.npz" +
         " --body-checkpoint " + f + "/body_full_random.pt --hand-checkpoint " + f + "/hand_full_random.pth" +
         " --hand-mean " + f + "/mean_mano_params.pkl " + args;
}

TEST(RunCli, WritesEveryOutputForAPhotoWithBoxes) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / "vkmocap_run_test";
  fs::remove_all(out);
  const std::string boxes = (fs::temp_directory_path() / "vkmocap_messi_boxes.json").string();
  std::ofstream(boxes) << R"({"body_bbox_list": [[150, 80, 181, 163], [65, 61, 395, 281]],
    "hand_bbox_list": [{"right_hand": [505.0, 296.0, 43.0, 46.0]},
                       {"left_hand": [337.4, 149.6, 40.2, 33.9], "right_hand": [66.7, 84.2, 40.9, 28.3]}]})";
  const std::string cmd = run_command(std::string("--input ") + kMessi + " --boxes " + boxes + " --out " +
                                      out.string() + " --save-mesh > /dev/null");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* f : {"messi5.json", "messi5.npz", "overlay/messi5.png", "mesh/messi5_person0.obj",
                        "mesh/messi5_person0.ply", "mesh/messi5_person1.obj"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(out / "messi5.json"));
  ASSERT_EQ(j["people"].size(), 2u);
  // Larger body first, whatever the order in the file.
  EXPECT_EQ(j["people"][0]["body_box"][2].get<double>(), 395.0);
  for (const auto& p : j["people"]) {
    for (const char* key : {"global_orient", "body_pose", "left_hand_pose", "right_hand_pose", "jaw_pose", "betas",
                            "expression"})
      EXPECT_TRUE(p["smplx"].contains(key)) << key;
    EXPECT_EQ(p["smplx"]["body_pose"].size(), 63u);
    EXPECT_EQ(p["smplx"]["right_hand_pose"].size(), 45u);
    EXPECT_EQ(p["joints_2d"].size(), 118u);
    EXPECT_EQ(p["joints_3d"][0].size(), 3u);
    EXPECT_TRUE(p["camera"].contains("crop") && p["camera"].contains("image_scale"));
  }
  EXPECT_TRUE(j["people"][1]["left_hand_box"].is_null());  // the small person has only a right hand
  formats::NpzFile npz = formats::read_npz((out / "messi5.npz").string());
  EXPECT_EQ(npz.at("body_pose").shape, (std::vector<std::size_t>{2, 63}));
  EXPECT_EQ(npz.at("joints_2d").shape, (std::vector<std::size_t>{2, 118, 2}));
}

TEST(RunCli, NoPersonIsAnEmptyResultAndBadInputsAreErrors) {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / "vkmocap_run_empty";
  fs::remove_all(out);
  const std::string boxes = (fs::temp_directory_path() / "vkmocap_no_boxes.json").string();
  std::ofstream(boxes) << R"({"body_bbox_list": [], "hand_bbox_list": []})";
  std::string cmd = run_command(std::string("--input ") + kMessi + " --boxes " + boxes + " --out " + out.string() + " > /dev/null");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(out / "messi5.json"));
  EXPECT_TRUE(j["people"].empty());
  // A missing checkpoint: exit 1 and a message naming the file.
  std::string missing = std::string(VKMOCAP_BINARY) + " run --input " + kMessi + " --boxes " + boxes +
                        " --smplx " VKMOCAP_SOURCE_DIR "/../shared/golden/smplx/SMPLX_NEUTRAL.npz"
                        " --body-checkpoint /nonexistent/body.pt --hand-checkpoint /nonexistent/hand.pth"
                        " --hand-mean /nonexistent/mean.pkl --out " + out.string() + " 2>&1 | grep -q /nonexistent/body.pt";
  EXPECT_EQ(std::system(missing.c_str()), 0) << missing;
  // Without --smplx the default model is data/smplx_default.npz; absent, the message says what it is.
  std::string no_model = std::string(VKMOCAP_BINARY) + " run --input " + kMessi + " --boxes " + boxes +
                         " --smplx /nonexistent/model.npz --out " + out.string() +
                         " 2>&1 | grep -q 'SMPL-X body model'";
  EXPECT_EQ(std::system(no_model.c_str()), 0) << no_model;
  std::string unreadable = run_command("--input /nonexistent/video.avi --boxes " + boxes + " --out " + out.string() + " 2>/dev/null");
  int status = std::system(unreadable.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
}

TEST(RunCli, AVideoRunsWithProgressAndWritesAnMp4) {
  namespace fs = std::filesystem;
  const char* video = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  if (!fs::exists(video)) GTEST_SKIP() << "no vtest.avi";
  const fs::path out = fs::temp_directory_path() / "vkmocap_run_video";
  fs::remove_all(out);
  const std::string boxes = (fs::temp_directory_path() / "vkmocap_vtest_boxes.json").string();
  std::ofstream(boxes) << R"({"body_bbox_list": [[360, 140, 70, 190]], "hand_bbox_list": [{}]})";
  const std::string log = (out.string() + ".log");
  // The first 10 frames. (Random weights put a mesh far larger than the frame
  // into it, which the host rasterizer fills at about 2 s a frame here.)
  std::string cmd = run_command(std::string("--input ") + video + " --end-frame 9 --boxes " + boxes + " --out " +
                                out.string() + " --profile > /dev/null 2> " + log);
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::is_regular_file(out / "vtest.mp4"));
  EXPECT_GT(fs::file_size(out / "vtest.mp4"), 1000u);
  for (const char* f : {"vtest_000000.json", "vtest_000009.json", "overlay/vtest_000005.png"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  std::ifstream in(log);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("10/10"), std::string::npos) << text;        // progress bar
  EXPECT_NE(text.find("frames/s"), std::string::npos);
  EXPECT_NE(text.find("mean over 10 frame(s)"), std::string::npos);  // --profile
  EXPECT_FALSE(fs::exists(out / "vtest_000010.json"));            // --end-frame is inclusive
}

}  // namespace
}  // namespace vkm::models

namespace vkm::models {
namespace {

TEST(RunCli, FastModeTakesHandBoxesFromTheBodyEstimate) {
  namespace fs = std::filesystem;
  const std::string f = std::getenv("VKMOCAP_FIXTURES") ? std::getenv("VKMOCAP_FIXTURES") : "fixtures";
  const fs::path out = fs::temp_directory_path() / "vkmocap_run_fast";
  fs::remove_all(out);
  const std::string boxes = (fs::temp_directory_path() / "vkmocap_body_only.json").string();
  std::ofstream(boxes) << R"({"body_bbox_list": [[150, 20, 200, 300]], "hand_bbox_list": [{}]})";
  // A head that returns an upright rest pose: the T-pose's hands are left and right of the box's centre.
  const std::string cmd = std::string(VKMOCAP_BINARY) + " run --fast --smplx " VKMOCAP_SOURCE_DIR
                          "/../shared/golden/smplx/SMPLX_NEUTRAL.npz --body-checkpoint " + f +
                          "/body_rest_pose.pt --hand-checkpoint " + f + "/hand_full_random.pth --hand-mean " + f +
                          "/mean_mano_params.pkl --input " + kMessi + " --boxes " + boxes + " --out " + out.string() +
                          " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(out / "messi5.json"));
  ASSERT_EQ(j["people"].size(), 1u);
  const auto& p = j["people"][0];
  ASSERT_FALSE(p["left_hand_box"].is_null());
  ASSERT_FALSE(p["right_hand_box"].is_null());
  const double centre = 150 + 100;
  EXPECT_GT(p["left_hand_box"][0].get<double>(), centre);   // the body's left is the image's right
  EXPECT_LT(p["right_hand_box"][0].get<double>(), centre);
  // The hands were regressed: their finger poses are not the zeros of a missing hand.
  double sum = 0;
  for (const auto& v : p["smplx"]["left_hand_pose"]) sum += std::abs(v.get<double>());
  EXPECT_GT(sum, 0.0);
}

// FM-OPT: the regressed body (a head that returns the rest pose, random hands)
// fitted to keypoints from the built-in detector. The fitted joints must land
// on the keypoints, far closer than copy-paste's.
TEST(RunCli, OptimizeFitsTheRegressedBodyToTheKeypoints) {
  namespace fs = std::filesystem;
  const std::string f = std::getenv("VKMOCAP_FIXTURES") ? std::getenv("VKMOCAP_FIXTURES") : "fixtures";
  const fs::path keypoints = fs::temp_directory_path() / "vkmocap_opt_keypoints";
  fs::remove_all(keypoints);
  const std::string detect = std::string(VKMOCAP_BINARY) + " detect --models " VKMOCAP_SOURCE_DIR "/data/mediapipe --input " +
                             kMessi + " --no-overlay --out " + keypoints.string() + " > /dev/null 2> " +
                             (keypoints.string() + ".log");
  ASSERT_EQ(std::system(detect.c_str()), 0) << detect;
  std::stringstream log;
  log << std::ifstream(keypoints.string() + ".log").rdbuf();
  EXPECT_EQ(log.str().find("validation"), std::string::npos) << log.str().substr(0, 2000);
  auto mean_error = [&](const std::string& integration) {
    const fs::path out = fs::temp_directory_path() / ("vkmocap_opt_" + integration);
    fs::remove_all(out);
    const std::string cmd = std::string(VKMOCAP_BINARY) + " run --integration " + integration +
                            " --smplx " VKMOCAP_SOURCE_DIR "/data/smplx_default.npz --body-checkpoint " + f +
                            "/body_rest_pose.pt --hand-checkpoint " + f + "/hand_full_random.pth --hand-mean " + f +
                            "/mean_mano_params.pkl --input " + kMessi + " --keypoints " + keypoints.string() +
                            " --no-overlay --out " + out.string() + " > /dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    nlohmann::json j = nlohmann::json::parse(std::ifstream(out / "messi5.json"));
    EXPECT_EQ(j["people"].size(), 1u);
    const auto& p = j["people"][0];
    // joints_2d rows follow OpenPose order (body 25, hands, face 51); keypoints_2d holds x, y, c per point.
    double total = 0;
    int n = 0;
    for (int k = 0; k < 25; ++k) {
      const double c = p["keypoints_2d"][k][2].get<double>();
      if (c < 0.5) continue;
      total += std::hypot(p["joints_2d"][k][0].get<double>() - p["keypoints_2d"][k][0].get<double>(),
                          p["joints_2d"][k][1].get<double>() - p["keypoints_2d"][k][1].get<double>());
      ++n;
    }
    return n ? total / n : 1e9;
  };
  const double copy_paste = mean_error("copy-paste"), optimized = mean_error("optimize");
  std::cout << "body keypoint error: copy-paste " << copy_paste << " px, optimize " << optimized << " px\n";
  EXPECT_LT(optimized, 12.0);
  EXPECT_LT(optimized, copy_paste / 3);
}

// FM-WI in the pipeline: the rest-pose body (arms out) with messi5's detected
// hands. The wrist network moves each arm toward its detected wrist in one
// step: the wrists end far closer than copy-paste leaves them.
TEST(RunCli, WristNetworkMovesTheArmsTowardTheDetectedHands) {
  namespace fs = std::filesystem;
  const std::string weights = VKMOCAP_SOURCE_DIR "/data/wrist_default.npz";
  if (!fs::exists(weights)) GTEST_SKIP() << "no " << weights << " (scripts/setup.sh trains it)";
  const std::string f = std::getenv("VKMOCAP_FIXTURES") ? std::getenv("VKMOCAP_FIXTURES") : "fixtures";
  const fs::path keypoints = fs::temp_directory_path() / "vkmocap_wrist_keypoints";
  fs::remove_all(keypoints);
  const std::string detect = std::string(VKMOCAP_BINARY) + " detect --models " VKMOCAP_SOURCE_DIR "/data/mediapipe --input " +
                             kMessi + " --no-overlay --out " + keypoints.string() + " > /dev/null";
  ASSERT_EQ(std::system(detect.c_str()), 0) << detect;
  // Mean 2D error of the wrists (hand point 0) and of all the hands' points.
  auto errors = [&](const std::string& integration, const std::string& extra = "") {
    const fs::path out = fs::temp_directory_path() / ("vkmocap_wrist_" + integration);
    fs::remove_all(out);
    const std::string cmd = std::string(VKMOCAP_BINARY) + " run --integration " + integration +
                            " --smplx " VKMOCAP_SOURCE_DIR "/data/smplx_default.npz --body-checkpoint " + f +
                            "/body_rest_pose.pt --hand-checkpoint " + f + "/hand_full_random.pth --hand-mean " + f +
                            "/mean_mano_params.pkl --input " + kMessi + " --keypoints " + keypoints.string() + extra +
                            " --no-overlay --out " + out.string() + " > /dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    nlohmann::json j = nlohmann::json::parse(std::ifstream(out / "messi5.json"));
    EXPECT_EQ(j["people"].size(), 1u);
    const auto& p = j["people"][0];
    // Every mode gets the face stage's jaw and expression from the detected face points.
    EXPECT_EQ(p["face"]["status"], "fitted") << integration;
    double expression = 0;
    for (const auto& e : p["smplx"]["expression"]) expression += std::abs(e.get<double>());
    EXPECT_GT(expression, 0.1) << integration;
    double wrists = 0, hands = 0;
    int nw = 0, nh = 0;
    for (int k = 25; k < 67; ++k) {  // both hands' 21 points, OpenPose order
      if (p["keypoints_2d"][k][2].get<double>() < 0.5) continue;
      const double e = std::hypot(p["joints_2d"][k][0].get<double>() - p["keypoints_2d"][k][0].get<double>(),
                                  p["joints_2d"][k][1].get<double>() - p["keypoints_2d"][k][1].get<double>());
      hands += e, ++nh;
      if (k == 25 || k == 46) wrists += e, ++nw;
    }
    return std::pair{nw ? wrists / nw : 1e9, nh ? hands / nh : 1e9};
  };
  const auto [cp_wrist, cp_hand] = errors("copy-paste");
  const auto [wi_wrist, wi_hand] = errors("wrist", " --wrist-weights " + weights);
  std::cout << "wrist keypoint error: copy-paste " << cp_wrist << " px, FM-WI " << wi_wrist << " px; all hand points: "
            << cp_hand << " px, " << wi_hand << " px (the random hand network's fingers are not the photo's)\n";
  // The rest-pose body's arms are out, messi5's down: the wrists are far
  // beyond the half arm length the network was trained for, and one step
  // still takes them most of the way.
  EXPECT_LT(wi_wrist, cp_wrist / 2);
  EXPECT_LT(wi_hand, cp_hand * 0.8);
  // Toward the hand module's own wrists instead (the random hand network's
  // cameras put them elsewhere than the detector): the arms go somewhere else.
  const auto [hm_wrist, hm_hand] = errors("wrist", " --wrist-weights " + weights + " --wrist-target hand-module");
  std::cout << "FM-WI toward the hand module's wrists: " << hm_wrist << " px from the detected ones\n";
  EXPECT_GT(std::abs(hm_wrist - wi_wrist), 1.0);
  // Without the modules FM-WI says so and exits 2.
  const std::string bare = std::string(VKMOCAP_BINARY) + " run --integration wrist --input " + kMessi + " --keypoints " +
                           keypoints.string() + " --out " + (fs::temp_directory_path() / "vkmocap_wrist_bare").string() +
                           " 2>&1 | grep -q 'needs the body and hand modules'";
  EXPECT_EQ(std::system(bare.c_str()), 0) << bare;
  const std::string code = std::string(VKMOCAP_BINARY) + " run --integration wrist --input " + kMessi + " --keypoints " +
                           keypoints.string() + " --out " + (fs::temp_directory_path() / "vkmocap_wrist_bare").string() +
                           " > /dev/null 2>&1";
  const int status = std::system(code.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << status;
}

}  // namespace
}  // namespace vkm::models
