// PAD, RESIZE_BILINEAR, DEPTH_TO_SPACE, RESHAPE, CONCATENATION and
// STRIDED_SLICE: operators that move values between layouts and shapes.
#include <algorithm>

#include "compute/layout_ops.hpp"
#include "models/tflite/layout.hpp"
#include "models/tflite/operator.hpp"

namespace vkm::models::tflite {

using fmt::OpCode;
using fmt::TensorInfo;

void op_pad(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const Chw is = r.need_chw(r.in_info(0)), os = r.need_chw(r.out_info());
  const std::vector<int32_t>& pads = r.constant_ints(1);  // [4][2] in NHWC order
  if (pads.size() != 8 || pads[0] || pads[1]) r.unsupported("only padding of height, width and channels is supported");
  for (int32_t v : pads)
    if (v < 0) r.unsupported("negative padding");
  if (int32_t(is.h) + pads[2] + pads[3] != int32_t(os.h) || int32_t(is.w) + pads[4] + pads[5] != int32_t(os.w) ||
      int32_t(is.c) + pads[6] + pads[7] != int32_t(os.c))
    r.unsupported("padding does not match the output shape");
  if (pads[6] % 4 == 0 && r.has_quads(op.inputs[0]) && r.may_define_quads(op.outputs[0])) {
    const Tensor& x = r.quads(op.inputs[0]);
    record_pad_c4(r.ctx, r.seq, x, is, r.define_quads(op.outputs[0]), os, uint32_t(pads[6]), uint32_t(pads[2]),
                  uint32_t(pads[4]));
    return;
  }
  const Tensor& x = r.value(op.inputs[0]);
  record_pad(r.ctx, r.seq, x, is, r.define(op.outputs[0]), os, uint32_t(pads[6]), uint32_t(pads[2]), uint32_t(pads[4]));
}

void op_resize_bilinear(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const fmt::OpOptions& o = r.options;
  const Chw is = r.need_chw(r.in_info(0)), os = r.need_chw(r.out_info());
  const std::vector<int32_t>& size = r.constant_ints(1);
  if (size.size() != 2 || size[0] != int32_t(os.h) || size[1] != int32_t(os.w) || os.c != is.c)
    r.unsupported("size does not match the output shape");
  if (r.has_quads(op.inputs[0]) && r.may_define_quads(op.outputs[0])) {
    const Tensor& x = r.quads(op.inputs[0]);
    record_resize_bilinear_c4(r.ctx, r.seq, x, is, r.define_quads(op.outputs[0]), os.h, os.w, o.align_corners,
                              o.half_pixel_centers);
    return;
  }
  const Tensor& x = r.value(op.inputs[0]);
  record_resize_bilinear(r.ctx, r.seq, x, is, r.define(op.outputs[0]), os.h, os.w, o.align_corners, o.half_pixel_centers);
}

void op_depth_to_space(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const fmt::OpOptions& o = r.options;
  const Chw is = r.need_chw(r.in_info(0)), os = r.need_chw(r.out_info());
  const uint32_t b = uint32_t(o.block_size);
  if (b == 0 || os.c * b * b != is.c || os.h != is.h * b || os.w != is.w * b)
    r.unsupported("block size does not match the shapes");
  if (os.c % 4 == 0 && r.has_quads(op.inputs[0]) && r.may_define_quads(op.outputs[0])) {
    const Tensor& x = r.quads(op.inputs[0]);
    record_depth_to_space_c4(r.ctx, r.seq, x, is, r.define_quads(op.outputs[0]), b);
    return;
  }
  const Tensor& x = r.value(op.inputs[0]);
  record_depth_to_space(r.ctx, r.seq, x, is, r.define(op.outputs[0]), b);
}

void op_reshape(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const TensorInfo& x_info = r.in_info(0);
  if (x_info.elements() != r.out_info().elements()) r.unsupported("element counts differ");
  const Tensor& flat = r.nhwc(op.inputs[0]);  // the values in TFLite's order
  const Tensor& y = r.define(op.outputs[0]);
  if (layouts_agree(r.out_info())) r.seq.copy(flat, y, r.out_info().elements() * 4);
  else record_hwc_to_chw(r.ctx, r.seq, flat, chw_of(r.out_info()), y);
}

void op_concatenation(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const fmt::OpOptions& o = r.options;
  const std::size_t rank = r.out_info().shape.size();
  const int32_t axis = o.axis < 0 ? o.axis + int32_t(rank) : o.axis;
  if (axis < 0 || std::size_t(axis) >= rank) r.unsupported("bad axis");
  // Physical dimensions, outermost first: rank-4 tensors are [C][N][H][W].
  std::vector<int> physical;
  if (is_chw(r.out_info())) physical = {3, 0, 1, 2};
  else for (std::size_t d = 0; d < rank; ++d) physical.push_back(int(d));
  const std::size_t position = std::find(physical.begin(), physical.end(), axis) - physical.begin();
  uint32_t outer = 1, inner = 1;
  for (std::size_t d = 0; d < position; ++d) outer *= uint32_t(r.out_info().shape[std::size_t(physical[d])]);
  for (std::size_t d = position + 1; d < rank; ++d) inner *= uint32_t(r.out_info().shape[std::size_t(physical[d])]);
  if (o.activation != formats::tflite::Fused::none) r.unsupported("fused activation on concatenation is not supported");
  // Off the axis every input has the output's shape (a constant [1, ...]
  // input of a batch network is refused here, not read past its end).
  for (std::size_t i = 0; i < op.inputs.size(); ++i) {
    if (r.in_info(i).shape.size() != rank) r.unsupported("inputs of different ranks");
    for (std::size_t d = 0; d < rank; ++d)
      if (int32_t(d) != axis && r.in_info(i).shape[d] != r.out_info().shape[d])
        r.unsupported("input " + std::to_string(i) + " differs from the output off the concatenation axis");
  }
  // Images along their channels, each input whole quads and one of them on
  // quads: each input's C4 value is a block of the output's.
  if (is_chw(r.out_info()) && axis == 3 && r.may_define_quads(op.outputs[0])) {
    bool quads = false, whole = true;
    for (std::size_t i = 0; i < op.inputs.size(); ++i) {
      whole = whole && is_chw(r.in_info(i)) && r.in_info(i).shape[3] % 4 == 0;
      quads = quads || r.has_quads(op.inputs[i]);
    }
    if (whole && quads) {
      const Chw os = chw_of(r.out_info());
      const uint32_t pixel_floats = 4 * uint32_t(os.pixels());  // one quad of channels (of every image)
      std::vector<const Tensor*> parts;
      for (std::size_t i = 0; i < op.inputs.size(); ++i) parts.push_back(&r.quads(op.inputs[i]));
      const Tensor& y = r.define_quads(op.outputs[0]);
      uint32_t offset = 0;
      for (std::size_t i = 0; i < parts.size(); ++i) {
        const uint32_t floats = uint32_t(r.in_info(i).shape[3] / 4) * pixel_floats;
        r.seq.copy(*parts[i], y, std::size_t(floats) * 4, 0, std::size_t(offset) * 4);
        offset += floats;
      }
      if (offset != os.c / 4 * pixel_floats) r.unsupported("input sizes do not add up to the output");
      return;
    }
  }
  std::vector<const Tensor*> parts;
  for (std::size_t i = 0; i < op.inputs.size(); ++i) {
    if (r.in_info(i).shape.size() != rank) r.unsupported("inputs of different ranks");
    parts.push_back(&r.value(op.inputs[i]));
  }
  const Tensor& y = r.define(op.outputs[0]);
  uint32_t offset = 0;
  const uint32_t axis_out = uint32_t(r.out_info().shape[std::size_t(axis)]);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const uint32_t axis_in = uint32_t(r.in_info(i).shape[std::size_t(axis)]);
    record_copy_block(r.ctx, r.seq, *parts[i], y, outer, axis_in, axis_out, offset, inner);
    offset += axis_in;
  }
  if (offset != axis_out) r.unsupported("input sizes do not add up to the output");
}

