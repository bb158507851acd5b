#include "host/regress/hand_wrist.hpp"

#include <algorithm>

#include "smplx/forward.hpp"

namespace vkm::host::regress {
namespace {

// Rest position of joint j for the given betas: its row of the joint
// regressor applied to the shaped template (only the vertices it weighs).
Eigen::Vector3d rest_joint(const smplx::Model& model, int j, const Eigen::VectorXd& betas) {
  Eigen::Vector3d joint = Eigen::Vector3d::Zero();
  for (smplx::Model::Sparse::InnerIterator it(model.joint_regressor, j); it; ++it) {
    const Eigen::Index v = it.col();
    Eigen::Vector3d shaped = model.v_template.row(v).transpose();
    for (Eigen::Index k = 0; k < betas.size(); ++k)
      for (int c = 0; c < 3; ++c) shaped[c] += model.shapedirs(3 * v + c, k) * betas[k];
    joint += it.value() * shaped;
  }
  return joint;
}

}  // namespace

Eigen::Vector2d hand_wrist_in_image(const smplx::Model& model, const HandEstimate& hand, bool left) {
  // Back into the network's (right-hand) space: y, z of the rotation and tx negate.
  Eigen::Vector3d rotation = hand.global_orient.cast<double>();
  Eigen::Vector3d camera = hand.camera.cast<double>();
  if (left) rotation[1] = -rotation[1], rotation[2] = -rotation[2], camera[1] = -camera[1];
  const Eigen::Index nb = std::min<Eigen::Index>(hand.betas.size(), model.num_betas());
  const Eigen::VectorXd betas = hand.betas.head(nb).cast<double>();
  const Eigen::Vector3d bone = rest_joint(model, smplx::kRightHandFirst, betas) - rest_joint(model, smplx::kRightWrist, betas);
  const Eigen::Vector3d p = -(smplx::rodrigues<double>(rotation) * bone);
  Eigen::Vector2d crop = 112.0 * camera[0] * (p.head<2>() + camera.tail<2>());  // about the crop's centre
  if (left) crop.x() = -crop.x();  // the crop was mirrored about its centre
  const double ratio = hand.crop_scale_ratio;
  return crop / ratio + hand.crop_top_left + Eigen::Vector2d::Constant(112.0 / ratio);
}

}  // namespace vkm::host::regress
