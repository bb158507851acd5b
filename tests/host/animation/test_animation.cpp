// Animation export: the Euler decomposition BVH needs, the skeleton's forward
// kinematics against SMPL-X's own joints, the .glb's container and skin, a
// BVH read back and posed, and the exporter's refusals (bad tracks files,
// one-frame tracks, unwritable folders).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "host/animation/animated_body.hpp"
#include "host/animation/bvh_writer.hpp"
#include "host/animation/exporter.hpp"
#include "host/animation/gltf_writer.hpp"
#include "host/animation/joint_names.hpp"
#include "host/animation/track_motion.hpp"
#include "models/formats/npz.hpp"
#include "smplx/forward.hpp"

namespace vkm::host::animation {
namespace {

namespace fs = std::filesystem;

Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
Eigen::Matrix3d rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }

TEST(EulerZxy, RebuildsRandomRotations) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Matrix3d R = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    const Eigen::Vector3d e = euler_zxy(R);
    EXPECT_LT((rz(e.x()) * rx(e.y()) * ry(e.z()) - R).norm(), 1e-9) << i;
  }
}

TEST(EulerZxy, StaysNearThePreviousFrameAcrossTheTurn) {
  // A steady spin about z through +-180 degrees: the angles keep counting.
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (int f = 0; f <= 100; ++f) {
    const double a = f * 0.07;
    const Eigen::Vector3d e = euler_zxy(rz(a) * rx(0.2) * ry(-0.3), previous);
    EXPECT_NEAR(e.x(), a, 1e-9) << f;
    EXPECT_NEAR(e.y(), 0.2, 1e-9);
    EXPECT_NEAR(e.z(), -0.3, 1e-9);
    previous = e;
  }
  // At gimbal lock (x = 90 degrees) it still rebuilds the rotation.
  const Eigen::Matrix3d lock = rz(0.4) * rx(M_PI / 2) * ry(0.1);
  const Eigen::Vector3d e = euler_zxy(lock, Eigen::Vector3d(0, 0, 0.1));
  EXPECT_LT((rz(e.x()) * rx(e.y()) * ry(e.z()) - lock).norm(), 1e-6);
}

class AnimationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = new smplx::Model(smplx::load_model(std::string(VKMOCAP_SOURCE_DIR) + "/data/smplx_default.npz")); }
  static void TearDownTestSuite() { delete model_; }
  static smplx::Model* model_;

  // A person seen at `frames` with random poses, and the joints SMPL-X gives them.
  static TrackMotion random_track(int person, const std::vector<int>& frames, unsigned seed, bool expression = false) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> pose(0, 0.3f), shape(0, 1.0f);
    TrackMotion t{person, {}};
    BodyParams base{};
    for (int i = 0; i < 10; ++i) base.betas[i] = shape(rng);
    for (int f : frames) {
      TrackFrame tf;
      tf.frame = f;
      base.body_pose_72.setZero();
      base.right_wrist_local.setIdentity();
      base.left_wrist_local.setIdentity();
      BodyParams& p = tf.params;
      p = base;
      p.global_orient = Eigen::Vector3f(float(M_PI) + pose(rng), pose(rng), pose(rng));  // facing the camera, upright in the image
      for (int i = 0; i < 63; ++i) p.body_pose[i] = pose(rng);
      for (int i = 0; i < 45; ++i) p.left_hand_pose[i] = pose(rng), p.right_hand_pose[i] = pose(rng);
      p.jaw_pose = Eigen::Vector3f(0.2f, 0, 0);
      p.expression.setZero();
      if (expression) for (int i = 0; i < 10; ++i) p.expression[i] = pose(rng);
      tf.transl = Eigen::Vector3d(0.3 * pose(rng), 0.2, 4.0 + f * 0.01);
      smplx::Params<double> s = smplx::Params<double>::zeros(1, model_->num_betas(), model_->num_expression(), 45);
      set_smplx_row(s, 0, p);
      const auto out = smplx::forward(*model_, s, smplx_forward_options());
      const std::vector<int> map = smplx::openpose_joint_map(false);
      tf.joints_3d.resize(Eigen::Index(map.size()), 3);
      for (std::size_t k = 0; k < map.size(); ++k) tf.joints_3d.row(Eigen::Index(k)) = out.joints[0].row(map[k]);
      t.frames.push_back(tf);
    }
    return t;
  }

  // The skeleton joints (OpenPose order -> SMPL-X joint) of a frame, export frame.
  static std::map<int, Eigen::Vector3d> expected_joints(const TrackFrame& f) {
    std::map<int, Eigen::Vector3d> joints;
    const std::vector<int> map = smplx::openpose_joint_map(false);
    for (std::size_t k = 0; k < map.size(); ++k)
      if (map[k] < smplx::kJoints)
        joints[map[k]] = camera_to_export() * (f.joints_3d.row(Eigen::Index(k)).transpose() + f.transl);
    return joints;
  }

  fs::path scratch(const std::string& name) {
    const fs::path p = fs::temp_directory_path() / ("vkmocap_animation_" + name);
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }
};
smplx::Model* AnimationTest::model_ = nullptr;

