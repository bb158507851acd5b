#pragma once
// The crops of a frame made on the device, all boxes in one dispatch
// (shaders/crop_resize.comp): the frame is uploaded once, and each crop is
// sampled, rounded to 8 bits, normalised and written straight into a
// regressor's [3][N][224][224] input. Same geometry as host/regress/crops.hpp; the
// values agree with the host's (OpenCV) crops to within one 8-bit step.
#include <opencv2/core.hpp>

#include <vector>

#include "compute/context.hpp"
#include "compute/tensor.hpp"
#include "host/regress/crops.hpp"

namespace vkm::host::regress {

struct CropWindow {
  cv::Rect canvas;  // the square (or nearly) that is resized to 224 x 224, in frame pixels
  cv::Rect valid;   // frame pixels that are copied; the rest of the canvas is zero
  bool flip = false, rgb = false;
  float mean[3], stddev[3];
};

CropWindow body_window(const BodyCrop& geometry, cv::Size image);
CropWindow hand_window(const HandCrop& geometry);

class DeviceCropper {
 public:
  explicit DeviceCropper(Context& context) : ctx_(context) {}
  void upload_frame(const cv::Mat& bgr);
  // Crop i goes to batch slot i of `input` ([3][crops.size()][224][224]).
  void crop(const std::vector<CropWindow>& crops, const Tensor& input);

 private:
  Context& ctx_;
  std::unique_ptr<Tensor> frame_;
  cv::Size size_;
};

}  // namespace vkm::host::regress
