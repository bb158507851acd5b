#include "host/io/overlay_writer.hpp"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "host/io/atomic_file.hpp"
#include "host/io/frame_source.hpp"

namespace vkm::host::io {

OverlayWriter::OverlayWriter(const std::string& out_dir, const FrameSource& source, Painter painter)
    : dir_(out_dir), source_(source), painter_(std::move(painter)) {
  std::filesystem::create_directories(std::filesystem::path(dir_) / "overlay");
}

void OverlayWriter::write(const FrameResult& frame) {
  namespace fs = std::filesystem;
  const cv::Mat picture = painter_(frame);
  const std::string png = (fs::path(dir_) / "overlay" / (frame.name + ".png")).string();
  if (!cv::imwrite(partial_path(png), picture)) throw std::runtime_error(png + ": cannot write");
  commit(png);
  if (!source_.is_video()) return;
  if (!video_.isOpened()) {
    video_path_ = (fs::path(dir_) / (source_.stem() + ".mp4")).string();
    // H.264 (what browsers and phones play) where OpenCV's FFmpeg has an
    // encoder for it, else MPEG-4 Part 2, which every FFmpeg build can write.
    const double fps = source_.fps() > 0 ? source_.fps() : 30.0;
    video_.open(partial_path(video_path_), cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, picture.size());
    if (!video_.isOpened()) {
      std::cerr << "vkmocap: note: no H.264 encoder in this OpenCV/FFmpeg; " << video_path_
                << " is MPEG-4 Part 2 (mp4v), which browsers may not play\n";
      video_.open(partial_path(video_path_), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, picture.size());
    }
  }
  if (video_.isOpened()) video_.write(picture);
}

void OverlayWriter::finish() {
  if (!video_.isOpened()) return;
  video_.release();  // writes the MP4's index
  commit(video_path_);
}

}  // namespace vkm::host::io