TEST_F(AnimationTest, SkeletonPosesToSmplxJointsInTheExportFrame) {
  const TrackMotion track = random_track(4, {0, 1, 2, 5, 6}, 11);
  const AnimatedBody body = animate_track(*model_, track, 25.0);
  ASSERT_EQ(body.keys.size(), 5u);
  EXPECT_EQ(body.keys[3].frame, 5);
  EXPECT_FALSE(body.animates_expression);
  for (std::size_t i = 0; i < body.keys.size(); ++i) {
    const auto posed = posed_joints(body.rest, body.keys[i]);
    const auto expected = expected_joints(track.frames[i]);
    EXPECT_EQ(expected.size(), 44u);  // 14 body joints and 15 per hand
    for (const auto& [j, p] : expected) EXPECT_LT((posed.row(j).transpose() - p).norm(), 1e-5) << "frame " << i << " joint " << j;
  }
  // The export frame is y up: the head above the pelvis.
  const auto posed = posed_joints(body.rest, body.keys[0]);
  EXPECT_GT(posed(smplx::kHead, 1), posed(smplx::kPelvis, 1) + 0.2);
  // Skin weights: each vertex's sum to one.
  for (Eigen::Index v = 0; v < body.rest.skin_weights.rows(); v += 97)
    EXPECT_NEAR(body.rest.skin_weights.row(v).sum(), 1.0f, 1e-6f);
}

