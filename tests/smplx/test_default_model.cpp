// vkmocap's generated SMPL-X-layout model: exact sizes, valid data, and
// anatomy that behaves like a person when shaped and posed.
#include <gtest/gtest.h>

#include <set>

#include "smplx/default_model.hpp"
#include "smplx/forward.hpp"
#include "smplx/vulkan_forward.hpp"
#include "tests/golden.hpp"
#include "tests/vulkan_test.hpp"

namespace vkm::smplx {
namespace {

const Model& model() {
  static Model m = make_default_model();
  return m;
}

ForwardOptions full_hands() {
  ForwardOptions o;
  o.use_pca = false;
  o.flat_hand_mean = true;
  o.use_face_contour = true;
  return o;
}

Output<double> pose(const Params<double>& p) { return forward(model(), p, full_hands()); }
Params<double> rest() { return Params<double>::zeros(1, 10, 10, 45); }
Eigen::Vector3d joint(const Output<double>& out, int j) { return out.joints[0].row(j).transpose(); }

double height(const Output<double>& out) {
  return out.vertices[0].col(1).maxCoeff() - out.vertices[0].col(1).minCoeff();
}

TEST(DefaultModel, HasTheSmplxLayout) {
  const Model& m = model();
  EXPECT_EQ(m.num_vertices, 10475);
  EXPECT_EQ(m.faces.rows(), 20908);
  EXPECT_EQ(m.num_betas(), 10);
  EXPECT_EQ(m.num_expression(), 10);
  EXPECT_EQ(m.landmark_faces.size(), 51u);
  EXPECT_EQ(m.contour_faces.size(), 79u * 17u);
  Model golden = load_model((test::golden_dir() / "smplx" / "SMPLX_NEUTRAL.npz").string());
  EXPECT_EQ(m.parents, golden.parents);  // the SMPL-X kinematic tree
  std::set<int> used(m.faces.data(), m.faces.data() + m.faces.size());
  EXPECT_EQ(used.size(), 10475u) << "every vertex belongs to a face";
  for (int v = 0; v < m.num_vertices; ++v) ASSERT_NEAR(m.weights.row(v).sum(), 1.0, 1e-9);
  for (int j = 0; j < kJoints; ++j) ASSERT_NEAR(m.joint_regressor.row(j).sum(), 1.0, 1e-9);
  Eigen::MatrixXd gram = m.hands_components_left * m.hands_components_left.transpose();
  EXPECT_LT((gram - Eigen::MatrixXd::Identity(45, 45)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(DefaultModel, IsDeterministicAndSurvivesItsFile) {
  Model again = make_default_model();
  EXPECT_EQ(again.v_template, model().v_template);
  EXPECT_EQ(again.posedirs, model().posedirs);
  std::string path = (std::filesystem::temp_directory_path() / "vkmocap_default_model.npz").string();
  save_model(model(), path);
  Model loaded = load_model(path);
  EXPECT_LT((loaded.v_template - model().v_template).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(loaded.faces, model().faces);
  Output<double> a = pose(rest()), b = forward(loaded, rest(), full_hands());
  EXPECT_LT((a.joints[0] - b.joints[0]).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(DefaultModel, AnatomyAtRest) {
  Output<double> out = pose(rest());
  const double h = height(out);
  EXPECT_GT(h, 1.62);
  EXPECT_LT(h, 1.80);
  const Eigen::Vector3d pelvis = joint(out, kPelvis);
  for (int j : {int(kLeftAnkle), int(kRightAnkle), int(kLeftFoot), int(kRightFoot), 60, 63, 62, 65})  // ankles, feet, toes, heels
    EXPECT_LT(joint(out, j).y(), pelvis.y() - 0.7) << j;
  EXPECT_GT(joint(out, kHead).y(), joint(out, kNeck).y());
  EXPECT_GT(joint(out, 55).z(), joint(out, kHead).z() + 0.05);  // the nose is in front
  EXPECT_GT(joint(out, kLeftWrist).x(), 0.5);                    // +x is the body's left
  // Each fingertip (joints 66..75) is farther from its wrist than the finger's knuckle.
  const int knuckle_of_tip[5] = {37, 25, 28, 34, 31};  // thumb, index, middle, ring, pinky (left hand)
  for (int side = 0; side < 2; ++side)
    for (int f = 0; f < 5; ++f) {
      const int wrist = side ? kRightWrist : kLeftWrist, tip = 66 + 5 * side + f;
      const int knuckle = knuckle_of_tip[f] + 15 * side;
      EXPECT_GT((joint(out, tip) - joint(out, wrist)).norm(), (joint(out, knuckle) - joint(out, wrist)).norm() + 0.03)
          << "tip " << tip;
    }
  // Face landmarks lie on the front of the head, between chin and crown.
  for (int l = 76; l < 127; ++l) {
    EXPECT_GT(joint(out, l).z(), joint(out, kHead).z() + 0.03) << l;
    EXPECT_GT(joint(out, l).y(), joint(out, kNeck).y());
  }
}

TEST(DefaultModel, ShapeAndExpressionMeanSomething) {
  double previous = 0;
  for (double beta : {-2.0, -1.0, 0.0, 1.0, 2.0}) {
    Params<double> p = rest();
    p.betas(0, 0) = beta;
    double h = height(pose(p));
    EXPECT_GT(h, previous) << "height grows with beta 0";
    previous = h;
  }
  Params<double> p = rest();
  p.betas(0, 1) = 2;  // girth
  Output<double> heavy = pose(p), base = pose(rest());
  auto waist_width = [](const Output<double>& o) {
    double w = 0;
    for (Eigen::Index v = 0; v < o.vertices[0].rows(); ++v)
      if (std::abs(o.vertices[0](v, 1) - 0.15) < 0.01 && std::abs(o.vertices[0](v, 0)) < 0.25)
        w = std::max(w, std::abs(o.vertices[0](v, 0)));
    return w;
  };
  EXPECT_GT(waist_width(heavy), waist_width(base) + 0.01);
  Params<double> open = rest();
  open.expression(0, 0) = 2;  // jaw open
  const int lower_lip = 76 + (57 - 17);  // point 57 of the 68-point layout
  EXPECT_LT(joint(pose(open), lower_lip).y(), joint(base, lower_lip).y() - 0.005);
}

TEST(DefaultModel, BendsSmoothly) {
  // Elbows, knees and fingers at 90 degrees: no edge of the mesh stretches by more than 2x (the outside of
  // a bend must not tear; the inside folds, as with any linear blend skinning).
  Params<double> p = rest();
  auto set = [&](int j, Eigen::Vector3d aa) { p.body_pose.block<1, 3>(0, 3 * (j - 1)) = aa.transpose(); };
  set(kLeftElbow, {0, -1.57, 0});
  set(kRightElbow, {0, 1.57, 0});
  set(kLeftKnee, {1.57, 0, 0});
  set(kRightKnee, {1.57, 0, 0});
  set(kSpine1, {0.4, 0, 0});
  for (int i = 2; i < 45; i += 3) p.left_hand_pose(0, i) = -1.2, p.right_hand_pose(0, i) = 1.2;
  Output<double> bent = pose(p), straight = pose(rest());
  const Model& m = model();
  double worst = 1;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = m.faces(f, k), b = m.faces(f, (k + 1) % 3);
      double r0 = (straight.vertices[0].row(a) - straight.vertices[0].row(b)).norm();
      double r1 = (bent.vertices[0].row(a) - bent.vertices[0].row(b)).norm();
      if (r0 > 1e-4) worst = std::max(worst, r1 / r0);
    }
  EXPECT_LT(worst, 2.0);
  // The elbow really bends: the left wrist comes forward (toward +z).
  EXPECT_GT(joint(bent, kLeftWrist).z(), joint(straight, kLeftWrist).z() + 0.2);
}

// Batches below and above the 8 from which skinning runs body-major, and above one workgroup of 64.
class DefaultModelVulkan : public test::VulkanTest, public ::testing::WithParamInterface<int> {};

TEST_P(DefaultModelVulkan, MatchesTheCpuReference) {
  static ModelData<float> mf = model().cast<float>();
  const int batch = GetParam();
  Params<double> p = Params<double>::zeros(batch, 10, 10, 45);
  std::mt19937 rng(3);
  std::normal_distribution<double> d(0, 0.4);
  for (auto* x : {&p.betas, &p.expression, &p.global_orient, &p.body_pose, &p.left_hand_pose, &p.right_hand_pose,
                  &p.jaw_pose, &p.transl})
    for (Eigen::Index i = 0; i < x->size(); ++i) x->data()[i] = d(rng);
  Output<double> cpu = pose(p);
  Params<float> pf = p.cast<float>();
  VulkanForward vulkan(ctx(), mf, full_hands());
  Output<float> gpu = vulkan.forward(pf);
  for (int b = 0; b < batch; ++b) {
    ASSERT_LT((gpu.vertices[b].cast<double>() - cpu.vertices[b]).cwiseAbs().maxCoeff(), 1e-5) << "body " << b;
    ASSERT_LT((gpu.joints[b].cast<double>() - cpu.joints[b]).cwiseAbs().maxCoeff(), 1e-5) << "body " << b;
  }
}

INSTANTIATE_TEST_SUITE_P(Batches, DefaultModelVulkan, ::testing::Values(3, 9, 70));

}  // namespace
}  // namespace vkm::smplx

#include "smplx/parts.hpp"

namespace vkm::smplx {
namespace {

TEST(BodyParts, HandsHave778VerticesAroundTheirWristAnd21Joints) {
  for (const Model* m : {&model()}) {
    Output<double> out = forward(*m, rest(), full_hands());
    HandPart left = hand_part(*m, Side::left), right = hand_part(*m, Side::right);
    ASSERT_EQ(left.vertices.size(), 778u);
    ASSERT_EQ(right.vertices.size(), 778u);
    EXPECT_GT(left.faces.rows(), 1200);
    std::vector<int> both;
    std::set_intersection(left.vertices.begin(), left.vertices.end(), right.vertices.begin(), right.vertices.end(),
                          std::back_inserter(both));
    EXPECT_TRUE(both.empty());
    for (int v : left.vertices) ASSERT_LT((out.vertices[0].row(v) - out.joints[0].row(kLeftWrist)).norm(), 0.2);
    for (int v : right.vertices) ASSERT_LT((out.vertices[0].row(v) - out.joints[0].row(kRightWrist)).norm(), 0.2);
    // The whole hand is in it: every vertex driven only by the hand's joints.
    Model::Matrix w = Model::Matrix(m->weights);
    for (int v = 0; v < m->num_vertices; ++v) {
      double on_hand = w(v, kLeftWrist);
      for (int j = 0; j < 15; ++j) on_hand += w(v, kLeftHandFirst + j);
      if (on_hand > 0.999) {
        ASSERT_TRUE(std::binary_search(left.vertices.begin(), left.vertices.end(), v)) << v;
      }
    }
    EXPECT_EQ(left.joint_rows[0], int(kLeftWrist));
    EXPECT_EQ(right.joint_rows[20], 75);  // right pinky tip
    // Every fingertip vertex belongs to its hand.
    for (int e = 11; e < 16; ++e)
      EXPECT_TRUE(std::binary_search(left.vertices.begin(), left.vertices.end(), kExtraJointVertices[e]));
  }
}

TEST(BodyParts, FaceIsTheFrontOfTheHead) {
  SubMesh face = face_part(model());
  EXPECT_GT(face.vertices.size(), 200u);
  EXPECT_TRUE(std::binary_search(face.vertices.begin(), face.vertices.end(), kExtraJointVertices[0]));  // nose
  for (int v : face.vertices) ASSERT_GT(model().v_template(v, 2), 0.0);
  for (Eigen::Index f = 0; f < face.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) ASSERT_LT(face.faces(f, k), int(face.vertices.size()));
}

}  // namespace
}  // namespace vkm::smplx
