#pragma once
// FM-WI: copy-paste, then every arm whose hand was both regressed and
// detected (the detected hand keypoint 0, the wrist, with confidence above
// 0.3; from built-in detection or OpenPose JSON) moved toward that wrist by
// the wrist integration network, every arm of the frame in one batch (left
// arms mirrored). Arms without a detected wrist keep copy-paste's pose.
#include <memory>

#include "host/integrate/integrator.hpp"
#include "host/integrate/wrist_network.hpp"

namespace vkm::host::integrate {

class WristIntegrator final : public Integrator {
 public:
  WristIntegrator(Context& context, const smplx::Model& model, const std::string& weights);
  void integrate(std::vector<PersonResult>& people, StageTimer& timer) override;

 private:
  WristNetwork network_;
};

}  // namespace vkm::host::integrate
