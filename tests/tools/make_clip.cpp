// Test inputs cut from a longer video: `make_clip VIDEO FIRST COUNT OUT`
// writes frames FIRST .. FIRST+COUNT-1 as OUT.avi (Motion JPEG, OpenCV's own
// writer: no codec library needed) or, when OUT is a folder, as PNG files in
// it (a folder of frames). Exit 1 with a message when the frames are not there.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: make_clip VIDEO FIRST COUNT OUT(.avi | folder/)\n");
    return 2;
  }
  const std::string input = argv[1], out = argv[4];
  const int first = std::stoi(argv[2]), count = std::stoi(argv[3]);
  cv::VideoCapture capture(input);
  if (!capture.isOpened()) {
    std::fprintf(stderr, "make_clip: %s: cannot open\n", input.c_str());
    return 1;
  }
  capture.set(cv::CAP_PROP_POS_FRAMES, first);
  const bool as_video = std::filesystem::path(out).extension() == ".avi";
  if (!as_video) std::filesystem::create_directories(out);
  cv::VideoWriter writer;
  cv::Mat frame;
  for (int i = 0; i < count; ++i) {
    if (!capture.read(frame)) {
      std::fprintf(stderr, "make_clip: %s: no frame %d\n", input.c_str(), first + i);
      return 1;
    }
    if (as_video) {
      if (!writer.isOpened() &&
          !writer.open(out, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                       capture.get(cv::CAP_PROP_FPS) > 0 ? capture.get(cv::CAP_PROP_FPS) : 10.0, frame.size())) {
        std::fprintf(stderr, "make_clip: %s: cannot write\n", out.c_str());
        return 1;
      }
      writer.write(frame);
    } else {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%03d.png", i);
      cv::imwrite((std::filesystem::path(out) / name).string(), frame);
    }
  }
  return 0;
}
