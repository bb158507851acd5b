#pragma once
// The regression step: every person's body crop through FrankMocap's body
// module in one batch, then every hand crop (both hands of every person)
// through the hand module in one batch. It returns raw estimates only
// (PersonResult::estimates, body_camera); integration is the next stage's.
#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "host/frame_result.hpp"
#include "host/regress/device_crops.hpp"
#include "host/stage_timer.hpp"
#include "models/regressors.hpp"

namespace vkm::host::regress {

struct RegressionFiles {
  std::string body_checkpoint, hand_checkpoint, hand_mean;
};

class Regression {
 public:
  // Throws with a message naming the missing file, what it is for and where to get it.
  Regression(Context& context, const RegressionFiles& files);
  // The same checks alone, before any file is read.
  static void check_files(const RegressionFiles& files);
  ~Regression();

  // Uploads the frame and runs the body module on every person: sets
  // estimates (body only) and body_camera.
  void bodies(const cv::Mat& image, std::vector<PersonResult>& people, StageTimer& timer);
  // The hand module on every hand box of the frame `bodies` uploaded: sets
  // estimates->left / right (left hands un-mirrored).
  void hands(cv::Size image_size, std::vector<PersonResult>& people, StageTimer& timer);

 private:
  std::unique_ptr<models::BodyRegressor> body_;
  std::unique_ptr<models::HandRegressor> hand_;
  DeviceCropper cropper_;  // every crop of a frame on the device, in one dispatch per network
};

// Throws unless `path` names a file: "missing WHAT (WHERE)" or "PATH: no such file; ...".
// One hand network output row ([camera 3, pose 48, betas 10]) as a
// HandEstimate, un-mirrored for left hands as the reference does (the crop
// geometry is left for the caller).
HandEstimate hand_estimate_from_output(const models::RowMatrixF& out, Eigen::Index row, bool left);

void require_file(const std::string& path, const std::string& what, const std::string& where);

}  // namespace vkm::host::regress
