#pragma once
// One frame through the system (FM-CP): boxes -> crops -> body and hand
// regression (every person's body and both hands batched) -> copy-paste
// integration -> SMPL-X -> projection to the image.
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "host/body_fitter.hpp"
#include "host/copy_paste.hpp"
#include "host/crops.hpp"
#include "host/device_crops.hpp"
#include "host/detections_json.hpp"
#include "models/regressors.hpp"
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
  // Integration: FrankMocap's copy-paste, or optimisation (FM-OPT) fitting the
  // whole body to the 2D keypoints; without checkpoints `optimize` starts
  // from the mean pose.
  enum class Integration { copy_paste, optimize } integration = Integration::copy_paste;
  FitOptions fit;
};

struct PersonResult {
  PersonDetection detection;
  BodyCrop body_crop;  // geometry (the pixels are made on the device)
  Eigen::Vector3f body_camera;  // (s, tx, ty) in crop terms
  CopyPasteResult params;
  smplx::RowMatrix<float> vertices;   // V x 3, image coordinates (x, y pixels; z relative depth)
  smplx::RowMatrix<float> joints_3d;  // OpenPose order (118), model space (metres, camera-aligned)
  smplx::RowMatrix<float> joints_2d;  // OpenPose order, image pixels
  double fit_error_px = -1;           // optimisation: mean 2D keypoint error after the fit (-1: not fitted)
  double image_scale = 0;             // pixels per model unit in the original image
  Eigen::Vector2d image_translation;  // image position of the model origin
};

// Wall-clock time per stage, accumulated over frames.
class StageTimer {
 public:
  void add(const std::string& stage, double ms) {
    if (!totals_.count(stage)) order_.push_back(stage);
    totals_[stage] += ms;
    last_[stage] = ms;
  }
  const std::vector<std::string>& stages() const { return order_; }
  double total(const std::string& s) const { return totals_.count(s) ? totals_.at(s) : 0; }
  double last(const std::string& s) const { return last_.count(s) ? last_.at(s) : 0; }

 private:
  std::vector<std::string> order_;
  std::map<std::string, double> totals_, last_;
};

class ScopedStage {
 public:
  ScopedStage(StageTimer& timer, std::string stage) : timer_(timer), stage_(std::move(stage)) {}
  ~ScopedStage() {
    timer_.add(stage_, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count());
  }

 private:
  StageTimer& timer_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

class Pipeline {
 public:
  // Throws with a message naming the missing file, what it is for and where to get it.
  Pipeline(Context& context, const PipelineFiles& files, PipelineOptions options = {});

  std::vector<PersonResult> process(const cv::Mat& image, std::vector<PersonDetection> people, StageTimer& timer);
  const smplx::ModelData<float>& model() const { return model_f_; }

 private:
  Context& ctx_;
  smplx::Model model_;
  smplx::ModelData<float> model_f_;
  std::unique_ptr<models::BodyRegressor> body_;
  std::unique_ptr<models::HandRegressor> hand_;
  DeviceCropper cropper_;  // every crop of a frame on the device, in one dispatch per network
  PipelineOptions options_;
  std::unique_ptr<BodyFitter> fitter_;

  bool has_regressors() const { return body_ != nullptr; }
  void regress(const cv::Mat& image, std::vector<PersonResult>& results, StageTimer& timer);
  void optimise(std::vector<PersonResult>& results, bool regressed, StageTimer& timer) const;

  smplx::Output<float> skin(const std::vector<PersonResult>& people, bool with_hands) const;
  void project(PersonResult& person, const smplx::Output<float>& out, int b) const;
};

}  // namespace vkm::host
