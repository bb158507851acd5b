#include "host/io/overlay_writer.hpp"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "host/io/frame_source.hpp"

namespace vkm::host::io {

OverlayWriter::OverlayWriter(const std::string& out_dir, const FrameSource& source, Painter painter)
    : dir_(out_dir), source_(source), painter_(std::move(painter)) {
  std::filesystem::create_directories(std::filesystem::path(dir_) / "overlay");
}

void OverlayWriter::write(const FrameResult& frame) {
  namespace fs = std::filesystem;
  const cv::Mat picture = painter_(frame);
  cv::imwrite((fs::path(dir_) / "overlay" / (frame.name + ".png")).string(), picture);
  if (!source_.is_video()) return;
  if (!video_.isOpened())
    video_.open((fs::path(dir_) / (source_.stem() + ".mp4")).string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                source_.fps(), picture.size());
  if (video_.isOpened()) video_.write(picture);
}

void OverlayWriter::finish() { video_.release(); }

}  // namespace vkm::host::io
