// ADD, MUL, RELU, RELU6, LOGISTIC and PRELU: element-wise kernels.
#include <algorithm>

#include "compute/elementwise.hpp"
#include "models/tflite/layout.hpp"
#include "models/tflite/operator.hpp"

namespace vkm::models::tflite {

using fmt::OpCode;
using fmt::TensorInfo;

void op_add_mul(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const fmt::OpOptions& o = r.options;
  const TensorInfo &a = r.in_info(0), &b = r.in_info(1);
  const std::size_t n = r.out_info().elements();
  // A constant of one element (a scale, as face_landmark_with_attention's
  // `multiply_by_constant`) broadcasts: it becomes a constant of the output's
  // size, where every layout holds the same values.
  auto is_scalar = [](const TensorInfo& t) { return t.constant && t.elements() == 1 && t.values.size() == 1; };
  auto operand = [&](std::size_t i, const TensorInfo& t) -> const Tensor& {
    if (is_scalar(t) && n != 1) return r.constant(std::vector<float>(n, t.values[0]));
    if (t.shape != r.out_info().shape) r.unsupported("broadcasting between different shapes is not supported");
    return r.value(op.inputs[i]);
  };
  if (is_scalar(a) && is_scalar(b)) r.unsupported("an operation on two constants");
  // Two images of the output's shape, one of them on channel quads: add or multiply the quads.
  const bool images = !is_scalar(a) && !is_scalar(b) && is_chw(a) && a.shape == r.out_info().shape && b.shape == a.shape;
  if (images && (r.has_quads(op.inputs[0]) || r.has_quads(op.inputs[1])) && r.may_define_quads(op.outputs[0])) {
    const Tensor &qa = r.quads(op.inputs[0]), &qb = r.quads(op.inputs[1]);
    record_eltwise_c4(r.ctx, r.seq, op.code == OpCode::add ? EltwiseOp::add : EltwiseOp::mul, qa, qb,
                      r.define_quads(op.outputs[0]), chw_of(a), r.fused(o.activation));
    return;
  }
  const Tensor &ta = operand(0, a), &tb = operand(1, b);
  const Tensor& y = r.define(op.outputs[0]);
  const Activation act = r.fused(o.activation);
  if (op.code == OpCode::add) record_add(r.ctx, r.seq, ta, tb, y, uint32_t(n), act);
  else record_mul(r.ctx, r.seq, ta, tb, y, uint32_t(n), act);
}

void op_activation(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const Activation act = op.code == OpCode::relu    ? Activation::relu
                         : op.code == OpCode::relu6 ? Activation::relu6
                                                    : Activation::sigmoid;
  if (act != Activation::sigmoid && is_chw(r.in_info(0)) && r.has_quads(op.inputs[0]) && r.may_define_quads(op.outputs[0])) {
    const Tensor& x = r.quads(op.inputs[0]);
    record_eltwise_c4(r.ctx, r.seq, EltwiseOp::copy, x, x, r.define_quads(op.outputs[0]), chw_of(r.in_info(0)), act);
    return;
  }
  const Tensor& x = r.value(op.inputs[0]);
  record_activation(r.ctx, r.seq, x, r.define(op.outputs[0]), uint32_t(r.out_info().elements()), act);
}

void op_prelu(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const TensorInfo& x_info = r.in_info(0);
  const std::vector<float>& alpha = r.constant_floats(1);
  if (!is_chw(x_info)) r.unsupported("PReLU on a tensor that is not an image");
  const Chw s = chw_of(x_info);
  const bool per_channel = alpha.size() == s.c;  // else one slope per element
  if (!per_channel && alpha.size() != s.size()) r.unsupported("alpha shape does not broadcast to the input");
  if (per_channel && r.has_quads(op.inputs[0]) && r.may_define_quads(op.outputs[0])) {
    std::vector<float> slopes(s.quads() * 4, 0.f);
    std::copy(alpha.begin(), alpha.end(), slopes.begin());
    const Tensor& slopes_t = r.constant(std::move(slopes));
    const Tensor& x = r.quads(op.inputs[0]);
    record_eltwise_c4(r.ctx, r.seq, EltwiseOp::copy, x, x, r.define_quads(op.outputs[0]), s, Activation::prelu, &slopes_t);
    return;
  }
  const Tensor& alpha_t = r.constant(per_channel ? alpha : hwc_to_chw(alpha, s));
  const Tensor& x = r.value(op.inputs[0]);
  record_prelu(r.ctx, r.seq, x, s, alpha_t, per_channel, r.define(op.outputs[0]));
}

}  // namespace vkm::models::tflite
