#pragma once
// Where frames come from: an image file, a folder of images (sorted by name),
// a video file or a webcam ("webcam" or "webcam:N"). Frames that fail to
// decode are reported and skipped; the run goes on.
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "host/io/usage_error.hpp"
#include <string>
#include <vector>

namespace vkm::host::io {

// A frame range that cannot be served (negative, inverted, or past the end
// of the input): a usage error, told with the input's frame count.
class FrameRangeError : public UsageError {
 public:
  using UsageError::UsageError;
};

struct Frame {
  int index = 0;       // frame number in the source
  std::string name;    // output file stem: image stem, or "<video stem>_<index>"
  cv::Mat image;       // BGR, 8-bit
  double seconds = -1; // videos: the frame's time, index / fps (a webcam: since its first frame); images: -1
};

class FrameSource {
 public:
  // Throws std::runtime_error with the path when the input cannot be opened,
  // FrameRangeError when [start_frame, end_frame] (end -1: to the end) is not
  // a range of its frames.
  FrameSource(const std::string& input, int start_frame = 0, int end_frame = -1);

  // Whether `input` names a webcam (webcam or webcam:N) rather than a path.
  static bool names_webcam(const std::string& input) { return input.rfind("webcam", 0) == 0; }

  // The next decodable frame, or nothing at the end.
  std::optional<Frame> next();
  bool is_video() const { return capture_.isOpened(); }
  int frame_count() const;  // -1 when unknown (webcam)
  double fps() const;
  const std::string& stem() const { return stem_; }
  int skipped() const { return skipped_; }
  const std::string& input() const { return input_; }
  // After next() returned nothing: why the frames ended before the range
  // did ("" when they did not: the range was served, or a webcam stopped).
  std::string ended_early(int frames_read) const;

 private:
  std::vector<std::filesystem::path> images_;
  cv::VideoCapture capture_;
  std::string input_, stem_;
  int next_ = 0, start_ = 0, end_ = -1, skipped_ = 0;
  bool webcam_ = false;
  std::optional<std::chrono::steady_clock::time_point> first_frame_;  // a webcam's
};

}  // namespace vkm::host::io
