#include "compute/landmark_crops.hpp"

#include "compute/context.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

void need(const Tensor& t, std::size_t floats, const char* what) {
  if (t.bytes() < floats * 4) throw Error(std::string(what) + ": tensor smaller than its shape");
}

}  // namespace

void record_landmarks_to_transform_matrix(Context& ctx, Sequence& seq, const Tensor& landmarks, uint32_t count,
                                          uint32_t stride, const Tensor& subset, uint32_t subset_count,
                                          const LandmarkCrop& crop, const Tensor& matrix) {
  if (stride < 2 || subset_count == 0 || crop.left >= count || crop.right >= count || crop.output_w == 0 ||
      crop.output_h == 0)
    throw Error("landmarks_to_transform_matrix: bad crop parameters");
  need(landmarks, std::size_t(count) * stride, "landmarks_to_transform_matrix");
  if (subset.bytes() < std::size_t(subset_count) * 4) throw Error("landmarks_to_transform_matrix: subset too small");
  need(matrix, 16, "landmarks_to_transform_matrix");
  struct {
    uint32_t stride, count, left, right, subset_count;
    float output_w, output_h, scale_x, scale_y, target_rotation;
  } p{stride, count, crop.left, crop.right, subset_count, float(crop.output_w), float(crop.output_h),
      crop.scale_x, crop.scale_y, crop.target_rotation};
  seq.dispatch(ctx.kernel(shaders::id::landmarks_to_transform_matrix), {in(landmarks), in(subset), out(matrix)}, p,
               Groups{});
}

void record_transform_tensor_bilinear(Context& ctx, Sequence& seq, const Tensor& input, Chw s, const Tensor& matrix,
                                      const Tensor& output, uint32_t out_h, uint32_t out_w) {
  need(input, s.size(), "transform_tensor_bilinear");
  need(matrix, 16, "transform_tensor_bilinear");
  const std::size_t n = std::size_t(s.c) * out_h * out_w;
  need(output, n, "transform_tensor_bilinear");
  if (n == 0) return;
  struct {
    uint32_t C, H, W, Ho, Wo;
  } p{s.c, s.h, s.w, out_h, out_w};
  seq.dispatch(ctx.kernel(shaders::id::transform_tensor_bilinear), {in(input), in(matrix), out(output)}, p,
               spread_groups(ctx.device().info(), n));
}

void record_transform_landmarks(Context& ctx, Sequence& seq, const Tensor& landmarks, uint32_t count, uint32_t stride,
                                const Tensor& matrix, const Tensor& output) {
  if (stride < 2) throw Error("transform_landmarks: landmarks need x and y");
  need(landmarks, std::size_t(count) * stride, "transform_landmarks");
  need(output, std::size_t(count) * stride, "transform_landmarks");
  need(matrix, 16, "transform_landmarks");
  if (count == 0) return;
  struct {
    uint32_t count, stride;
  } p{count, stride};
  seq.dispatch(ctx.kernel(shaders::id::transform_landmarks), {in(landmarks), in(matrix), out(output)}, p,
               spread_groups(ctx.device().info(), count));
}

}  // namespace vkm
