// The weak-perspective camera conversions reproduce the reference
// (../shared/golden/frankmocap/camera.npz).
#include <gtest/gtest.h>

#include "host/regress/weak_perspective.hpp"
#include "host/regress/world_translation.hpp"
#include "tests/frankmocap_golden.hpp"

namespace vkm::host::regress {
namespace {

TEST(WeakPerspective, BodyAndHandConversionsReproduceTheReference) {
  formats::NpzFile g = test::frankmocap_golden("camera.npz");
  for (auto [prefix, model] : {std::pair{"body_", CameraModel::body}, std::pair{"hand_", CameraModel::hand}}) {
    const std::string p = prefix;
    for (std::size_t c = 0; c < 3; ++c) {
      Points pts(64, 3), want_b(64, 3), want_o(64, 3);
      for (int i = 0; i < 64 * 3; ++i) {
        pts.data()[i] = float(g.at(p + "points").values[c * 192 + i]);
        want_b.data()[i] = float(g.at(p + "bbox_coords").values[c * 192 + i]);
        want_o.data()[i] = float(g.at(p + "image_coords").values[c * 192 + i]);
      }
      Eigen::Vector3f cam = test::golden_row<3>(g.at(p + "camera"), c);
      Points b = camera_to_crop(pts, cam, model);
      EXPECT_LE((b - want_b).cwiseAbs().maxCoeff(), 1e-6f * (1 + want_b.cwiseAbs().maxCoeff())) << p << c;
      Eigen::Vector2d tl(g.at(p + "bbox_top_left").values[2 * c], g.at(p + "bbox_top_left").values[2 * c + 1]);
      Points o = crop_to_image(want_b, g.at(p + "bbox_scale_ratio").values[c], tl);
      EXPECT_LE((o - want_o).cwiseAbs().maxCoeff(), 1e-6f * (1 + want_o.cwiseAbs().maxCoeff())) << p << c;
    }
  }
}

TEST(WorldTranslation, InvertsThePinholeProjectionOfABodyAtOneDepth) {
  const PinholeCamera camera = pinhole_camera(640, 480, 0);
  EXPECT_NEAR(camera.focal_px, 320 / std::tan(M_PI / 6), 1e-9) << "60 degrees across the width";
  EXPECT_EQ(camera.principal, Eigen::Vector2d(320, 240));
  EXPECT_EQ(pinhole_camera(640, 480, 1000).focal_px, 1000);
  // Points at depth 0 in model space, the body at transl: the pinhole image
  // is exactly a weak perspective S p + T; world_translation finds transl.
  const Eigen::Vector3d transl(0.4, -0.2, 6.5);
  const Eigen::Vector2d p0(0.1, 0.3), p1(-0.2, -0.5);
  auto pinhole = [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(camera.focal_px * (p + transl.head<2>()) / transl.z() + camera.principal); };
  const double S = (pinhole(p0) - pinhole(p1)).norm() / (p0 - p1).norm();
  const Eigen::Vector2d T = pinhole(p0) - S * p0;
  EXPECT_LT((world_translation(S, T, 0.0, camera) - transl).norm(), 1e-9);
  // With the anchor at model depth 0.25, it (not the origin) is put at f / S.
  EXPECT_NEAR(world_translation(S, T, 0.25, camera).z() + 0.25, transl.z(), 1e-9);
  EXPECT_TRUE(world_translation(-S, T, 0.0, camera).array().isNaN().all()) << "a mirrored fit has no place in the world";
}

}  // namespace
}  // namespace vkm::host::regress
