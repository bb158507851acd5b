#pragma once
// One frame through the system: people (boxes, keypoints) -> crops ->
// regression (every body, then every hand of the frame, batched) ->
// integration (copy-paste, optimisation, wrist network: integrate/) -> the
// face (face/) -> SMPL-X skinning ->
// projection to the image. The stages live in their folders; this class only
// composes them in that order.
#include <memory>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "host/face/face_stage.hpp"
#include "host/frame_result.hpp"
#include "host/integrate/integrator.hpp"
#include "host/regress/regression.hpp"
#include "host/stage_timer.hpp"
#include "smplx/forward.hpp"
#include "smplx/model.hpp"

namespace vkm::host {

struct PipelineFiles {
  std::string smplx_model, body_checkpoint, hand_checkpoint, hand_mean;
};

struct PipelineOptions {
  // The paper's fast mode: hand boxes from the body estimate's projected hand
  // joints, for people whose hand boxes were not given.
  bool fast = false;
  // integrate::integrator_names(): copy-paste (FM-CP) or optimize (FM-OPT; without
  // checkpoints it starts from the mean pose).
  std::string integration = "copy-paste";
  integrate::IntegrationOptions integration_options;
  // The face stage (jaw, expression and head from the face points) after integration.
  bool face = true;
};

class Pipeline {
 public:
  // Throws with a message naming the missing file, what it is for and where to get it.
  Pipeline(Context& context, const PipelineFiles& files, PipelineOptions options = {});
  ~Pipeline();

  std::vector<PersonResult> process(const cv::Mat& image, std::vector<PersonDetection> people, StageTimer& timer);
  const smplx::ModelData<float>& model() const { return model_f_; }

 private:
  smplx::Model model_;
  smplx::ModelData<float> model_f_;
  PipelineOptions options_;
  std::unique_ptr<regress::Regression> regression_;  // none when the integration runs without it
  std::unique_ptr<integrate::Integrator> integrator_;
  std::unique_ptr<face::FaceStage> face_;  // none with PipelineOptions::face off

  void fast_hand_boxes(std::vector<PersonResult>& people, StageTimer& timer) const;
  smplx::Output<float> skin(const std::vector<PersonResult>& people, bool with_hands) const;
  void project(PersonResult& person, const smplx::Output<float>& out, int b) const;
};

}  // namespace vkm::host
