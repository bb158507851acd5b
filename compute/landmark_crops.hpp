#pragma once
// Kernels of MediaPipe's custom operators for crops that follow landmarks
// (face_landmark_with_attention.tflite: the lips and eyes are re-read from
// its feature map through such crops). Matrices are 4 x 4 row-major, mapping
// a crop's pixel coordinates to the landmarks' (the input's) coordinates.
#include <cstdint>
#include <vector>

#include "compute/layout_ops.hpp"

namespace vkm {

class Context;
class Sequence;
class Tensor;

struct LandmarkCrop {
  // The crop's x axis lies at angle(right - left) - target_rotation (radians,
  // image axes) in the landmarks' frame.
  uint32_t left = 0, right = 0;
  float target_rotation = 0.f;
  float scale_x = 1.f, scale_y = 1.f;  // the crop's extent over the subset's
  uint32_t output_w = 1, output_h = 1;
};

// matrix (16 floats) from landmarks ([count][stride] floats, stride 2 or 3)
// and the subset whose extent the crop covers (`subset`: uint32 indices,
// `subset_count` of them; indices >= count are skipped by the kernel, so the
// caller should refuse them where it knows them).
void record_landmarks_to_transform_matrix(Context& ctx, Sequence& seq, const Tensor& landmarks, uint32_t count,
                                          uint32_t stride, const Tensor& subset, uint32_t subset_count,
                                          const LandmarkCrop& crop, const Tensor& matrix);
// out [C][out_h][out_w] = in [C][H][W] sampled bilinearly through the matrix.
void record_transform_tensor_bilinear(Context& ctx, Sequence& seq, const Tensor& in, Chw in_shape, const Tensor& matrix,
                                      const Tensor& out, uint32_t out_h, uint32_t out_w);
// out = landmarks with (x, y) mapped by the matrix ([count][stride] floats).
void record_transform_landmarks(Context& ctx, Sequence& seq, const Tensor& landmarks, uint32_t count, uint32_t stride,
                                const Tensor& matrix, const Tensor& out);

}  // namespace vkm
