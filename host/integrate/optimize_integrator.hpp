#pragma once
// FM-OPT: the body fitted to each person's 2D keypoints (fit/body_fitter.hpp),
// starting from copy-paste's result when the regression modules ran, from the
// mean pose otherwise. People given by boxes only (no keypoints) keep the
// copy-paste result.
#include <memory>

#include "host/fit/body_fitter.hpp"
#include "host/integrate/integrator.hpp"

namespace vkm::host::integrate {

class OptimizeIntegrator final : public Integrator {
 public:
  OptimizeIntegrator(const smplx::Model& model, const fit::FitOptions& options);
  void integrate(std::vector<PersonResult>& people, StageTimer& timer) override;

 private:
  fit::BodyFitter fitter_;
  fit::FitOptions options_;
};

}  // namespace vkm::host::integrate
