#include "host/integrate/optimize_integrator.hpp"

#include "host/integrate/copy_paste_integrator.hpp"
#include "host/regress/weak_perspective.hpp"

namespace vkm::host::integrate {

OptimizeIntegrator::OptimizeIntegrator(const smplx::Model& model, const fit::FitOptions& options)
    : fitter_(model), options_(options) {}

void OptimizeIntegrator::integrate(std::vector<PersonResult>& people, StageTimer& timer) {
  paste_hands(people, timer);  // the start: copy-paste's body where the regression ran
  ScopedStage s(timer, "optimisation");
  ++frame_;
  last_fit_.forget_stale(double(frame_));
  for (PersonResult& r : people) {
    fit::FitInput in;
    in.keypoints = r.detection.keypoints;
    in.world = r.detection.world;
    if (in.keypoints.empty()) continue;  // boxes only: nothing to fit to
    const double ratio = r.body_crop.scale_ratio;
    const Eigen::Vector2d tl(r.body_crop.top_left.x, r.body_crop.top_left.y);
    if (r.estimates) {
      in.regressed = r.params;
      in.camera = regress::body_camera_in_image(r.body_camera, ratio, tl);
      in.left_hand_regressed = r.detection.left_hand.has_value();
      in.right_hand_regressed = r.detection.right_hand.has_value();
    } else if (const LastFit* last = last_fit_.find(r.detection.track_id)) {
      in.regressed = last->params;  // warm start
      in.camera = last->camera;
      in.warm_start = true;
    }
    const fit::FitResult fit = fitter_.fit(in, options_);
    r.params = fit.params;
    r.fit_error_px = fit.stage2_error_px;
    r.body_camera = regress::body_camera_from_image(fit.camera, ratio, tl);
    if (r.detection.track_id >= 0) last_fit_.seen(r.detection.track_id, double(frame_)) = {fit.params, fit.camera};
  }
}

}  // namespace vkm::host::integrate
