// The face stage on synthetic faces, per model (the generated default model
// and the golden SMPL-X file): every expression direction is observable in
// the 68 landmarks; random expressions, jaws and head turns rendered to
// OpenPose's face points by the exact forward pass (the smplx package's
// landmarks, contour included) with 1 px noise are recovered: expression
// cosine similarity, reprojection error and the face mesh's vertices after
// aligning the head, printed and bounded; too few points keep the face.
#include <gtest/gtest.h>

#include <array>
#include <iostream>
#include <memory>
#include <random>

#include "host/face/face_costs.hpp"
#include "host/face/face_fitter.hpp"
#include "host/face/face_stage.hpp"
#include "host/regress/weak_perspective.hpp"
#include "models/formats/face_geometry.hpp"
#include "models/rotations.hpp"
#include "smplx/default_model.hpp"
#include "smplx/forward.hpp"
#include "tests/golden.hpp"
#include "tests/host/face/face_test_models.hpp"

namespace vkm::host::face {
namespace {

using test_models::canonical_mesh;
using test_models::model;

smplx::Params<double> params_of(const smplx::Model& m, const BodyParams& b) {
  smplx::Params<double> p = smplx::Params<double>::zeros(1, m.num_betas(), m.num_expression(), 45);
  p.global_orient.row(0) = b.global_orient.cast<double>().transpose();
  p.body_pose.row(0) = b.body_pose.cast<double>().transpose();
  p.jaw_pose.row(0) = b.jaw_pose.cast<double>().transpose();
  for (int k = 0; k < std::min(10, m.num_betas()); ++k) p.betas(0, k) = b.betas[k];
  for (int k = 0; k < std::min(10, m.num_expression()); ++k) p.expression(0, k) = b.expression[k];
  return p;
}

smplx::Output<double> forward(const smplx::Model& m, const BodyParams& b) {
  smplx::ForwardOptions o;
  o.use_pca = false;
  o.use_face_contour = m.has_contour();
  return smplx::forward(m, params_of(m, b), o);
}

// OpenPose's 68 face points from the forward pass's landmark rows: contour (0..16), then the 51.
Eigen::Matrix<double, kFacePoints, 3> landmarks(const smplx::Model& m, const smplx::Output<double>& out) {
  const int first = smplx::kJoints + int(smplx::kExtraJointVertices.size());
  Eigen::Matrix<double, kFacePoints, 3> l;
  for (int k = 0; k < smplx::kStaticLandmarks; ++k) l.row(kContourPoints + k) = out.joints[0].row(first + k);
  for (int k = 0; k < kContourPoints; ++k) l.row(k) = out.joints[0].row(first + smplx::kStaticLandmarks + k);
  return l;
}

BodyParams upright_body(std::mt19937& rng) {
  std::normal_distribution<float> n(0, 1);
  BodyParams b;
  b.global_orient = Eigen::Vector3f(float(M_PI), 0, 0);  // upright, facing the camera (image y down)
  b.body_pose.setZero();
  for (int j : {smplx::kSpine3, smplx::kNeck}) b.body_pose.segment<3>(3 * (j - 1)) = 0.08f * Eigen::Vector3f(n(rng), n(rng), n(rng));
  b.body_pose_72.setZero();
  b.betas = 0.5f * Eigen::Matrix<float, 10, 1>::NullaryExpr([&] { return n(rng); });
  b.left_hand_pose.setZero(), b.right_hand_pose.setZero();
  return b;
}

TEST(FaceModel, EveryExpressionDirectionMovesSomeLandmark) {
  for (bool official : {false, true}) {
    const smplx::Model& m = model(official);
    std::mt19937 rng(1);
    const BodyParams body = upright_body(rng);
    const auto rest = landmarks(m, forward(m, body));
    for (int e = 0; e < std::min(10, m.num_expression()); ++e) {
      BodyParams moved = body;
      moved.expression[e] = 1;
      const double most = (landmarks(m, forward(m, moved)) - rest).rowwise().norm().maxCoeff();
      std::cout << (official ? "golden SMPL-X" : "default model") << " expression " << e << ": up to " << 1000 * most
                << " mm at the landmarks\n";
      EXPECT_GT(most, 0.002) << (official ? "golden" : "default") << " expression " << e;
    }
  }
}

// Truth: a random face on a random upright body, seen by a camera that makes the head ~300 px tall.
struct Case {
  BodyParams truth;
  fit::Camera camera;
  std::vector<Keypoint> points;  // OpenPose's 70
};

Case make_case(const smplx::Model& m, std::mt19937& rng) {
  std::normal_distribution<float> n(0, 1);
  std::uniform_real_distribution<float> u(0, 1);
  Case c;
  c.truth = upright_body(rng);
  c.truth.body_pose.segment<3>(3 * (smplx::kHead - 1)) = Eigen::Vector3f(0.15f * n(rng), 0.3f * n(rng), 0.1f * n(rng));
  c.truth.jaw_pose = Eigen::Vector3f(0.3f * u(rng), 0.02f * n(rng), 0.02f * n(rng));
  c.truth.expression = 0.8f * Eigen::Matrix<float, 10, 1>::NullaryExpr([&] { return n(rng); });
  c.camera = fit::Camera(1400, 640, 900);
  const auto l = landmarks(m, forward(m, c.truth));
  std::normal_distribution<double> noise(0, 1);
  c.points.resize(70);
  for (int k = 0; k < kFacePoints; ++k)
    c.points[k] = {float(c.camera[0] * l(k, 0) + c.camera[1] + noise(rng)), float(c.camera[0] * l(k, 1) + c.camera[2] + noise(rng)), 0.9f};
  return c;
}

// Head and jaw vertices (largest skinning weight on the head, jaw or eyes) after rigid alignment (Kabsch), mean metres.
double aligned_face_error(const smplx::Model& m, const BodyParams& a, const BodyParams& b) {
  const auto va = forward(m, a).vertices[0], vb = forward(m, b).vertices[0];
  std::vector<int> face;
  for (int v = 0; v < m.num_vertices; ++v) {
    int best = -1;
    double w = 0;
    for (smplx::Model::Sparse::InnerIterator it(m.weights, v); it; ++it)
      if (it.value() > w) w = it.value(), best = int(it.col());
    if (best == smplx::kHead || best == smplx::kJaw || best == smplx::kLeftEye || best == smplx::kRightEye) face.push_back(v);
  }
  Eigen::Matrix3Xd A(3, face.size()), B(3, face.size());
  for (std::size_t i = 0; i < face.size(); ++i) A.col(i) = va.row(face[i]).transpose(), B.col(i) = vb.row(face[i]).transpose();
  const Eigen::Vector3d ca = A.rowwise().mean(), cb = B.rowwise().mean();
  A.colwise() -= ca, B.colwise() -= cb;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(B * A.transpose(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = -1;
    R = svd.matrixU() * d * svd.matrixV().transpose();
  }
  return ((R * A) - B).colwise().norm().mean();
}

TEST(FaceFit, RecoversSyntheticExpressionsJawsAndHeads) {
  for (bool official : {false, true}) {
    const smplx::Model& m = model(official);
    const FaceFitter fitter(m);
    std::mt19937 rng(official ? 22 : 11);
    const int n = 20;
    double cosine = 0, error = 0, vertices = 0, neutral_vertices = 0, ms = 0, jaw = 0;
    for (int i = 0; i < n; ++i) {
      const Case c = make_case(m, rng);
      // The stage's input: integration's body with a neutral face and the head as the body left it.
      BodyParams start = c.truth;
      start.expression.setZero(), start.jaw_pose.setZero();
      start.body_pose.segment<3>(3 * (smplx::kHead - 1)).setZero();
      const FaceFit f = fitter.fit(start, c.camera, c.points);
      ASSERT_EQ(f.status, FaceStatus::fitted);
      EXPECT_EQ(f.points, 68);
      BodyParams got = start;
      apply_face(got, f);
      const int ne = std::min(10, m.num_expression());
      cosine += double(f.expression.head(ne).dot(c.truth.expression.head(ne))) /
                (f.expression.head(ne).norm() * c.truth.expression.head(ne).norm() + 1e-12) / n;
      error += f.error_px / n;
      jaw += std::abs(f.jaw.x() - c.truth.jaw_pose.x()) / n;
      vertices += aligned_face_error(m, got, c.truth) / n;
      neutral_vertices += aligned_face_error(m, start, c.truth) / n;
      ms += f.milliseconds / n;
    }
    std::cout << (official ? "golden SMPL-X" : "default model") << ", 20 faces, 68 points with 1 px noise: expression "
              << "cosine " << cosine << ", reprojection " << error << " px, jaw opening off by " << jaw
              << " rad, face vertices after aligning the head " << 1000 * vertices << " mm (neutral face: "
              << 1000 * neutral_vertices << " mm), " << ms << " ms per face\n";
    EXPECT_GT(cosine, 0.8);
    EXPECT_LT(error, 1.5);
    EXPECT_LT(vertices, 0.5 * neutral_vertices);
    EXPECT_LT(vertices, 0.003);
  }
}

TEST(FaceFit, TheFittersLandmarksAreTheForwardPasses) {
  for (bool official : {false, true}) {
    const smplx::Model& m = model(official);
    const FaceFitter fitter(m);
    std::mt19937 rng(5);
    double worst = 0;
    for (int i = 0; i < 10; ++i) {
      const Case c = make_case(m, rng);
      const auto exact = landmarks(m, forward(m, c.truth));
      const auto mine = fitter.project(c.truth, fit::Camera(1, 0, 0));
      worst = std::max(worst, (mine - exact.leftCols(2)).rowwise().norm().maxCoeff());
    }
    std::cout << (official ? "golden SMPL-X" : "default model") << ": fitter's landmarks within " << 1000 * worst
              << " mm of the forward pass's\n";
    EXPECT_LT(worst, 0.001);
  }
}

TEST(FaceFit, TooFewOrNoPointsKeepTheFace) {
  const smplx::Model& m = model(false);
  const FaceFitter fitter(m);
  std::mt19937 rng(3);
  Case c = make_case(m, rng);
  BodyParams start = c.truth;
  start.expression.setConstant(0.1f);
  for (int k = 20; k < 70; ++k) c.points[k].confidence = 0;  // a profile: the contour and three brow points only
  FaceFit f = fitter.fit(start, c.camera, c.points);
  EXPECT_EQ(f.status, FaceStatus::too_few_points);
  EXPECT_EQ(f.points, 20);
  EXPECT_EQ(f.expression, start.expression);
  EXPECT_EQ(f.jaw, start.jaw_pose);
  f = fitter.fit(start, c.camera, {});
  EXPECT_EQ(f.status, FaceStatus::no_face_points);
  // NaN coordinates and zero confidences are not points.
  for (Keypoint& k : c.points) k.x = std::nanf("");
  EXPECT_EQ(fitter.fit(start, c.camera, c.points).status, FaceStatus::no_face_points);
}

// MediaPipe's 468 face-mesh points (registered onto each model by
// mesh_correspondence.hpp) as the fit's points.

// The mesh points of a body by the exact forward pass: each point's triangle of posed vertices.
std::vector<Eigen::Vector3d> mesh_points(const smplx::Model& m, const FacePoints& points, const BodyParams& b) {
  const auto v = forward(m, b).vertices[0];
  std::vector<Eigen::Vector3d> out;
  for (const MeshPointOnModel& p : points.mesh_correspondence().points) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) x += p.bary[k] * v.row(m.faces(p.face, k)).transpose();
    out.push_back(x);
  }
  return out;
}

TEST(FaceMeshFit, TheFittersMeshPointsAreTheForwardPasses) {
  for (bool official : {false, true}) {
    const smplx::Model& m = model(official);
    const FaceFitter fitter(m, {}, &canonical_mesh());
    std::mt19937 rng(5);
    double worst = 0;
    for (int i = 0; i < 5; ++i) {
      const Case c = make_case(m, rng);
      const std::vector<Eigen::Vector3d> exact = mesh_points(m, fitter.points(), c.truth);
      const auto mine = fitter.project_mesh(c.truth, fit::Camera(1, 0, 0));
      ASSERT_EQ(mine.rows(), 468);
      for (int k = 0; k < 468; ++k) worst = std::max(worst, (mine.row(k).transpose() - exact[std::size_t(k)].head<2>()).norm());
    }
    std::cout << (official ? "golden SMPL-X" : "default model") << ": fitter's mesh points within " << 1000 * worst
              << " mm of the forward pass's\n";
    EXPECT_LT(worst, 1e-7);  // metres: float-forward rounding only
  }
}

// The fit's cost (which poses each corner once, with the constant parts
// folded) against the fitter's projection (posed_landmark, checked above
// against the forward pass): at the truth every residual is zero.
TEST(FaceMeshFit, TheCostIsZeroAtTheTruth) {
  for (bool official : {false, true}) {
    const smplx::Model& m = model(official);
    const FaceFitter fitter(m, {}, &canonical_mesh());
    const FacePoints& fp = fitter.points();
    std::mt19937 rng(9);
    const Case c = make_case(m, rng);
    const auto target = fitter.project_mesh(c.truth, c.camera);
    // Local rotations as the forward pass poses them (hands relative to their mean, eyes at rest).
    std::array<Eigen::Matrix3d, smplx::kJoints> R;
    for (Eigen::Matrix3d& r : R) r.setIdentity();
    auto rot = [](const Eigen::Vector3d& aa) { return smplx::rodrigues<double>(aa); };
    R[0] = rot(c.truth.global_orient.cast<double>());
    for (int j = 1; j <= smplx::kBodyJoints; ++j) R[j] = rot(c.truth.body_pose.segment<3>(3 * (j - 1)).cast<double>());
    R[smplx::kJaw] = rot(c.truth.jaw_pose.cast<double>());
    for (int k = 0; k < smplx::kHandJoints; ++k) {
      R[smplx::kLeftHandFirst + k] = rot(fp.rig().hand_mean_left.segment<3>(3 * k));
      R[smplx::kRightHandFirst + k] = rot(fp.rig().hand_mean_right.segment<3>(3 * k));
    }
    std::vector<FacePointCost::Point> points;
    for (int i = 0; i < fp.mesh_points(); ++i) points.push_back({&fp.mesh_landmark(i), target.row(i).transpose(), 1.0});
    double global[3], body[63], betas[fit::kBetas], head[3], jaw[3], expression[fit::kExpressions];
    for (int i = 0; i < 3; ++i) global[i] = c.truth.global_orient[i], jaw[i] = c.truth.jaw_pose[i];
    for (int i = 0; i < 63; ++i) body[i] = c.truth.body_pose[i];
    for (int i = 0; i < 3; ++i) head[i] = body[3 * (smplx::kHead - 1) + i];
    for (int i = 0; i < fit::kBetas; ++i) betas[i] = c.truth.betas[i];
    for (int i = 0; i < fit::kExpressions; ++i) expression[i] = c.truth.expression[i];
    const double camera[3] = {c.camera[0], c.camera[1], c.camera[2]};
    std::unique_ptr<ceres::CostFunction> cost(
        FacePointCost::Create(fp, points, fp.corrective_offsets(R), global, body, betas, camera, 3.0));
    ASSERT_EQ(cost->num_residuals(), 2 * 468);
    std::vector<double> residuals(std::size_t(cost->num_residuals()));
    const double* parameters[] = {head, jaw, expression};
    ASSERT_TRUE(cost->Evaluate(parameters, residuals.data(), nullptr));
    double worst = 0;
    for (double r : residuals) worst = std::max(worst, std::abs(r));
    std::cout << (official ? "golden SMPL-X" : "default model") << ": cost at the truth, largest residual " << worst << "\n";
    EXPECT_LT(worst, 1e-6);
    // And it is not zero elsewhere: the jaw opened a little moves the mouth's points.
    jaw[0] += 0.05;
    ASSERT_TRUE(cost->Evaluate(parameters, residuals.data(), nullptr));
    worst = 0;
    for (double r : residuals) worst = std::max(worst, std::abs(r));
    EXPECT_GT(worst, 0.1);
  }
}

TEST(FaceMeshFit, EveryExpressionDirectionMovesSomeMeshPoint) {
  for (bool official : {false, true}) {
    const smplx::Model& m = model(official);
    const FaceFitter fitter(m, {}, &canonical_mesh());
    std::mt19937 rng(1);
    const BodyParams body = upright_body(rng);
    const std::vector<Eigen::Vector3d> rest = mesh_points(m, fitter.points(), body);
    for (int e = 0; e < std::min(10, m.num_expression()); ++e) {
      BodyParams moved = body;
      moved.expression[e] = 1;
      const std::vector<Eigen::Vector3d> now = mesh_points(m, fitter.points(), moved);
      double most = 0;
      for (std::size_t k = 0; k < now.size(); ++k) most = std::max(most, (now[k] - rest[k]).norm());
      std::cout << (official ? "golden SMPL-X" : "default model") << " expression " << e << ": up to " << 1000 * most
                << " mm at the mesh points\n";
      EXPECT_GT(most, 0.002) << (official ? "golden" : "default") << " expression " << e;
    }
  }
}

TEST(FaceMeshFit, RecoversSyntheticExpressionsJawsAndHeadsFrom468Points) {
  for (bool official : {false, true}) {
    const smplx::Model& m = model(official);
    const FaceFitter fitter(m, {}, &canonical_mesh());
    std::mt19937 rng(official ? 22 : 11);
    std::normal_distribution<double> noise(0, 1);
    const int n = 20;
    double cosine = 0, error = 0, vertices = 0, neutral_vertices = 0, ms = 0, jaw = 0, error68 = 0, vertices68 = 0;
    for (int i = 0; i < n; ++i) {
      const Case c = make_case(m, rng);
      std::vector<Keypoint> mesh;
      for (const Eigen::Vector3d& x : mesh_points(m, fitter.points(), c.truth))
        mesh.push_back({float(c.camera[0] * x.x() + c.camera[1] + noise(rng)), float(c.camera[0] * x.y() + c.camera[2] + noise(rng)), 0.9f});
      BodyParams start = c.truth;
      start.expression.setZero(), start.jaw_pose.setZero();
      start.body_pose.segment<3>(3 * (smplx::kHead - 1)).setZero();
      const FaceFit f = fitter.fit(start, c.camera, c.points, mesh);
      ASSERT_EQ(f.status, FaceStatus::fitted);
      EXPECT_TRUE(f.mesh);
      EXPECT_EQ(f.points, 468);
      BodyParams got = start;
      apply_face(got, f);
      const int ne = std::min(10, m.num_expression());
      cosine += double(f.expression.head(ne).dot(c.truth.expression.head(ne))) /
                (f.expression.head(ne).norm() * c.truth.expression.head(ne).norm() + 1e-12) / n;
      error += f.error_px / n;
      jaw += std::abs(f.jaw.x() - c.truth.jaw_pose.x()) / n;
      vertices += aligned_face_error(m, got, c.truth) / n;
      neutral_vertices += aligned_face_error(m, start, c.truth) / n;
      ms += f.milliseconds / n;
      // The 68 points of the same case, for the comparison.
      const FaceFit f68 = fitter.fit(start, c.camera, c.points);
      EXPECT_FALSE(f68.mesh);
      BodyParams got68 = start;
      apply_face(got68, f68);
      error68 += f68.error_px / n;
      vertices68 += aligned_face_error(m, got68, c.truth) / n;
    }
    std::cout << (official ? "golden SMPL-X" : "default model") << ", 20 faces, 468 mesh points with 1 px noise: expression "
              << "cosine " << cosine << ", reprojection " << error << " px, jaw opening off by " << jaw
              << " rad, face vertices after aligning the head " << 1000 * vertices << " mm (neutral face: "
              << 1000 * neutral_vertices << " mm; from the 68 points " << 1000 * vertices68 << " mm, reprojection " << error68
              << " px), " << ms << " ms per face\n";
    EXPECT_GT(cosine, 0.8);
    EXPECT_LT(error, 1.5);
    EXPECT_LT(vertices, 0.5 * neutral_vertices);
    EXPECT_LT(vertices, 0.003);
  }
}

TEST(FaceMeshFit, PartialOrWrongMeshesFallBackOrKeepTheFace) {
  const smplx::Model& m = model(false);
  const FaceFitter fitter(m, {}, &canonical_mesh());
  std::mt19937 rng(3);
  const Case c = make_case(m, rng);
  std::vector<Keypoint> mesh;
  for (const Eigen::Vector3d& x : mesh_points(m, fitter.points(), c.truth))
    mesh.push_back({float(c.camera[0] * x.x() + c.camera[1]), float(c.camera[0] * x.y() + c.camera[2]), 0.9f});
  BodyParams start = c.truth;
  start.expression.setConstant(0.1f);
  // A mesh of the wrong length is not a face mesh: the 68 points are fitted.
  std::vector<Keypoint> short_mesh(mesh.begin(), mesh.begin() + 400);
  FaceFit f = fitter.fit(start, c.camera, c.points, short_mesh);
  EXPECT_EQ(f.status, FaceStatus::fitted);
  EXPECT_FALSE(f.mesh);
  EXPECT_EQ(f.points, 68);
  // A mostly hidden face (a tenth of the mesh confident) is kept as it was.
  std::vector<Keypoint> hidden = mesh;
  for (std::size_t k = 0; k < hidden.size(); ++k)
    if (k % 10) hidden[k].confidence = 0;
  f = fitter.fit(start, c.camera, c.points, hidden);
  EXPECT_EQ(f.status, FaceStatus::too_few_points);
  EXPECT_TRUE(f.mesh);
  EXPECT_EQ(f.expression, start.expression);
  // A fitter built without the mesh reads the 68 points whatever it is given.
  const FaceFitter plain(m);
  f = plain.fit(start, c.camera, c.points, mesh);
  EXPECT_FALSE(f.mesh);
  EXPECT_EQ(f.points, 68);
  EXPECT_THROW(plain.project_mesh(start, c.camera), std::logic_error);
}

// The face stage over a sequence: a track's face fitted in one frame is
// kept, saying so, in the frames where the track's face points are gone, up
// to FaceStage::kKeepFrames frames; a new track, or a lone image, falls back
// to integration's (neutral) face.
TEST(FaceStage, TracksKeepTheirLastFaceThroughMissingFrames) {
  const smplx::Model& m = model(false);
  FaceStage stage(m);
  std::mt19937 rng(5);
  const Case c = make_case(m, rng);
  auto person = [&](int track, bool with_face) {
    PersonResult p;
    p.detection.track_id = track;
    p.detection.keypoints.assign(kOpenPoseKeypoints, Keypoint{0, 0, 0});
    if (with_face) std::copy(c.points.begin(), c.points.end(), p.detection.keypoints.begin() + kFaceFirst);
    p.params = c.truth;
    p.params.jaw_pose.setZero(), p.params.expression.setZero();  // integration's neutral face
    p.body_crop.scale_ratio = 1, p.body_crop.top_left = {0, 0};
    p.body_camera = regress::body_camera_from_image(c.camera, 1.0, Eigen::Vector2d::Zero());
    return p;
  };
  StageTimer timer;
  std::vector<PersonResult> frame = {person(3, true), person(-1, false)};
  stage.fit(frame, timer);
  ASSERT_EQ(frame[0].face.status, "fitted");
  const Eigen::Matrix<float, 10, 1> fitted = frame[0].params.expression;
  const Eigen::Vector3f jaw = frame[0].params.jaw_pose;
  EXPECT_GT(fitted.norm(), 0.5f);
  EXPECT_EQ(frame[1].face.status, to_string(FaceStatus::no_face_points));
  // Track 3 without its face keeps it; a new track 4 is neutral.
  for (int k = 0; k < FaceStage::kKeepFrames; ++k) {
    frame = {person(3, false), person(4, false)};
    stage.fit(frame, timer);
    ASSERT_EQ(frame[0].face.status, "no face points: kept the previous frame's face") << k;
    EXPECT_EQ(frame[0].params.expression, fitted);
    EXPECT_EQ(frame[0].params.jaw_pose, jaw);
    EXPECT_EQ(frame[1].face.status, to_string(FaceStatus::no_face_points));
    EXPECT_EQ(frame[1].params.expression.norm(), 0.f);
  }
  // One frame more: too old to keep.
  frame = {person(3, false)};
  stage.fit(frame, timer);
  EXPECT_EQ(frame[0].face.status, to_string(FaceStatus::no_face_points));
  EXPECT_EQ(frame[0].params.expression.norm(), 0.f);
  // The face back: fitted again (from the neutral start), and kept again after.
  frame = {person(3, true)};
  stage.fit(frame, timer);
  EXPECT_EQ(frame[0].face.status, "fitted");
  EXPECT_LT((frame[0].params.expression - fitted).norm(), 0.05f * fitted.norm());
  frame = {person(3, false)};
  stage.fit(frame, timer);
  EXPECT_EQ(frame[0].face.status, "no face points: kept the previous frame's face");
  EXPECT_EQ(frame[0].face.eyes, "kept the previous frame's eyes");
  // Empty frames age the kept faces too (a video's frames without people).
  for (int k = 0; k <= FaceStage::kKeepFrames; ++k) {
    std::vector<PersonResult> none;
    stage.fit(none, timer);
  }
  frame = {person(3, false)};
  stage.fit(frame, timer);
  EXPECT_EQ(frame[0].face.status, to_string(FaceStatus::no_face_points));
  // A person without a track (a lone image) is never remembered.
  frame = {person(-1, true)};
  stage.fit(frame, timer);
  ASSERT_EQ(frame[0].face.status, "fitted");
  frame = {person(-1, false)};
  stage.fit(frame, timer);
  EXPECT_EQ(frame[0].face.status, to_string(FaceStatus::no_face_points));
}

TEST(FaceFit, AStartMovesTheSolverNotThePriors) {
  // Started from its own converged face (as a track's next frame starts from
  // the last), the fit ends where it ended from the neutral start, in fewer
  // iterations: the start is used, the priors (on integration's jaw and a
  // neutral expression) are not moved to it.
  const smplx::Model& m = model(false);
  const FaceFitter fitter(m);
  std::mt19937 rng(8);
  const Case c = make_case(m, rng);
  BodyParams neutral = c.truth;
  neutral.jaw_pose.setZero(), neutral.expression.setZero();
  const FaceFit cold = fitter.fit(neutral, c.camera, c.points);
  ASSERT_EQ(cold.status, FaceStatus::fitted);
  const FaceStart start{cold.jaw, cold.expression};
  const FaceFit warm = fitter.fit(neutral, c.camera, c.points, {}, &start);
  ASSERT_EQ(warm.status, FaceStatus::fitted);
  std::cout << "from neutral " << cold.iterations << " iterations, from the converged face " << warm.iterations << "\n";
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_LT((warm.expression - cold.expression).norm(), 0.02f * (1 + cold.expression.norm()));
  EXPECT_LT((warm.jaw - cold.jaw).norm(), 0.005f);
}

}  // namespace
}  // namespace vkm::host::face
