#pragma once
// FM-OPT: the body fitted to each person's 2D keypoints (fit/body_fitter.hpp),
// starting from copy-paste's result when the regression modules ran, otherwise
// from the mean pose and with the arms down (fit/body_fitter.hpp; a tracked
// person's later frames: below). People given by boxes only (no keypoints) keep the
// copy-paste result.
// In a sequence, a tracked person without regression estimates starts from
// their own fit in the previous frame (a warm start): the pose prior then
// keeps the pose near the last frame's (the temporal term), the fit stays on
// the branch it was on (2D keypoints of a small person cannot tell facing the
// camera from facing away; per-frame fits without a start flip between
// them), and it converges in fewer iterations.
#include <memory>

#include "host/fit/body_fitter.hpp"
#include "host/integrate/integrator.hpp"
#include "host/track/track_memory.hpp"

namespace vkm::host::integrate {

class OptimizeIntegrator final : public Integrator {
 public:
  OptimizeIntegrator(const smplx::Model& model, const fit::FitOptions& options);
  void integrate(std::vector<PersonResult>& people, StageTimer& timer) override;

 private:
  struct LastFit {
    BodyParams params;
    Eigen::Vector3d camera;  // image space
  };
  fit::BodyFitter fitter_;
  fit::FitOptions options_;
  static constexpr double kForgetAfterFrames = 15;  // the tracker's default patience
  track::TrackMemory<LastFit> last_fit_{kForgetAfterFrames};  // the warm starts, by track id
  long frame_ = 0;  // integrate() calls so far
};

}  // namespace vkm::host::integrate
