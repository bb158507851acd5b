#pragma once
// The wrist integration network H of the paper (FM-WI, Appendix A2): an MLP
// 8 -> 128 -> 256 -> 512 -> 256 -> 128 -> 6 (ReLU between layers) on the
// device that moves an arm toward where the hand module sees the hand,
// without iterating.
//   input  (8): the right arm's shoulder global orientation (3) and elbow
//               local rotation (3) after copy-paste, and d (2): the image
//               direction from the body's wrist to the target wrist, divided
//               by the arm's length in the image (s times its 3D length);
//   output (6): the change of those six values (the updated arm = input arm + output).
// The network sees every arm as the right arm of a body facing the camera:
//  - shoulder orientations are relative to an upright body facing the camera
//    (R_c = rotation by pi about x, the global orientation of such a body),
//    which keeps them away from the axis-angle wrap at pi;
//  - a body facing away (its forward axis pointing away from the camera) is
//    turned by pi about the camera's vertical axis first: under weak
//    perspective that only negates image x, so the query is the same one;
//  - left arms are mirrored (arm.hpp).
// Weights: `vkmocap wrist train`.
#include <Eigen/Dense>

#include <memory>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "host/fit/arm_fitter.hpp"
#include "host/integrate/arm.hpp"
#include "models/mlp.hpp"

namespace vkm::host::integrate {

inline const std::vector<uint32_t> kWristNetworkSizes = {8, 128, 256, 512, 256, 128, 6};

using WristInput = Eigen::Matrix<float, 8, 1>;
using WristOutput = Eigen::Matrix<float, 6, 1>;

// Which arm, and whether its body faces away from the camera.
struct ArmView {
  smplx::Side side;
  bool facing_away;
};
ArmView arm_view(const BodyParams& body, smplx::Side side);

// The network's input for an arm and a normalised image direction d.
WristInput encode_arm(const ArmPose& arm, const Eigen::Vector2d& d, const ArmView& view);
// The arm that an output (a change in the network's view) makes from the input arm.
ArmPose decode_arm(const ArmPose& input_arm, const WristOutput& output, const ArmView& view);
// The training target: the change from `from` to `to` in the network's view.
WristOutput arm_change(const ArmPose& from, const ArmPose& to, const ArmView& view);

struct WristQuery {
  BodyParams params;       // after copy-paste
  fit::Camera camera;      // image = s * model_xy + t, in the units of `target`
  smplx::Side side;
  Eigen::Vector2d target;  // where that wrist joint should be
};

class WristNetwork {
 public:
  // Throws naming the file when the weights are missing or not an 8 -> 6 MLP.
  WristNetwork(Context& context, const smplx::Model& model, const std::string& weights_path);
  WristNetwork(Context& context, const smplx::Model& model, const models::MlpWeights& weights);

  // d for a query: (target - wrist) / (s * arm length).
  Eigen::Vector2d direction(const WristQuery& query) const;
  // Every query's arm moved toward its target, all in one batch on the
  // device; each result is the query's body with that arm's shoulder, elbow
  // and wrist changed (the hand keeps its global rotation).
  std::vector<BodyParams> apply(const std::vector<WristQuery>& queries);
  const fit::ArmFitter& arms() const { return arms_; }
  const models::Mlp& mlp() const { return mlp_; }

 private:
  fit::ArmFitter arms_;
  models::Mlp mlp_;
};

}  // namespace vkm::host::integrate
