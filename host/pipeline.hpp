#pragma once
// One frame through the system: people (boxes, keypoints) -> tracking
// (track/, sequences only) -> crops -> regression (every body, then every hand
// of the frame, batched) -> integration (copy-paste, optimisation, wrist
// network: integrate/) -> the face (face/) -> smoothing (smooth/, sequences
// only) -> SMPL-X skinning -> projection to the image. The stages live in their folders; this class only
// composes them in that order.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "host/face/face_stage.hpp"
#include "host/frame_result.hpp"
#include "host/integrate/integrator.hpp"
#include "host/regress/regression.hpp"
#include "host/regress/world_translation.hpp"
#include "host/smooth/motion_smoother.hpp"
#include "host/stage_timer.hpp"
#include "host/track/tracker.hpp"
#include "smplx/forward.hpp"
#include "smplx/model.hpp"

namespace vkm::host {

struct PipelineFiles {
  std::string smplx_model, body_checkpoint, hand_checkpoint, hand_mean;
  // MediaPipe's canonical face mesh (models/formats/face_geometry.hpp): the
  // face stage maps it onto the model and fits the detector's 468 face-mesh
  // points; empty: OpenPose's 70 face points only.
  std::string face_mesh;
};

struct PipelineOptions {
  // The paper's fast mode: hand boxes from the body estimate's projected hand
  // joints, for people whose hand boxes were not given.
  bool fast = false;
  // integrate::integrator_names(): copy-paste (FM-CP) or optimize (FM-OPT; without
  // checkpoints it starts from the mean pose and with the arms down, fit/body_fitter.hpp).
  std::string integration = "copy-paste";
  integrate::IntegrationOptions integration_options;
  // The face stage (jaw, expression and head from the face points) after integration.
  bool face = true;
  // Sequences (videos, webcams, folders of frames): people tracked across
  // frames, and their motion smoothed per track.
  track::TrackerOptions tracking;
  smooth::SmoothLevel smooth = smooth::SmoothLevel::light;
  // The One-Euro filter's minimum cut-off (Hz) and speed coefficient instead
  // of the level's (when > 0 and >= 0).
  double smooth_cutoff = 0, smooth_beta = -1;
  // The pinhole camera behind `transl`: focal length in pixels (<= 0: a 60-degree horizontal field of view).
  double focal_px = 0;
};

// Where a frame sits in a sequence; a lone image has none.
struct SequenceTime {
  double seconds = 0;  // the frame's time from the sequence's start
};

class Pipeline {
 public:
  // Throws with a message naming the missing file, what it is for and where to get it.
  Pipeline(Context& context, const PipelineFiles& files, PipelineOptions options = {});
  ~Pipeline();

  // With `time`, the frame is the next of a sequence: tracked and smoothed.
  std::vector<PersonResult> process(const cv::Mat& image, std::vector<PersonDetection> people, StageTimer& timer,
                                    std::optional<SequenceTime> time = std::nullopt);
  // process() in two halves, for a smoother that needs later frames first
  // (smooth/window_smoother.hpp): everything up to the parameters (tracked
  // with `time`, not smoothed), then the posed model in the image.
  std::vector<PersonResult> estimate(const cv::Mat& image, std::vector<PersonDetection> people, StageTimer& timer,
                                     std::optional<SequenceTime> time = std::nullopt);
  // estimate() in two halves, for a stage between tracking and the crops
  // (smooth/keypoint_window.hpp): the tracking stage (every person a
  // track_id, in id order), then the rest on the tracked people.
  void track(std::vector<PersonDetection>& people, StageTimer& timer);
  std::vector<PersonResult> estimate_tracked(const cv::Mat& image, const std::vector<PersonDetection>& people,
                                             StageTimer& timer, std::optional<SequenceTime> time);
  void pose(std::vector<PersonResult>& people, cv::Size image_size, StageTimer& timer) const;
  const smplx::ModelData<float>& model() const { return model_f_; }
  // The model's points in OpenPose order (118 x 3, model space, as joints_3d)
  // for each parameter set: what the per-track file re-poses with one shape.
  std::vector<smplx::RowMatrix<float>> openpose_joints(const std::vector<BodyParams>& params) const;

 private:
  smplx::Model model_;
  smplx::ModelData<float> model_f_;
  PipelineOptions options_;
  std::unique_ptr<regress::Regression> regression_;  // none when the integration runs without it
  std::unique_ptr<integrate::Integrator> integrator_;
  std::unique_ptr<face::FaceStage> face_;  // none with PipelineOptions::face off
  track::Tracker tracker_;
  std::unique_ptr<smooth::MotionSmoother> smoother_;  // none with SmoothLevel::none

  void fast_hand_boxes(std::vector<PersonResult>& people, StageTimer& timer) const;
  smplx::Output<float> skin(const std::vector<PersonResult>& people, bool with_hands) const;
  void project(PersonResult& person, const smplx::Output<float>& out, int b, const regress::PinholeCamera& camera) const;
};

}  // namespace vkm::host
