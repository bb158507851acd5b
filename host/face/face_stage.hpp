#pragma once
// The face stage, after integration: every person with face points (OpenPose
// JSON, or built-in detection) gets jaw_pose, expression and the head's
// rotation from the face fitter, in every integration mode (the paper copies
// its face module's jaw and expression into SMPL-X; the optimiser's own jaw
// is the starting point here). People without usable face points keep what
// integration gave; PersonResult::face says which happened. Where the face
// was fitted and the detector gave irises, the eye fitter turns the eyes
// (leye_pose, reye_pose) toward them; elsewhere the eyes stay at rest.
#include <vector>

#include "host/face/eye_fitter.hpp"
#include "host/face/face_fitter.hpp"
#include "host/frame_result.hpp"
#include "host/stage_timer.hpp"

namespace vkm::host::face {

class FaceStage {
 public:
  // `mesh`: MediaPipe's canonical face mesh (registered onto the model here), or none.
  explicit FaceStage(const smplx::Model& model, const formats::CanonicalFaceMesh* mesh = nullptr, FaceFitOptions options = {});
  void fit(std::vector<PersonResult>& people, StageTimer& timer) const;

 private:
  FaceFitter fitter_;
  EyeFitter eyes_;
};

}  // namespace vkm::host::face
