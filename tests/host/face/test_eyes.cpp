// The eye fitter on synthetic eyes, per model: random head turns and eye
// poses rendered to iris offsets (the iris centre against the middle of the
// eye's corners) with 0.2 px noise are recovered; an iris in the middle of
// a frontal face's eye is an eye at rest, and so is the offset a turned head
// gives a resting iris; no irises or unconfident ones leave the eyes at rest
// and say so.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "host/face/eye_fitter.hpp"
#include "tests/host/face/face_test_models.hpp"

namespace vkm::host::face {
namespace {

using test_models::model;

// A body facing the camera (the image's y down: half a turn about x) with its
// head turned at random.
BodyParams facing_body(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  BodyParams b;
  b.global_orient = Eigen::Vector3f(3.14159265f, 0.f, 0.f);
  b.body_pose.segment<3>(3 * (smplx::kHead - 1)) = Eigen::Vector3f(u(rng), u(rng), 0.5f * u(rng));
  b.body_pose.segment<3>(3 * (smplx::kNeck - 1)) = Eigen::Vector3f(u(rng), u(rng), 0.f);
  return b;
}

// The detector's points for eyes whose irises sit `offsets` from the middle
// of the corners: corners at fixed places, irises 8 px across.
void observe(const std::array<Eigen::Vector2d, 2>& offsets, std::vector<Keypoint>& iris, std::vector<Keypoint>& mesh,
             std::mt19937& rng, double noise) {
  std::normal_distribution<double> n(0, noise);
  mesh.assign(kFaceMeshKeypoints, Keypoint{0, 0, 0.9f});
  iris.clear();
  const int corners[2][2] = {{33, 133}, {362, 263}};
  const Eigen::Vector2d middle[2] = {{400, 300}, {470, 302}};
  for (int k = 0; k < 2; ++k) {
    mesh[std::size_t(corners[k][0])] = {float(middle[k].x() - 15), float(middle[k].y()), 0.9f};
    mesh[std::size_t(corners[k][1])] = {float(middle[k].x() + 15), float(middle[k].y()), 0.9f};
    const Eigen::Vector2d c = middle[k] + offsets[std::size_t(k)] + Eigen::Vector2d(n(rng), n(rng));
    iris.push_back({float(c.x()), float(c.y()), 0.9f});
    for (const auto& [dx, dy] : {std::pair{4.0, 0.0}, {0.0, -4.0}, {-4.0, 0.0}, {0.0, 4.0}})
      iris.push_back({float(c.x() + dx), float(c.y() + dy), 0.9f});
  }
}

class EyeRecovery : public ::testing::TestWithParam<bool> {};

TEST_P(EyeRecovery, EyePosesComeBackFromIrisOffsets) {
  const smplx::Model& m = model(GetParam());
  const EyeFitter fitter(m);
  std::cout << (GetParam() ? "golden SMPL-X" : "default model") << ": eyeball radius " << fitter.eyeball_radius() * 1e3
            << " mm\n";
  EXPECT_GT(fitter.eyeball_radius(), 0.005);
  EXPECT_LT(fitter.eyeball_radius(), 0.03);
  const fit::Camera camera(4000, 320, 240);  // a close face: 4000 px per metre
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f);
  double worst = 0, total_error = 0;
  const int cases = 20;
  for (int c = 0; c < cases; ++c) {
    BodyParams truth = facing_body(rng);
    truth.reye_pose = Eigen::Vector3f(u(rng), u(rng), 0.f);
    truth.leye_pose = Eigen::Vector3f(u(rng), u(rng), 0.f);
    std::vector<Keypoint> iris, mesh;
    observe(fitter.iris_offsets(truth, camera), iris, mesh, rng, 0.2);
    BodyParams start = truth;
    start.reye_pose.setZero(), start.leye_pose.setZero();
    const EyeFit f = fitter.fit(start, camera, iris, mesh);
    ASSERT_EQ(f.status, EyeStatus::fitted);
    worst = std::max({worst, double((f.right - truth.reye_pose).norm()), double((f.left - truth.leye_pose).norm())});
    total_error += f.error_px / cases;
    EXPECT_EQ(f.right.z(), 0.f);  // no roll
  }
  std::cout << "  " << cases << " eye pairs, 0.2 px noise: worst eye " << worst << " rad, mean iris error " << total_error
            << " px\n";
  // The priors pull towards rest by (sigma / sigma_eye)^2-ish: a few hundredths.
  EXPECT_LT(worst, 0.08);
  EXPECT_LT(total_error, 0.4);
}

INSTANTIATE_TEST_SUITE_P(Models, EyeRecovery, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) { return info.param ? "golden" : "default"; });

