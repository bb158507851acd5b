// MediaPipe's custom operators: Landmarks2TransformMatrix,
// TransformTensorBilinear and TransformLandmarks (version 2), with which
// face_landmark_with_attention re-reads its feature map around the lips and
// eyes. Landmarks and matrices are small row-major tensors; the feature map
// and its crops are images ([C][H][W] in the engine).
#include "compute/landmark_crops.hpp"
#include "models/tflite/layout.hpp"
#include "models/tflite/operator.hpp"

namespace vkm::models::tflite {

using fmt::TensorInfo;

namespace {

// A landmark tensor [..., N, D] with D = 2 or 3, not an image: N and D.
std::pair<uint32_t, uint32_t> landmark_shape(const OperatorRecorder& r, const TensorInfo& t) {
  if (t.shape.size() < 2 || !layouts_agree(t)) r.unsupported("'" + t.name + "' is not a landmark list [1, N, 2 or 3]");
  const int32_t d = t.shape.back();
  if (d != 2 && d != 3) r.unsupported("'" + t.name + "' has landmarks of " + std::to_string(d) + " coordinates");
  return {uint32_t(t.elements() / std::size_t(d)), uint32_t(d)};
}

void need_matrix(const OperatorRecorder& r, const TensorInfo& t) {
  if (t.elements() != 16 || !layouts_agree(t)) r.unsupported("'" + t.name + "' is not a 4 x 4 matrix");
}

}  // namespace

void op_landmarks_to_transform_matrix(OperatorRecorder& r) {
  const fmt::OpOptions& o = r.options;
  const auto [count, stride] = landmark_shape(r, r.in_info(0));
  need_matrix(r, r.out_info());
  for (int32_t i : o.subset_idxs)
    if (uint32_t(i) >= count) r.unsupported("subset landmark " + std::to_string(i) + " of " + std::to_string(count));
  if (uint32_t(o.left_rotation_idx) >= count || uint32_t(o.right_rotation_idx) >= count)
    r.unsupported("rotation landmark out of range");
  LandmarkCrop crop;
  crop.left = uint32_t(o.left_rotation_idx), crop.right = uint32_t(o.right_rotation_idx);
  crop.target_rotation = o.target_rotation;
  crop.scale_x = o.scale_x, crop.scale_y = o.scale_y;
  crop.output_w = uint32_t(o.output_w), crop.output_h = uint32_t(o.output_h);
  const Tensor& subset = r.constant_indices(o.subset_idxs);
  const Tensor& landmarks = r.value(r.op.inputs[0]);
  record_landmarks_to_transform_matrix(r.ctx, r.seq, landmarks, count, stride, subset, uint32_t(o.subset_idxs.size()),
                                       crop, r.define(r.op.outputs[0]));
}

void op_transform_tensor_bilinear(OperatorRecorder& r) {
  const fmt::OpOptions& o = r.options;
  const Chw is = r.need_chw(r.in_info(0)), os = r.need_chw(r.out_info());
  if (is.n != 1) r.unsupported("one crop matrix per call: no batches");
  need_matrix(r, r.in_info(1));
  if (os.c != is.c || os.h != uint32_t(o.output_h) || os.w != uint32_t(o.output_w))
    r.unsupported("output shape does not match the options");
  const Tensor& x = r.value(r.op.inputs[0]);
  const Tensor& matrix = r.value(r.op.inputs[1]);
  record_transform_tensor_bilinear(r.ctx, r.seq, x, is, matrix, r.define(r.op.outputs[0]), os.h, os.w);
}

void op_transform_landmarks(OperatorRecorder& r) {
  const auto [count, stride] = landmark_shape(r, r.in_info(0));
  need_matrix(r, r.in_info(1));
  if (r.out_info().shape != r.in_info(0).shape) r.unsupported("output shape differs from the landmarks'");
  const Tensor& landmarks = r.value(r.op.inputs[0]);
  const Tensor& matrix = r.value(r.op.inputs[1]);
  record_transform_landmarks(r.ctx, r.seq, landmarks, count, stride, matrix, r.define(r.op.outputs[0]));
}

}  // namespace vkm::models::tflite
