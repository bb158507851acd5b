// FrameSource on damaged inputs (libFuzzer finds kept as files): OpenCV's
// BMP decoder throws on this header instead of returning an empty image, and
// its DICOM decoder (GDCM) crashes on a damaged file; the image is skipped
// and told, not an exception or a crash out of the run. And the times video
// frames carry.
#include <gtest/gtest.h>

#include <filesystem>

#include "host/io/frame_source.hpp"

namespace vkm::host::io {
namespace {

TEST(FrameSource, AnImageWhoseDecoderThrowsIsSkipped) {
  const std::string bmp = VKMOCAP_SOURCE_DIR "/tests/host/io/bmp_decoder_throws.bmp";
  FrameSource source(bmp);
  EXPECT_FALSE(source.next().has_value());
  EXPECT_EQ(source.skipped(), 1);
  // In a folder with a good image, the good one is still served.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vkmocap_frame_source_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(bmp, dir / "a.bmp");
  std::filesystem::copy_file("/usr/share/doc/opencv-doc/examples/data/messi5.jpg", dir / "b.jpg");
  FrameSource folder(dir.string());
  const std::optional<Frame> f = folder.next();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->name, "b");
  EXPECT_EQ(folder.skipped(), 1);
  EXPECT_FALSE(folder.next().has_value());
}

TEST(FrameSource, AFileWithTheDicomSignatureIsSkippedUnread) {
  // A libFuzzer find: a ".png" that OpenCV gives to GDCM (the DICOM
  // signature at byte 128), which crashed in GDCM's reader.
  FrameSource source(VKMOCAP_SOURCE_DIR "/tests/host/io/gdcm_decoder_crashes.png");
  EXPECT_FALSE(source.next().has_value());
  EXPECT_EQ(source.skipped(), 1);
}

TEST(FrameSource, AVideoContainerThatIsNotOneIsAnErrorNamingTheFile) {
  const std::filesystem::path fake = std::filesystem::temp_directory_path() / "vkmocap_not_a_video.avi";
  std::filesystem::copy_file(VKMOCAP_SOURCE_DIR "/tests/host/io/bmp_decoder_throws.bmp", fake,
                             std::filesystem::copy_options::overwrite_existing);
  try {
    FrameSource source(fake.string());
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(fake.string()), std::string::npos) << e.what();
  }
}

// A video's frames carry their time in it (the detector's smoothing runs on
// it): index / fps, from the first frame asked for; images carry none.
TEST(FrameSource, VideoFramesCarryTheirTime) {
  FrameSource video("/usr/share/doc/opencv-doc/examples/data/vtest.avi", 3, 5);
  const double fps = video.fps();
  ASSERT_GT(fps, 0);
  for (int index = 3; index <= 5; ++index) {
    const std::optional<Frame> f = video.next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->index, index);
    EXPECT_DOUBLE_EQ(f->seconds, index / fps);
  }
  EXPECT_FALSE(video.next().has_value());
  FrameSource photo("/usr/share/doc/opencv-doc/examples/data/messi5.jpg");
  const std::optional<Frame> f = photo.next();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->seconds, -1);
}

}  // namespace
}  // namespace vkm::host::io
