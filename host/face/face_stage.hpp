#pragma once
// The face stage, after integration: every person with face points (OpenPose
// JSON, or built-in detection) gets jaw_pose, expression and the head's
// rotation from the face fitter, in every integration mode (the paper copies
// its face module's jaw and expression into SMPL-X; the optimiser's own jaw
// is the starting point here). People without usable face points keep what
// integration gave; PersonResult::face says which happened. Where the face
// was fitted and the detector gave irises, the eye fitter turns the eyes
// (leye_pose, reye_pose) toward them; elsewhere the eyes stay at rest.
// In a sequence (people with a track id) each track's last fitted face is
// kept: the next frame's fit starts from its jaw and expression (the priors
// stay on integration's jaw and a neutral expression), and a frame where the
// track's face cannot be fitted (turned away, occluded) keeps it for up to
// kKeepFrames frames, saying so, rather than falling back to the neutral
// face. Every frame of a sequence is one call, empty ones included (they
// age the kept faces).
#include <map>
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
  // One frame's people (a lone image, or the next frame of a sequence).
  void fit(std::vector<PersonResult>& people, StageTimer& timer);

  static constexpr int kKeepFrames = 15;  // half a second at 30 frames/s

 private:
  struct TrackFace {
    Eigen::Vector3f jaw, leye, reye;
    Eigen::Matrix<float, 10, 1> expression;
    int last_frame = 0;  // the frame it was fitted in
  };
  FaceFitter fitter_;
  EyeFitter eyes_;
  std::map<int, TrackFace> tracks_;  // by track id
  int frame_ = 0;                    // calls of fit()
};

}  // namespace vkm::host::face
