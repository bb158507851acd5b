#include "host/integrate/wrist_integrator.hpp"

#include "host/integrate/copy_paste_integrator.hpp"
#include "host/regress/hand_wrist.hpp"
#include "host/regress/weak_perspective.hpp"

namespace vkm::host::integrate {

WristIntegrator::WristIntegrator(Context& ctx, const smplx::Model& model, const std::string& weights, WristTarget target)
    : model_(model), network_(ctx, model, weights), target_(target) {}

void WristIntegrator::integrate(std::vector<PersonResult>& people, StageTimer& timer) {
  paste_hands(people, timer);  // the start: copy-paste's body where the regression ran
  ScopedStage s(timer, "wrist network");
  struct Arm {
    std::size_t person;
    smplx::Side side;
  };
  std::vector<Arm> arms;
  std::vector<WristQuery> queries;
  for (std::size_t i = 0; i < people.size(); ++i) {
    const PersonResult& p = people[i];
    if (!p.estimates) continue;
    const Eigen::Vector3d camera = regress::body_camera_in_image(
        p.body_camera, p.body_crop.scale_ratio, Eigen::Vector2d(p.body_crop.top_left.x, p.body_crop.top_left.y));
    for (smplx::Side side : {smplx::Side::right, smplx::Side::left}) {
      const bool left = side == smplx::Side::left;
      const std::optional<HandEstimate>& hand = left ? p.estimates->left : p.estimates->right;
      if (!hand) continue;  // no hand module estimate
      const std::size_t wrist = left ? kLeftHandFirst : kRightHandFirst;
      const bool detected = p.detection.keypoints.size() > wrist && p.detection.keypoints[wrist].confidence > 0.3f;
      Eigen::Vector2d target;
      if (detected && target_ != WristTarget::hand_module)
        target = Eigen::Vector2d(p.detection.keypoints[wrist].x, p.detection.keypoints[wrist].y);
      else if (target_ != WristTarget::keypoints && hand->crop_scale_ratio > 0)
        target = regress::hand_wrist_in_image(model_, *hand, left);
      else
        continue;
      arms.push_back({i, side});
      queries.push_back({p.params, camera, side, target});
    }
  }
  if (queries.empty()) return;
  // The two arms of a person are independent chains below the collars: each
  // result's own arm is copied back.
  std::vector<BodyParams> moved = network_.apply(queries);
  for (std::size_t a = 0; a < arms.size(); ++a) {
    BodyParams& target = people[arms[a].person].params;
    const ArmJoints j = arm_joints(arms[a].side);
    for (int joint : {j.shoulder, j.elbow, j.wrist})
      target.body_pose.segment<3>(3 * (joint - 1)) = moved[a].body_pose.segment<3>(3 * (joint - 1));
    target.body_pose_72.segment<63>(3) = target.body_pose;
    (arms[a].side == smplx::Side::left ? target.left_wrist_local : target.right_wrist_local) =
        arms[a].side == smplx::Side::left ? moved[a].left_wrist_local : moved[a].right_wrist_local;
  }
}

}  // namespace vkm::host::integrate
