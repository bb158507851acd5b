// The weak-perspective camera conversions reproduce the reference
// (../shared/golden/frankmocap/camera.npz).
#include <gtest/gtest.h>

#include "host/regress/weak_perspective.hpp"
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

}  // namespace
}  // namespace vkm::host::regress
