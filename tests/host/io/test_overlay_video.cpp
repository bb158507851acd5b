// The overlay video: H.264 where OpenCV's FFmpeg can encode it (Debian's can),
// read back by FFmpeg's own decoder with every frame and the source's rate.
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>

#include "host/io/frame_source.hpp"
#include "host/io/overlay_writer.hpp"

namespace vkm::host::io {
namespace {

TEST(OverlayVideo, IsH264AndDecodesFrameForFrame) {
  namespace fs = std::filesystem;
  const char* video = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  if (!fs::exists(video)) GTEST_SKIP() << "no vtest.avi";
  const fs::path out = fs::temp_directory_path() / "vkmocap_overlay_video";
  fs::remove_all(out);
  FrameSource source(video, 0, 7);
  OverlayWriter writer(out.string(), source, [](const FrameResult& f) { return f.image; });
  int frames = 0;
  while (auto frame = source.next()) {
    FrameResult r;
    r.index = frame->index, r.name = frame->name, r.image = frame->image;
    writer.write(r);
    ++frames;
  }
  writer.finish();
  ASSERT_EQ(frames, 8);
  const fs::path mp4 = out / "vtest.mp4";
  ASSERT_TRUE(fs::is_regular_file(mp4));
  EXPECT_FALSE(fs::exists(out / "vtest.partial.mp4"));
  cv::VideoCapture in(mp4.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(in.isOpened());
  const int fourcc = int(in.get(cv::CAP_PROP_FOURCC));
  const std::string codec{char(fourcc & 255), char((fourcc >> 8) & 255), char((fourcc >> 16) & 255), char((fourcc >> 24) & 255)};
  EXPECT_TRUE(codec == "avc1" || codec == "h264" || codec == "H264") << codec;
  EXPECT_NEAR(in.get(cv::CAP_PROP_FPS), 10.0, 1e-3);
  int decoded = 0;
  for (cv::Mat m; in.read(m); ++decoded) EXPECT_EQ(m.size(), cv::Size(768, 576));
  EXPECT_EQ(decoded, 8);
}

}  // namespace
}  // namespace vkm::host::io
