#pragma once
// The arm-only optimisation that makes the wrist integration network's
// training targets (the paper's Appendix A2): the hand's 21 keypoints moved
// by a 2D translation, and the shoulder and elbow of that arm refitted to
// follow them with everything else held (Ceres, F_arm in costs.hpp, plus a
// weak pull toward the starting arm). Also the arm's 2D geometry the
// network's input is made from.
#include <Eigen/Dense>

#include <memory>

#include "host/body_params.hpp"
#include "smplx/model.hpp"
#include "smplx/parts.hpp"

namespace vkm::host::fit {

struct Rig;

// A weak-perspective camera in image form: image_xy = s * model_xy + (tx, ty).
using Camera = Eigen::Vector3d;

class ArmFitter {
 public:
  explicit ArmFitter(const smplx::Model& model);
  ~ArmFitter();

  // The 21 hand keypoints of one side in the image (OpenPose hand order).
  Eigen::Matrix<double, 21, 2> hand_points(const BodyParams& params, const Camera& camera, smplx::Side side) const;
  Eigen::Vector2d wrist(const BodyParams& params, const Camera& camera, smplx::Side side) const;
  // Shoulder to elbow plus elbow to wrist, model units (metres), for the body's shape.
  double arm_length(const BodyParams& params, smplx::Side side) const;

  // The body with that arm's shoulder and elbow fitted so that its hand
  // keypoints move by `shift` (image units); nothing else changes.
  BodyParams fit(const BodyParams& start, const Camera& camera, smplx::Side side, const Eigen::Vector2d& shift,
                 int iterations = 20) const;

 private:
  std::unique_ptr<Rig> rig_;
};

}  // namespace vkm::host::fit
