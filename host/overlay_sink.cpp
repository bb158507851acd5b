#include "host/overlay_sink.hpp"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "host/frame_source.hpp"

namespace vkm::host {

OverlaySink::OverlaySink(const std::string& out_dir, const FrameSource& source) : dir_(out_dir), source_(source) {
  std::filesystem::create_directories(std::filesystem::path(dir_) / "overlay");
}

void OverlaySink::write(const std::string& frame_name, const cv::Mat& picture) {
  namespace fs = std::filesystem;
  cv::imwrite((fs::path(dir_) / "overlay" / (frame_name + ".png")).string(), picture);
  if (!source_.is_video()) return;
  if (!video_.isOpened())
    video_.open((fs::path(dir_) / (source_.stem() + ".mp4")).string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                source_.fps(), picture.size());
  if (video_.isOpened()) video_.write(picture);
}

}  // namespace vkm::host
