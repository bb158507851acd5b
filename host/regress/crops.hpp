#pragma once
// The crops the regression networks see, exactly as the reference makes them
// (see ../shared/golden/frankmocap/README.md, section 4):
//  body: a square of 1.2 x the box's long side about its centre, corners
//        truncated toward zero, zero outside the image, resized to 224 with
//        bilinear interpolation, RGB, ImageNet mean/std;
//  hand: the short side grown to the long one, a 0.3 margin, clipped to the
//        image, pasted top-left into a zero square, resized to 224, mirrored
//        for left hands, BGR kept, (x - 0.5) / 0.5.
// Both record how to map crop pixels back to the image (scale ratio, top-left).
#include <opencv2/core.hpp>

#include <vector>

#include "host/person.hpp"

namespace vkm::host::regress {

constexpr int kCropSize = 224;

struct BodyCrop {
  cv::Point2d center;
  double scale = 0;                // max(w, h) / 200 * 1.2
  cv::Point ul, br;                // corners of the square in the image (ul may be negative)
  cv::Mat rgb;                     // 224 x 224 RGB uint8
  std::vector<float> input;        // 3 x 224 x 224, normalised (CHW)
  double scale_ratio = 0;          // 224 / canvas rows: crop pixels per image pixel
  cv::Point top_left;              // = ul
};

struct HandCrop {
  cv::Rect processed;              // the square-ish box actually cropped (after growth and margin, clipped)
  cv::Mat bgr;                     // 224 x 224 BGR uint8, mirrored for left hands
  std::vector<float> input;        // 3 x 224 x 224, normalised (CHW, BGR order)
  double scale_ratio = 0;          // 224 / canvas side
  cv::Point top_left;
  bool left = false;
};

// `image` is the frame as OpenCV decodes it (BGR, 8-bit). Returns false when
// the box is too small to crop (canvas under 20 pixels, as the reference).
bool crop_body(const cv::Mat& image, const Box& box, BodyCrop& crop);
bool crop_hand(const cv::Mat& image, const Box& box, bool left, HandCrop& crop);

// The same crops' geometry only (no pixels), for crops made on the device.
bool body_crop_geometry(const Box& box, BodyCrop& crop);
bool hand_crop_geometry(cv::Size image, const Box& box, bool left, HandCrop& crop);

}  // namespace vkm::host::regress
