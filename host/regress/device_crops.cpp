#include "host/regress/device_crops.hpp"

#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm::host::regress {
namespace {

// Matches `Crop` in shaders/crop_resize.comp (std430).
struct CropRecord {
  int32_t canvas_x, canvas_y, canvas_w, canvas_h;
  int32_t valid_x0, valid_y0, valid_x1, valid_y1;
  uint32_t flip, swap_rb, pad0, pad1;
  float mean[4], inv_std[4];
};
static_assert(sizeof(CropRecord) == 80);

}  // namespace

CropWindow body_window(const BodyCrop& g, cv::Size image) {
  CropWindow w{cv::Rect(g.ul, g.br), cv::Rect(0, 0, image.width, image.height), false, true,
               {0.485f, 0.456f, 0.406f}, {0.229f, 0.224f, 0.225f}};
  return w;
}

CropWindow hand_window(const HandCrop& g) {
  const int side = std::max(g.processed.width, g.processed.height);
  CropWindow w{cv::Rect(g.processed.x, g.processed.y, side, side), g.processed, g.left, false,
               {0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}};
  return w;
}

void DeviceCropper::upload_frame(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3 || !bgr.isContinuous()) throw Error("DeviceCropper: frames must be continuous 8-bit BGR");
  const std::size_t bytes = bgr.total() * 3;
  if (!frame_ || frame_->bytes() < (bytes + 3) / 4 * 4) frame_ = std::make_unique<Tensor>(ctx_, (bytes + 3) / 4 * 4);
  frame_->write(bgr.data, bytes);
  size_ = bgr.size();
}

void DeviceCropper::crop(const std::vector<CropWindow>& crops, const Tensor& input) {
  if (!frame_) throw Error("DeviceCropper: no frame uploaded");
  if (crops.empty()) return;
  const std::size_t plane = std::size_t(kCropSize) * kCropSize;
  if (input.bytes() < 3 * crops.size() * plane * 4) throw Error("DeviceCropper: input tensor too small");
  std::vector<CropRecord> records;
  for (const CropWindow& w : crops) {
    CropRecord r{w.canvas.x, w.canvas.y, w.canvas.width, w.canvas.height, w.valid.x, w.valid.y,
                 w.valid.x + w.valid.width, w.valid.y + w.valid.height, w.flip ? 1u : 0u, w.rgb ? 1u : 0u, 0, 0,
                 {w.mean[0], w.mean[1], w.mean[2], 0}, {1 / w.stddev[0], 1 / w.stddev[1], 1 / w.stddev[2], 0}};
    records.push_back(r);
  }
  Tensor table = Tensor::from<CropRecord>(ctx_, records);
  struct Push {
    uint32_t width, height, count, size;
  } push{uint32_t(size_.width), uint32_t(size_.height), uint32_t(crops.size()), uint32_t(kCropSize)};
  Sequence seq(ctx_);
  const uint64_t invocations = crops.size() * plane;
  seq.dispatch(ctx_.kernel(shaders::id::crop_resize), {in(*frame_), in(table), out(input)}, push,
               {uint32_t((invocations + 63) / 64), 1, 1});
  seq.submit();
}

}  // namespace vkm::host::regress