TEST_F(AnimationTest, RefusesATrackFromAnotherBodyModel) {
  TrackMotion track = random_track(1, {0, 1}, 12);
  track.frames[0].joints_3d.array() *= 1.05;  // a bigger body than this model makes
  EXPECT_THROW(
      {
        try {
          animate_track(*model_, track, 30.0);
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("--smplx"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
}

// The .glb read back: header, chunks, the skin and animation it declares.
TEST_F(AnimationTest, GlbHoldsTheSkinnedMeshAndOneChannelPerJoint) {
  const fs::path dir = scratch("glb");
  const AnimatedBody body = animate_track(*model_, random_track(2, {3, 4, 5, 9}, 13, true), 10.0);
  const std::string path = (dir / "a.glb").string();
  write_glb(path, body);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t header[5];
  ASSERT_GT(bytes.size(), 20u);
  std::memcpy(header, bytes.data(), 20);
  EXPECT_EQ(header[0], 0x46546C67u);
  EXPECT_EQ(header[1], 2u);
  EXPECT_EQ(header[2], bytes.size());
  EXPECT_EQ(header[4], 0x4E4F534Au);
  EXPECT_EQ(header[3] % 4, 0u);
  const nlohmann::json doc = nlohmann::json::parse(bytes.substr(20, header[3]));
  std::uint32_t bin_length;
  std::memcpy(&bin_length, bytes.data() + 20 + header[3], 4);
  EXPECT_EQ(doc["buffers"][0]["byteLength"], bin_length);
  ASSERT_EQ(doc["nodes"].size(), std::size_t(smplx::kJoints) + 1);
  for (int j = 0; j < smplx::kJoints; ++j) EXPECT_EQ(doc["nodes"][j]["name"], kJointNames[std::size_t(j)]);
  EXPECT_EQ(doc["skins"][0]["joints"].size(), std::size_t(smplx::kJoints));
  // Channels: 55 rotations, the root's translation, the expression weights.
  EXPECT_EQ(doc["animations"][0]["channels"].size(), std::size_t(smplx::kJoints) + 2);
  EXPECT_EQ(doc["meshes"][0]["primitives"][0]["targets"].size(), 10u);
  // Times are frame / fps.
  const auto& times = doc["accessors"][int(doc["animations"][0]["samplers"][0]["input"])];
  EXPECT_NEAR(double(times["min"][0]), 0.3, 1e-6);
  EXPECT_NEAR(double(times["max"][0]), 0.9, 1e-6);
  // Every buffer view lies inside the binary chunk.
  for (const auto& v : doc["bufferViews"]) EXPECT_LE(std::size_t(v["byteOffset"]) + std::size_t(v["byteLength"]), bin_length);
}

// A minimal BVH reader: offsets, channel order and the motion table.
struct BvhJoint {
  std::string name;
  int parent;
  Eigen::Vector3d offset;
};

TEST_F(AnimationTest, BvhReadBackPosesToTheSameJoints) {
  const fs::path dir = scratch("bvh");
  const TrackMotion track = random_track(5, {10, 11, 13}, 14);  // frame 12 missing: interpolated
  const AnimatedBody body = animate_track(*model_, track, 30.0);
  const std::string path = (dir / "a.bvh").string();
  write_bvh(path, body);
  std::ifstream in(path);
  std::vector<BvhJoint> joints;
  std::vector<int> stack;
  std::string word;
  int frames = 0;
  double frame_time = 0;
  while (in >> word) {
    if (word == "ROOT" || word == "JOINT") {
      BvhJoint j;
      in >> j.name;
      j.parent = stack.empty() ? -1 : stack.back();
      joints.push_back(j);
    } else if (word == "{") {
      stack.push_back(int(joints.size()) - 1);
    } else if (word == "}") {
      stack.pop_back();
    } else if (word == "OFFSET") {
      Eigen::Vector3d o;
      in >> o.x() >> o.y() >> o.z();
      if (!joints.empty() && stack.back() == int(joints.size()) - 1) joints.back().offset = o;
    } else if (word == "End") {
      std::string site, brace, offset, close;
      double x, y, z;
      in >> site >> brace >> offset >> x >> y >> z >> close;  // Site { OFFSET x y z }
      EXPECT_EQ(site + brace + offset + close, "Site{OFFSET}");
    } else if (word == "Frames:") {
      in >> frames;
    } else if (word == "Time:") {
      in >> frame_time;
      break;
    }
  }
  ASSERT_EQ(joints.size(), std::size_t(smplx::kJoints));
  EXPECT_EQ(frames, 4);
  EXPECT_NEAR(frame_time, 1 / 30.0, 1e-9);
  std::map<std::string, int> smplx_index;
  for (int j = 0; j < smplx::kJoints; ++j) smplx_index[std::string(kJointNames[std::size_t(j)])] = j;
  for (int row = 0; row < frames; ++row) {
    Eigen::Vector3d root;
    in >> root.x() >> root.y() >> root.z();
    std::vector<Eigen::Matrix3d> global(joints.size());
    std::vector<Eigen::Vector3d> position(joints.size());
    for (std::size_t j = 0; j < joints.size(); ++j) {
      double z, x, y;
      in >> z >> x >> y;
      const double d = M_PI / 180;
      const Eigen::Matrix3d local = rz(z * d) * rx(x * d) * ry(y * d);
      const int p = joints[j].parent;
      global[j] = p < 0 ? local : Eigen::Matrix3d(global[std::size_t(p)] * local);
      position[j] = p < 0 ? root : Eigen::Vector3d(position[std::size_t(p)] + global[std::size_t(p)] * joints[j].offset);
    }
    if (row == 2) continue;  // frame 12: between the two it was made from
    const auto expected = expected_joints(track.frames[std::size_t(row < 2 ? row : 2)]);
    for (const auto& [smplx_joint, p] : expected) {
      std::size_t j = 0;
      while (smplx_index[joints[j].name] != smplx_joint) ++j;
      EXPECT_LT((position[j] - p).norm(), 1e-5) << "row " << row << " " << joints[j].name;
    }
  }
}

TEST_F(AnimationTest, ExporterSkipsOneFrameTracksAndRefusesWhenNothingIsLeft) {
  const fs::path dir = scratch("exporter");
  TracksFile file;
  file.fps = 10;
  file.tracks = {random_track(0, {0}, 15), random_track(3, {0, 1, 2}, 16)};
  ExportRequest request{{"glb", "bvh"}, dir.string(), "clip"};
  const ExportReport report = export_tracks(*model_, file, request);
  EXPECT_EQ(report.written.size(), 2u);
  EXPECT_TRUE(fs::exists(dir / "clip_person3.glb"));
  EXPECT_TRUE(fs::exists(dir / "clip_person3.bvh"));
  EXPECT_FALSE(fs::exists(dir / "clip_person0.glb"));
  ASSERT_FALSE(report.notes.empty());
  EXPECT_NE(report.notes[0].find("person 0 skipped"), std::string::npos) << report.notes[0];

  file.tracks = {random_track(0, {0}, 15)};
  EXPECT_THROW(export_tracks(*model_, file, request), std::runtime_error);
  file.tracks.clear();
  EXPECT_THROW(export_tracks(*model_, file, request), std::runtime_error);
  EXPECT_THROW(parse_formats("glb,obj"), std::invalid_argument);
  EXPECT_EQ(parse_formats("bvh,glb,bvh"), (std::vector<std::string>{"bvh", "glb"}));
}

TEST_F(AnimationTest, AnUnwritableFolderLeavesNoFiles) {
  // A folder path that is a file (tests run as root, which writes into any folder).
  const fs::path dir = scratch("unwritable");
  const fs::path blocked = dir / "not_a_folder";
  std::ofstream(blocked) << "x";
  TracksFile file;
  file.fps = 10;
  file.tracks = {random_track(1, {0, 1}, 17)};
  ExportRequest request{{"glb", "bvh"}, blocked.string(), "clip"};
  EXPECT_THROW(export_tracks(*model_, file, request), std::runtime_error);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++entries;
  EXPECT_EQ(entries, 1u);  // only the blocking file
}

// The per-track file's reader names the file and the problem.
TEST(TracksFileReader, RejectsBadFiles) {
  const fs::path dir = fs::temp_directory_path() / "vkmocap_tracks_reader";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto expect_error = [&](const std::map<std::string, formats::NpzEntry>& npz, const std::string& needle) {
    const std::string path = (dir / "t_tracks.npz").string();
    formats::write_npz(path, npz);
    try {
      read_tracks(path);
      ADD_FAILURE() << "accepted a file without " << needle;
    } catch (const formats::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  std::map<std::string, formats::NpzEntry> npz = {{"frame", {{2}, {0, 0}, false, true}}};
  auto column = [&](const char* key, std::size_t width, double value = 0) {
    npz[key] = formats::NpzEntry{{2, width}, std::vector<double>(2 * width, value), true};
  };
  expect_error(npz, "person_id");
  npz["person_id"] = {{2}, {1, 0}, false, true};
  expect_error(npz, "fps");
  npz["fps"] = {{}, {10}};
  npz["frame"] = {{2}, {0, 0}, false, true};
  for (const SmplxParameter& k : kSmplxParameters) column(k.key, std::size_t(k.size));
  expect_error(npz, "transl");
  column("transl", 2);  // the wrong width
  expect_error(npz, "'transl' should hold 2 rows of 3");
  column("transl", 3);
  npz["joints_3d"] = {{2, 118, 3}, std::vector<double>(2 * 118 * 3, 0.0), true};
  expect_error(npz, "not sorted by person_id");
  npz["person_id"] = {{2}, {0, 0}, false, true};
  expect_error(npz, "frames out of order or repeated");
  npz["frame"] = {{2}, {0, 1}, false, true};
  column("betas", 10, std::nan(""));
  expect_error(npz, "not finite");
  column("betas", 10);
  formats::write_npz((dir / "t_tracks.npz").string(), npz);
  const TracksFile ok = read_tracks((dir / "t_tracks.npz").string());
  ASSERT_EQ(ok.tracks.size(), 1u);
  EXPECT_EQ(ok.tracks[0].frames.size(), 2u);
  EXPECT_EQ(ok.fps, 10);
  // A file from before the eye poses (no leye_pose / reye_pose) reads with the eyes at rest.
  column("leye_pose", 3, 0.25);
  formats::write_npz((dir / "t_tracks.npz").string(), npz);
  EXPECT_FLOAT_EQ(read_tracks((dir / "t_tracks.npz").string()).tracks[0].frames[0].params.leye_pose[1], 0.25f);
  npz.erase("leye_pose"), npz.erase("reye_pose");
  formats::write_npz((dir / "t_tracks.npz").string(), npz);
  const TracksFile old = read_tracks((dir / "t_tracks.npz").string());
  EXPECT_EQ(old.tracks[0].frames[0].params.leye_pose, Eigen::Vector3f::Zero());
  EXPECT_EQ(old.tracks[0].frames[1].params.reye_pose, Eigen::Vector3f::Zero());
}

}  // namespace
}  // namespace vkm::host::animation
