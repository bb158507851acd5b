#include "host/io/frame_source.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <stdexcept>

namespace vkm::host::io {
namespace {

bool is_image(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" || ext == ".tif" || ext == ".tiff" ||
         ext == ".webp";
}

// DICOM's signature: "DICM" after a 128-byte preamble. OpenCV hands such a
// file to GDCM whatever its name, and GDCM crashes on damaged ones (a
// libFuzzer find, tests/host/io/gdcm_decoder_crashes.png): a crash is not
// an exception, so such files are refused before the decoder sees them.
bool has_dicom_signature(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  char head[132] = {};
  return in.read(head, sizeof head) && std::string(head + 128, 4) == "DICM";
}

}  // namespace

FrameSource::FrameSource(const std::string& input, int start_frame, int end_frame)
    : input_(input), start_(start_frame), end_(end_frame) {
  namespace fs = std::filesystem;
  if (start_frame < 0) throw FrameRangeError(input + ": --start-frame " + std::to_string(start_frame) + " is negative");
  if (end_frame < -1)
    throw FrameRangeError(input + ": --end-frame " + std::to_string(end_frame) + " is negative (leave it out for the last frame)");
  if (end_frame >= 0 && end_frame < start_frame)
    throw FrameRangeError(input + ": the range " + std::to_string(start_frame) + ".." + std::to_string(end_frame) +
                          " is empty (--end-frame is before --start-frame)");
  if (names_webcam(input)) {
    int device = 0;
    if (input.size() > 6) {
      const std::string n = input.substr(6);
      if (n.size() < 2 || n[0] != ':' || n.size() > 4 || n.find_first_not_of("0123456789", 1) != std::string::npos)
        throw UsageError(input + ": a webcam is webcam or webcam:N (N a device number)");
      device = std::stoi(n.substr(1));
    }
    if (!capture_.open(device)) throw std::runtime_error(input + ": cannot open the webcam");
    stem_ = "webcam" + std::to_string(device);
    webcam_ = true;
  } else if (fs::is_directory(input)) {
    for (const auto& e : fs::directory_iterator(input))
      if (e.is_regular_file() && is_image(e.path())) images_.push_back(e.path());
    std::sort(images_.begin(), images_.end());
    if (images_.empty()) throw std::runtime_error(input + ": no images in this folder");
    stem_ = fs::path(input).filename().string();
  } else if (fs::is_regular_file(input)) {
    if (is_image(input)) {
      images_.push_back(input);
    } else {
      bool opened = false;
      try {
        opened = capture_.open(input);
      } catch (const cv::Exception&) {
        opened = false;
      }
      if (!opened) throw std::runtime_error(input + ": cannot open as an image or a video");
    }
    stem_ = fs::path(input).stem().string();
  } else {
    throw std::runtime_error(input + ": no such file, folder or webcam");
  }
  // Past the end: the input's frame count in the message (a video's as its header states it).
  const int available = capture_.isOpened() ? int(capture_.get(cv::CAP_PROP_FRAME_COUNT)) : int(images_.size());
  const bool counted = !capture_.isOpened() || (!names_webcam(input) && available > 0);
  if (counted && start_ >= available)
    throw FrameRangeError(input + ": --start-frame " + std::to_string(start_) + " is past the end: it has " +
                          std::to_string(available) + " frame(s), 0.." + std::to_string(available - 1));
  if (capture_.isOpened() && start_ > 0) capture_.set(cv::CAP_PROP_POS_FRAMES, start_);
  next_ = start_;
}

std::optional<Frame> FrameSource::next() {
  while (true) {
    if (end_ >= 0 && next_ > end_) return std::nullopt;
    Frame f;
    f.index = next_++;
    if (capture_.isOpened()) {
      // A decoder that throws on a damaged frame ends the video there (ended_early() tells).
      try {
        if (!capture_.read(f.image)) return std::nullopt;
      } catch (const cv::Exception& e) {
        std::cerr << "vkmocap: " << input_ << ": frame " << f.index << " cannot be decoded (" << e.err << ")\n";
        return std::nullopt;
      }
      char name[32];
      std::snprintf(name, sizeof name, "_%06d", f.index);
      f.name = stem_ + name;
      // A webcam's frames come when they come (and are read when the run is
      // ready for one): their time is the clock's.
      if (webcam_) {
        const auto now = std::chrono::steady_clock::now();
        if (!first_frame_) first_frame_ = now;
        f.seconds = std::chrono::duration<double>(now - *first_frame_).count();
      } else {
        f.seconds = f.index / fps();
      }
    } else {
      if (std::size_t(f.index) >= images_.size()) return std::nullopt;
      // OpenCV's decoders throw on some damaged files (a BMP header with an
      // impossible size): that is an undecodable image like any other.
      f.name = images_[f.index].stem().string();
      if (has_dicom_signature(images_[f.index])) {
        std::cerr << "vkmocap: skipping " << images_[f.index] << ": a DICOM file (not read: OpenCV's DICOM decoder is not safe on damaged files)\n";
        ++skipped_;
        continue;
      }
      try {
        f.image = cv::imread(images_[f.index].string(), cv::IMREAD_COLOR);
      } catch (const cv::Exception&) {
        f.image.release();
      }
      if (f.image.empty()) {
        std::cerr << "vkmocap: skipping " << images_[f.index] << ": cannot decode the image\n";
        ++skipped_;
        continue;
      }
    }
    return f;
  }
}

std::string FrameSource::ended_early(int frames_read) const {
  const int wanted = frame_count();
  if (names_webcam(input_) || wanted < 0) return "";
  const int got = frames_read + skipped_;
  if (got >= wanted) return "";
  return input_ + ": the input ended after " + std::to_string(got) + " of the " + std::to_string(wanted) +
         " frame(s) asked for (" + std::to_string(start_) + ".." + std::to_string(start_ + wanted - 1) + ")";
}

int FrameSource::frame_count() const {
  if (capture_.isOpened()) {
    int n = int(capture_.get(cv::CAP_PROP_FRAME_COUNT));
    if (n <= 0) return -1;
    int last = end_ >= 0 ? std::min(end_ + 1, n) : n;
    return std::max(last - start_, 0);
  }
  int last = end_ >= 0 ? std::min<int>(end_ + 1, int(images_.size())) : int(images_.size());
  return std::max(last - start_, 0);
}

double FrameSource::fps() const {
  double f = capture_.isOpened() ? capture_.get(cv::CAP_PROP_FPS) : 0;
  return f > 0 ? f : 25.0;
}

}  // namespace vkm::host::io
