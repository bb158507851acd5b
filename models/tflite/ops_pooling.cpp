// MAX_POOL_2D, AVERAGE_POOL_2D and MEAN over height and width: the pooling kernel.
#include <algorithm>

#include "compute/conv2d.hpp"
#include "compute/conv2d_c4.hpp"
#include "compute/layout_ops.hpp"
#include "models/tflite/layout.hpp"
#include "models/tflite/operator.hpp"

namespace vkm::models::tflite {

using fmt::OpCode;
using fmt::TensorInfo;

void op_pool(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const fmt::OpOptions& o = r.options;
  const Chw is = r.need_chw(r.in_info(0)), os = r.need_chw(r.out_info());
  const Padding1d py = pad_1d(o.padding, is.h, uint32_t(o.filter_h), uint32_t(o.stride_h), 1);
  const Padding1d px = pad_1d(o.padding, is.w, uint32_t(o.filter_w), uint32_t(o.stride_w), 1);
  if (py.out != os.h || px.out != os.w || os.c != is.c) r.unsupported("output size does not match the padding");
  if (o.activation != formats::tflite::Fused::none) r.unsupported("fused activation on pooling is not supported");
  Pool2dShape s{uint32_t(o.filter_h), uint32_t(o.filter_w), uint32_t(o.stride_h), uint32_t(o.stride_w),
                py.before, px.before, op.code == OpCode::max_pool_2d ? PoolMode::max : PoolMode::average_valid};
  s.pb = int32_t(py.after), s.pr = int32_t(px.after);
  // On channel quads where the input is (padding channels: max and mean of zeros).
  if (r.has_quads(op.inputs[0]) && r.may_define_quads(op.outputs[0])) {
    const Tensor& x = r.quads(op.inputs[0]);
    record_pool2d_c4(r.ctx, r.seq, x, r.define_quads(op.outputs[0]), is.quads() * 4, is.n, is.h, is.w, s);
    return;
  }
  const Tensor& x = r.value(op.inputs[0]);
  record_pool2d(r.ctx, r.seq, x, r.define(op.outputs[0]), is.c, is.n, is.h, is.w, s);
}

void op_mean(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const Chw is = r.need_chw(r.in_info(0));
  std::vector<int32_t> axes = r.constant_ints(1);
  for (int32_t& a : axes) a = a < 0 ? a + 4 : a;
  std::sort(axes.begin(), axes.end());
  if (axes != std::vector<int32_t>{1, 2}) r.unsupported("only the mean over height and width is supported");
  const Tensor& x = r.value(op.inputs[0]);
  const Pool2dShape mean{is.h, is.w, 1, 1, 0, 0, PoolMode::average};
  // The pooling kernel writes [C][N]: the output's own layout where it keeps
  // its dimensions ([N,1,1,C] is stored [C][N][1][1]) or the batch is one
  // image; a batch's [N, C] is row-major, so the means go through a transpose.
  if (is_chw(r.out_info()) || is.n == 1) {
    record_pool2d(r.ctx, r.seq, x, r.define(op.outputs[0]), is.c, is.n, is.h, is.w, mean);
    return;
  }
  if (r.out_info().elements() != std::size_t(is.c) * is.n) r.unsupported("the means do not match the output's size");
  const Tensor& means = r.pool.acquire(std::size_t(is.c) * is.n);
  record_pool2d(r.ctx, r.seq, x, means, is.c, is.n, is.h, is.w, mean);
  record_chw_to_hwc(r.ctx, r.seq, means, {is.c, 1, 1, is.n}, r.define(op.outputs[0]));
  r.pool.release(means);
}

}  // namespace vkm::models::tflite
