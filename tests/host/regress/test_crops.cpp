// Crops of a real photo (messi5.jpg) reproduce the reference's crops.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "host/regress/crops.hpp"
#include "models/formats/npz.hpp"
#include "tests/golden.hpp"

namespace vkm::host::regress {
namespace {

const char* kMessi = "/usr/share/doc/opencv-doc/examples/data/messi5.jpg";

// Crop i of the reference: the same bytes, and the network input within float rounding.
void expect_reference_crop(const cv::Mat& crop, const std::vector<float>& input, const formats::NpzFile& ref,
                           const std::string& crop_key, std::size_t i) {
  const std::size_t n = 224 * 224 * 3;
  int differing = 0;
  for (std::size_t k = 0; k < n; ++k) differing += crop.data[k] != ref.at(crop_key).values[i * n + k];
  EXPECT_EQ(differing, 0) << crop_key << " " << i;
  double worst = 0;
  for (std::size_t k = 0; k < n; ++k) worst = std::max(worst, std::abs(input[k] - ref.at("norm_input").values[i * n + k]));
  EXPECT_LT(worst, 1e-6) << "network input " << i;
}

TEST(Crops, BodyCropsMatchTheReference) {
  cv::Mat image = cv::imread(kMessi);
  ASSERT_FALSE(image.empty()) << "needs Debian's opencv-doc (" << kMessi << ")";
  formats::NpzFile ref = formats::read_npz((test::golden_dir() / "frankmocap" / "crop_body.npz").string());
  const auto& boxes = ref.at("bbox_xywh").values;
  for (int i = 0; i < 3; ++i) {
    BodyCrop crop;
    ASSERT_TRUE(crop_body(image, {boxes[4 * i], boxes[4 * i + 1], boxes[4 * i + 2], boxes[4 * i + 3]}, crop));
    EXPECT_DOUBLE_EQ(crop.center.x, ref.at("center").values[2 * i]);
    EXPECT_DOUBLE_EQ(crop.scale, ref.at("scale").values[i]);
    EXPECT_EQ(crop.ul.x, ref.at("crop_ul").values[2 * i]);
    EXPECT_EQ(crop.ul.y, ref.at("crop_ul").values[2 * i + 1]);
    EXPECT_EQ(crop.br.x, ref.at("crop_br").values[2 * i]);
    EXPECT_EQ(crop.br.y, ref.at("crop_br").values[2 * i + 1]);
    EXPECT_DOUBLE_EQ(crop.scale_ratio, ref.at("bbox_scale_ratio").values[i]);
    expect_reference_crop(crop.rgb, crop.input, ref, "crop_rgb", std::size_t(i));
  }
}

TEST(Crops, HandCropsMatchTheReference) {
  cv::Mat image = cv::imread(kMessi);
  ASSERT_FALSE(image.empty());
  formats::NpzFile ref = formats::read_npz((test::golden_dir() / "frankmocap" / "crop_hand.npz").string());
  const auto& boxes = ref.at("bbox_xywh").values;
  for (int i = 0; i < 3; ++i) {
    HandCrop crop;
    const bool left = ref.at("is_left").values[i] != 0;
    ASSERT_TRUE(crop_hand(image, {boxes[4 * i], boxes[4 * i + 1], boxes[4 * i + 2], boxes[4 * i + 3]}, left, crop));
    const auto& proc = ref.at("bbox_processed").values;
    EXPECT_EQ(crop.processed, cv::Rect(int(proc[4 * i]), int(proc[4 * i + 1]), int(proc[4 * i + 2]), int(proc[4 * i + 3])));
    EXPECT_DOUBLE_EQ(crop.scale_ratio, ref.at("bbox_scale_ratio").values[i]);
    expect_reference_crop(crop.bgr, crop.input, ref, "crop_bgr", std::size_t(i));
  }
}

}  // namespace
}  // namespace vkm::host::regress
