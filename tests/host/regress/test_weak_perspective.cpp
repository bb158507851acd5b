// The weak-perspective camera conversions reproduce the reference
// (../shared/golden/frankmocap/camera.npz).
#include <gtest/gtest.h>

#include "host/regress/weak_perspective.hpp"
#include "models/formats/npz.hpp"
#include "tests/golden.hpp"

namespace vkm::host::regress {
namespace {

formats::NpzFile golden(const char* name) { return formats::read_npz((test::golden_dir() / "frankmocap" / name).string()); }

template <int N>
Eigen::Matrix<float, N, 1> vec(const formats::NpyArray& a, std::size_t row, std::size_t offset = 0) {
  const std::size_t cols = a.size() / a.dim(0);
  Eigen::Matrix<float, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = float(a.values[row * cols + offset + i]);
  return v;
}

TEST(WeakPerspective, BodyAndHandConversionsReproduceTheReference) {
  formats::NpzFile g = golden("camera.npz");
  for (auto [prefix, model] : {std::pair{"body_", CameraModel::body}, std::pair{"hand_", CameraModel::hand}}) {
    const std::string p = prefix;
    for (std::size_t c = 0; c < 3; ++c) {
      Points pts(64, 3), want_b(64, 3), want_o(64, 3);
      for (int i = 0; i < 64 * 3; ++i) {
        pts.data()[i] = float(g.at(p + "points").values[c * 192 + i]);
        want_b.data()[i] = float(g.at(p + "bbox_coords").values[c * 192 + i]);
        want_o.data()[i] = float(g.at(p + "image_coords").values[c * 192 + i]);
      }
      Eigen::Vector3f cam = vec<3>(g.at(p + "camera"), c);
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
