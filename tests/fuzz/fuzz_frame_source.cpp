// The image and video path up to the point where OpenCV hands over a frame:
// the input as an image file (the first byte picks the extension, so the
// decoder is chosen by name as a user's file would be) or as a video
// container, opened through FrameSource with a frame range, and up to three
// frames read. OpenCV's decoders are not instrumented; vkmocap's side of the
// path (range checks, frame counts, skipping undecodable frames) is.
#include <opencv2/core/utils/logger.hpp>

#include <stdexcept>

#include "host/io/frame_source.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = (cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT), true);
  (void)quiet;
  if (size < 2) return 0;
  static const char* const kSuffixes[] = {".png", ".jpg", ".bmp", ".webp", ".tif", ".avi", ".mp4", ".mkv"};
  const char* suffix = kSuffixes[data[0] % 8];
  const int start = data[1] % 4;
  const std::string& path = vkm::fuzz::as_file(data + 2, size - 2, suffix);
  try {
    vkm::host::io::FrameSource source(path, start, start + 2);
    int read = 0;
    while (auto frame = source.next()) {
      if (frame->image.empty() || frame->image.type() != CV_8UC3) __builtin_trap();  // a frame handed over must be BGR
      ++read;
    }
    (void)source.ended_early(read);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
