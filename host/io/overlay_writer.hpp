#pragma once
// Pictures of the frames: DIR/overlay/<frame>.png, and for a video source also
// DIR/<video>.mp4 (opened at the first frame, at the source's rate, closed by
// finish(); until then it is DIR/<video>.partial.mp4). What is drawn is the painter's (render/: meshes or skeletons).
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <functional>
#include <string>

#include "host/io/frame_writer.hpp"

namespace vkm::host::io {

class FrameSource;

class OverlayWriter final : public FrameWriter {
 public:
  using Painter = std::function<cv::Mat(const FrameResult&)>;
  OverlayWriter(const std::string& out_dir, const FrameSource& source, Painter painter);
  void write(const FrameResult& frame) override;
  void finish() override;

 private:
  std::string dir_;
  const FrameSource& source_;
  Painter painter_;
  cv::VideoWriter video_;
  std::string video_path_;
};

}  // namespace vkm::host::io
