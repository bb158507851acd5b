#pragma once
// FM-WI: copy-paste, then every arm whose hand was regressed moved toward its
// hand's wrist by the wrist integration network, every arm of the frame in one
// batch (left arms mirrored). The target (WristTarget) is the detected wrist
// (hand keypoint 0 with confidence above 0.3, from built-in detection or
// OpenPose JSON) or the hand module's own wrist (regress/hand_wrist.hpp:
// where its crop camera puts it, as the paper; also what FrankMocap bbox
// JSON inputs get). Arms without a target keep copy-paste's pose.
#include <memory>

#include "host/integrate/integrator.hpp"
#include "host/integrate/wrist_network.hpp"

namespace vkm::host::integrate {

class WristIntegrator final : public Integrator {
 public:
  WristIntegrator(Context& context, const smplx::Model& model, const std::string& weights, WristTarget target);
  void integrate(std::vector<PersonResult>& people, StageTimer& timer) override;

 private:
  const smplx::Model& model_;
  WristNetwork network_;
  WristTarget target_;
};

}  // namespace vkm::host::integrate
