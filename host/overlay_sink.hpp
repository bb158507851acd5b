#pragma once
// Where the drawn frames go: DIR/overlay/<frame>.png, and for a video source
// also DIR/<video>.mp4 (opened at the first frame, at the source's rate).
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <string>

namespace vkm::host {

class FrameSource;

class OverlaySink {
 public:
  OverlaySink(const std::string& out_dir, const FrameSource& source);
  void write(const std::string& frame_name, const cv::Mat& picture);

 private:
  std::string dir_;
  const FrameSource& source_;
  cv::VideoWriter video_;
};

}  // namespace vkm::host