TEST(EyeFitter, AnIrisInTheMiddleOfTheEyeIsAnEyeAtRest) {
  // A face straight at the camera: the resting iris, in front of the
  // corners' middle, is seen on it.
  const EyeFitter fitter(model(false));
  std::mt19937 rng(3);
  BodyParams body;
  body.global_orient = Eigen::Vector3f(3.14159265f, 0.f, 0.f);
  std::vector<Keypoint> iris, mesh;
  observe({Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}, iris, mesh, rng, 0.0);
  const EyeFit f = fitter.fit(body, fit::Camera(4000, 0, 0), iris, mesh);
  ASSERT_EQ(f.status, EyeStatus::fitted);
  EXPECT_LT(f.right.norm(), 1e-6);
  EXPECT_LT(f.left.norm(), 1e-6);
  // Turned about +y (the model's up, the image's down for a body facing the
  // camera), both eyes look towards the image's right: the irises move right.
  BodyParams turned = body;
  turned.body_pose.setZero();
  turned.reye_pose = turned.leye_pose = Eigen::Vector3f(0.f, 0.3f, 0.f);
  const auto offsets = fitter.iris_offsets(turned, fit::Camera(4000, 0, 0));
  for (const Eigen::Vector2d& o : offsets) {
    EXPECT_NEAR(o.x(), 4000 * fitter.eyeball_radius() * std::sin(0.3), 1e-6);
    EXPECT_LT(std::abs(o.y()), 1e-6 * o.x());
  }
}

TEST(EyeFitter, ATurnedHeadIsNotReadAsGaze) {
  // The head turned 0.3 rad towards the image's right, the eyes at rest: the
  // iris, 4 mm in front of the corners' middle, shows s a sin(0.3) to the
  // right of it. The fit finds the eyes at rest (read as gaze, that offset
  // would be a tenth of a radian).
  const EyeFitter fitter(model(false));
  BodyParams body;
  body.global_orient = Eigen::Vector3f(3.14159265f, 0.f, 0.f);
  body.body_pose.segment<3>(3 * (smplx::kHead - 1)) = Eigen::Vector3f(0.f, 0.3f, 0.f);
  const fit::Camera camera(4000, 0, 0);
  const auto rest = fitter.iris_offsets(body, camera);
  for (const Eigen::Vector2d& o : rest) {
    EXPECT_NEAR(o.x(), 4000 * EyeFitter::kIrisAhead * std::sin(0.3), 1e-6);
    EXPECT_NEAR(o.y(), 0, 1e-4);  // (float pi)
  }
  std::mt19937 rng(9);
  std::vector<Keypoint> iris, mesh;
  observe(rest, iris, mesh, rng, 0.0);
  const EyeFit f = fitter.fit(body, camera, iris, mesh);
  ASSERT_EQ(f.status, EyeStatus::fitted);
  EXPECT_LT(f.right.norm(), 1e-4);
  EXPECT_LT(f.left.norm(), 1e-4);
}

TEST(EyeFitter, NoOrUnconfidentIrisesLeaveTheEyesAtRest) {
  const EyeFitter fitter(model(false));
  std::mt19937 rng(5);
  const BodyParams body = facing_body(rng);
  std::vector<Keypoint> iris, mesh;
  observe({Eigen::Vector2d(3, 1), Eigen::Vector2d(3, 1)}, iris, mesh, rng, 0.0);
  EXPECT_EQ(fitter.fit(body, fit::Camera(4000, 0, 0), {}, mesh).status, EyeStatus::no_iris);
  EXPECT_EQ(fitter.fit(body, fit::Camera(4000, 0, 0), iris, {}).status, EyeStatus::no_eye_corners);
  for (Keypoint& k : iris) k.confidence = 0.1f;
  const EyeFit f = fitter.fit(body, fit::Camera(4000, 0, 0), iris, mesh);
  EXPECT_EQ(f.status, EyeStatus::no_iris);
  EXPECT_EQ(f.right, Eigen::Vector3f::Zero());
  // One eye confident: that eye alone is fitted.
  for (int i = 0; i < 5; ++i) iris[std::size_t(i)].confidence = 0.9f;
  const EyeFit one = fitter.fit(body, fit::Camera(4000, 0, 0), iris, mesh);
  EXPECT_EQ(one.status, EyeStatus::fitted);
  EXPECT_GT(one.right.norm(), 0.01f);
  EXPECT_EQ(one.left, Eigen::Vector3f::Zero());
}

}  // namespace
}  // namespace vkm::host::face