void op_strided_slice(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const fmt::OpOptions& o = r.options;
  const TensorInfo& x_info = r.in_info(0);
  const std::size_t rank = x_info.shape.size();
  const std::vector<int32_t> &begin = r.constant_ints(1), &end = r.constant_ints(2), &step = r.constant_ints(3);
  if (rank == 0 || rank > 4 || begin.size() != rank || end.size() != rank || step.size() != rank)
    r.unsupported("begin, end and strides must have one value per dimension (rank 1-4)");
  if (o.ellipsis_mask || o.new_axis_mask) r.unsupported("ellipsis and new-axis masks are not supported");
  // Per logical dimension: first index, step and count (TFLite's clamping rules).
  std::vector<int64_t> first(rank), count(rank);
  for (std::size_t d = 0; d < rank; ++d) {
    const int64_t size = x_info.shape[d], s = step[d];
    if (s == 0) r.unsupported("zero stride");
    auto clamp_index = [&](int64_t v) {
      if (v < 0) v += size;
      return s > 0 ? std::clamp<int64_t>(v, 0, size) : std::clamp<int64_t>(v, -1, size - 1);
    };
    int64_t b = (o.begin_mask >> d) & 1 ? (s > 0 ? 0 : size - 1) : clamp_index(begin[d]);
    int64_t e = (o.end_mask >> d) & 1 ? (s > 0 ? size : -1) : clamp_index(end[d]);
    if ((o.shrink_axis_mask >> d) & 1) {
      b = begin[d] < 0 ? begin[d] + size : begin[d];
      if (b < 0 || b >= size) r.unsupported("shrunk index out of range");
      e = b + 1;
    }
    first[d] = b;
    count[d] = s > 0 ? std::max<int64_t>(0, (e - b + s - 1) / s) : std::max<int64_t>(0, (b - e + (-s) - 1) / (-s));
    if ((o.shrink_axis_mask >> d) & 1) count[d] = 1;
  }
  // Input strides per logical dimension in its physical layout.
  std::vector<int64_t> in_stride(rank);
  if (is_chw(x_info)) {
    const int64_t N = x_info.shape[0], H = x_info.shape[1], W = x_info.shape[2];
    in_stride = {H * W, W, 1, N * H * W};  // n, h, w, c of [C][N][H][W]
  } else {
    int64_t acc = 1;
    for (std::size_t d = rank; d-- > 0;) in_stride[d] = acc, acc *= x_info.shape[d];
  }
  GatherShape g;
  int64_t base = 0;
  for (std::size_t d = 0; d < rank; ++d) base += first[d] * in_stride[d];
  // Output axes in the output's physical order; shrunk dimensions are gone from the output.
  std::vector<std::size_t> kept;
  for (std::size_t d = 0; d < rank; ++d)
    if (!((o.shrink_axis_mask >> d) & 1)) kept.push_back(d);
  std::vector<std::size_t> order = kept;
  if (is_chw(r.out_info())) {
    if (kept.size() != 4) r.unsupported("output rank does not match");
    order = {3, 0, 1, 2};
  }
  std::size_t elements = 1;
  for (std::size_t a = 0; a < order.size(); ++a) {
    const std::size_t slot = 4 - order.size() + a;
    g.size[slot] = uint32_t(count[order[a]]);
    g.stride[slot] = int32_t(in_stride[order[a]] * step[order[a]]);
    elements *= std::size_t(count[order[a]]);
  }
  g.base = int32_t(base);
  if (elements != r.out_info().elements()) r.unsupported("computed slice does not match the output shape");
  const Tensor& x = r.value(op.inputs[0]);
  if (elements > 0) record_strided_gather(r.ctx, r.seq, x, r.define(op.outputs[0]), g);
  else r.define(op.outputs[0]);
}

}  // namespace vkm::models::tflite
