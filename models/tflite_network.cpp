#include "models/tflite_network.hpp"

#include <algorithm>

#include "compute/context.hpp"
#include "compute/elementwise.hpp"
#include "compute/error.hpp"
#include "compute/layout_ops.hpp"
#include "models/npz.hpp"

namespace vkm::models {
namespace {

using tflite::OpCode;
using tflite::TensorInfo;

[[noreturn]] void unsupported(const tflite::Model& m, std::size_t op, const std::string& what) {
  throw io::FormatError(m.path + ": operator " + std::to_string(op) + " (" +
                        tflite::op_name(int32_t(m.operators[op].code)) + "): " + what);
}

bool is_chw(const TensorInfo& t) { return t.shape.size() == 4; }
Chw chw_of(const TensorInfo& t) { return {uint32_t(t.shape[3]), uint32_t(t.shape[1]), uint32_t(t.shape[2])}; }
// Whether [C][H][W] and [H][W][C] hold the same sequence of values.
bool layouts_agree(const TensorInfo& t) { return !is_chw(t) || t.shape[3] == 1 || t.shape[1] * t.shape[2] == 1; }

std::vector<float> hwc_to_chw(const std::vector<float>& v, Chw s) {
  std::vector<float> out(v.size());
  for (uint32_t c = 0; c < s.c; ++c)
    for (uint32_t i = 0; i < s.h * s.w; ++i) out[std::size_t(c) * s.h * s.w + i] = v[std::size_t(i) * s.c + c];
  return out;
}

std::vector<float> chw_to_hwc(const std::vector<float>& v, Chw s) {
  std::vector<float> out(v.size());
  for (uint32_t c = 0; c < s.c; ++c)
    for (uint32_t i = 0; i < s.h * s.w; ++i) out[std::size_t(i) * s.c + c] = v[std::size_t(c) * s.h * s.w + i];
  return out;
}

Activation fused(const tflite::Model& m, std::size_t op, tflite::Fused f) {
  switch (f) {
    case tflite::Fused::none: return Activation::none;
    case tflite::Fused::relu: return Activation::relu;
    case tflite::Fused::relu6: return Activation::relu6;
    default: unsupported(m, op, "fused activation " + std::to_string(int(f)) + " is not supported");
  }
}

// TFLite's SAME / VALID padding: (before, after) and the output size.
struct Padding1d {
  uint32_t before = 0, after = 0, out = 0;
};
Padding1d pad_1d(tflite::Padding padding, uint32_t in, uint32_t k, uint32_t stride, uint32_t dilation) {
  const uint32_t effective = (k - 1) * dilation + 1;
  Padding1d p;
  if (padding == tflite::Padding::same) {
    p.out = (in + stride - 1) / stride;
    const int64_t total = std::max<int64_t>(int64_t(p.out - 1) * stride + effective - in, 0);
    p.before = uint32_t(total / 2), p.after = uint32_t(total - total / 2);
  } else {
    p.out = in >= effective ? (in - effective) / stride + 1 : 0;
  }
  return p;
}

}  // namespace

TfliteNetwork::TfliteNetwork(Context& ctx, const Gemm& gemm, tflite::Model model)
    : ctx_(ctx), gemm_(gemm), model_(std::move(model)), seq_(ctx), pool_(ctx) {
  const std::size_t n = model_.tensors.size();
  values_.assign(n, nullptr);
  last_use_.assign(n, -1);
  is_output_.assign(n, false);
  pooled_.assign(n, false);
  for (std::size_t k = 0; k < model_.operators.size(); ++k)
    for (int32_t t : model_.operators[k].inputs)
      if (t >= 0) last_use_[std::size_t(t)] = int(k);
  for (int32_t t : model_.outputs) is_output_[std::size_t(t)] = true;
  for (const TensorInfo& t : model_.tensors)
    if (!t.constant && t.shape.size() == 4 && t.shape[0] != 1)
      throw io::FormatError(model_.path + ": tensor '" + t.name + "' has batch " + std::to_string(t.shape[0]) +
                            "; only batch 1 graphs are supported");
  for (int32_t t : model_.inputs) {
    const TensorInfo& info = model_.tensor(t);
    if (info.type != tflite::TensorType::float32) throw io::FormatError(model_.path + ": input '" + info.name + "' is not float32");
    owned_.push_back(std::make_unique<Tensor>(ctx_, std::max<std::size_t>(info.elements(), 1) * 4));
    values_[std::size_t(t)] = owned_.back().get();
    inputs_.push_back(owned_.back().get());
  }
  find_fusions();
  record();
  for (int32_t t : model_.outputs) {
    if (!values_[std::size_t(t)]) throw io::FormatError(model_.path + ": output '" + model_.tensor(t).name + "' is never computed");
    outputs_.push_back(values_[std::size_t(t)]);
  }
}

TfliteNetwork::~TfliteNetwork() = default;

const Tensor& TfliteNetwork::constant(std::vector<float> v) {
  if (v.empty()) v.push_back(0.f);
  owned_.push_back(std::make_unique<Tensor>(Tensor::from<float>(ctx_, v)));
  return *owned_.back();
}

const Tensor& TfliteNetwork::value(int32_t t) {
  if (t < 0) throw io::FormatError(model_.path + ": a required input is missing");
  if (values_[std::size_t(t)]) return *values_[std::size_t(t)];
  const TensorInfo& info = model_.tensor(t);
  if (!info.constant)
    throw io::FormatError(model_.path + ": tensor '" + info.name + "' is read before it is computed");
  if (info.values.empty()) throw io::FormatError(model_.path + ": tensor '" + info.name + "' is not a float tensor");
  // A constant operand (of ADD, MUL, ...) goes to the device in the engine's layout.
  values_[std::size_t(t)] = &constant(is_chw(info) ? hwc_to_chw(info.values, chw_of(info)) : info.values);
  return *values_[std::size_t(t)];
}

const Tensor& TfliteNetwork::define(int32_t t) {
  const std::size_t floats = std::max<std::size_t>(model_.tensor(t).elements(), 1);
  if (is_output_[std::size_t(t)]) {
    owned_.push_back(std::make_unique<Tensor>(ctx_, floats * 4));
    values_[std::size_t(t)] = owned_.back().get();
  } else {
    values_[std::size_t(t)] = &pool_.acquire(floats);
    pooled_[std::size_t(t)] = true;
  }
  return *values_[std::size_t(t)];
}

const Tensor& TfliteNetwork::nhwc(int32_t t, std::vector<const Tensor*>& temporaries) {
  const Tensor& v = value(t);
  const TensorInfo& info = model_.tensor(t);
  if (layouts_agree(info)) return v;
  const Tensor& out = pool_.acquire(info.elements());
  record_chw_to_hwc(ctx_, seq_, v, chw_of(info), out);
  temporaries.push_back(&out);
  return out;
}

void TfliteNetwork::find_fusions() {
  const std::size_t ops = model_.operators.size(), tensors = model_.tensors.size();
  add_of_.assign(ops, -1);
  prelu_of_.assign(ops, -1);
  fused_away_.assign(ops, false);
  std::vector<int> readers(tensors, 0), reader(tensors, -1), producer(tensors, -1);
  for (std::size_t k = 0; k < ops; ++k) {
    for (int32_t t : model_.operators[k].inputs)
      if (t >= 0) ++readers[std::size_t(t)], reader[std::size_t(t)] = int(k);
    for (int32_t t : model_.operators[k].outputs)
      if (t >= 0) producer[std::size_t(t)] = int(k);
  }
  // The operator that alone reads tensor t, if it is of this kind (else -1).
  auto sole_reader = [&](int32_t t, OpCode code) {
    if (t < 0 || is_output_[std::size_t(t)] || readers[std::size_t(t)] != 1) return -1;
    const int j = reader[std::size_t(t)];
    return model_.operators[std::size_t(j)].code == code ? j : -1;
  };
  for (std::size_t k = 0; k < ops; ++k) {
    const tflite::Operator& conv = model_.operators[k];
    if (conv.code != OpCode::conv_2d || conv.options.activation != tflite::Fused::none || conv.outputs.empty()) continue;
    int32_t t = conv.outputs[0];
    if (t < 0 || !is_chw(model_.tensor(t))) continue;
    // y = conv(x) + s: s must be computed before the convolution runs.
    if (const int j = sole_reader(t, OpCode::add); j >= 0) {
      const tflite::Operator& add = model_.operators[std::size_t(j)];
      const int32_t other = add.inputs.size() == 2 ? (add.inputs[0] == t ? add.inputs[1] : add.inputs[0]) : -1;
      const bool ready = other >= 0 && other != t && !model_.tensor(other).constant && producer[std::size_t(other)] < int(k);
      if (ready && model_.tensor(other).shape == model_.tensor(t).shape &&
          model_.tensor(add.outputs[0]).shape == model_.tensor(t).shape) {
        add_of_[k] = j;
        fused_away_[std::size_t(j)] = true;
        if (add.options.activation != tflite::Fused::none) continue;  // ReLU/ReLU6 taken, no PReLU after it
        t = add.outputs[0];
      }
    }
    if (const int j = sole_reader(t, OpCode::prelu); j >= 0) {
      const tflite::Operator& prelu = model_.operators[std::size_t(j)];
      // Per-channel slopes only (TFLite shapes them [1, 1, C] for an NHWC input).
      if (prelu.inputs.size() < 2 || prelu.inputs[0] != t || prelu.inputs[1] < 0) continue;
      const TensorInfo& alpha = model_.tensor(prelu.inputs[1]);
      if (!alpha.constant || alpha.values.size() != chw_of(model_.tensor(t)).c) continue;
      prelu_of_[k] = j;
      fused_away_[std::size_t(j)] = true;
    }
  }
}

void TfliteNetwork::record() {
  for (std::size_t k = 0; k < model_.operators.size(); ++k) {
    seq_.set_label(std::string(tflite::op_name(int32_t(model_.operators[k].code))) + " " + std::to_string(k));
    if (!fused_away_[k]) record_op(k);
    // Hand back what no later operator reads.
    for (int32_t t : model_.operators[k].inputs) {
      if (t < 0 || !pooled_[std::size_t(t)] || last_use_[std::size_t(t)] != int(k)) continue;
      pool_.release(*values_[std::size_t(t)]);
      pooled_[std::size_t(t)] = false;  // an operator may read one tensor twice (x + x)
    }
  }
  seq_.set_label("");
}

void TfliteNetwork::record_op(std::size_t k) {
  const tflite::Operator& op = model_.operators[k];
  const tflite::OpOptions& o = op.options;
  auto in_info = [&](std::size_t i) -> const TensorInfo& {
    if (i >= op.inputs.size() || op.inputs[i] < 0) unsupported(model_, k, "input " + std::to_string(i) + " is missing");
    return model_.tensor(op.inputs[i]);
  };
  const TensorInfo& out_info = model_.tensor(op.outputs[0]);
  auto need_chw = [&](const TensorInfo& t) {
    if (!is_chw(t)) unsupported(model_, k, "expects a rank-4 tensor, '" + t.name + "' has rank " + std::to_string(t.shape.size()));
    return chw_of(t);
  };
  auto constant_floats = [&](std::size_t i) -> const std::vector<float>& {
    const TensorInfo& t = in_info(i);
    if (!t.constant || t.values.size() != t.elements()) unsupported(model_, k, "input '" + t.name + "' must be a float constant");
    return t.values;
  };
  auto constant_ints = [&](std::size_t i) -> const std::vector<int32_t>& {
    const TensorInfo& t = in_info(i);
    if (!t.constant || t.integers.size() != t.elements()) unsupported(model_, k, "input '" + t.name + "' must be an int32 constant");
    return t.integers;
  };
  std::vector<const Tensor*> temporaries;

  switch (op.code) {
    case OpCode::conv_2d: case OpCode::depthwise_conv_2d: {
      const bool depthwise = op.code == OpCode::depthwise_conv_2d;
      const Chw is = need_chw(in_info(0)), os = need_chw(out_info);
      const TensorInfo& filter = in_info(1);
      if (filter.shape.size() != 4) unsupported(model_, k, "filter is not rank 4");
      const uint32_t kh = uint32_t(filter.shape[1]), kw = uint32_t(filter.shape[2]);
      const std::vector<float>& f = constant_floats(1);
      // TFLite filters: conv [Cout][kh][kw][Cin], depthwise [1][kh][kw][Cout]; the engine's [Cout][Cin/g][kh][kw].
      const uint32_t cin_per_group = depthwise ? 1 : uint32_t(filter.shape[3]);
      const uint32_t cout = depthwise ? uint32_t(filter.shape[3]) : uint32_t(filter.shape[0]);
      if (cout != os.c || (!depthwise && cin_per_group != is.c) || (depthwise && cout != is.c * uint32_t(o.depth_multiplier)))
        unsupported(model_, k, "filter does not match the channels");
      std::vector<float> w(f.size());
      for (uint32_t oc = 0; oc < cout; ++oc)
        for (uint32_t c = 0; c < cin_per_group; ++c)
          for (uint32_t y = 0; y < kh; ++y)
            for (uint32_t x = 0; x < kw; ++x)
              w[((std::size_t(oc) * cin_per_group + c) * kh + y) * kw + x] =
                  depthwise ? f[(std::size_t(y) * kw + x) * cout + oc] : f[((std::size_t(oc) * kh + y) * kw + x) * cin_per_group + c];
      std::vector<float> bias(cout, 0.f);
      if (op.inputs.size() > 2 && op.inputs[2] >= 0) bias = constant_floats(2);
      if (bias.size() != cout) unsupported(model_, k, "bias does not match the output channels");
      const Padding1d py = pad_1d(o.padding, is.h, kh, uint32_t(o.stride_h), uint32_t(o.dilation_h));
      const Padding1d px = pad_1d(o.padding, is.w, kw, uint32_t(o.stride_w), uint32_t(o.dilation_w));
      if (py.out != os.h || px.out != os.w) unsupported(model_, k, "output size does not match the padding");
      Conv2dShape s{is.c, cout, kh, kw, uint32_t(o.stride_h), uint32_t(o.stride_w), py.before, px.before,
                    uint32_t(o.dilation_h), uint32_t(o.dilation_w), depthwise ? is.c : 1u};
      s.pb = int32_t(py.after), s.pr = int32_t(px.after);
      // With an ADD and/or a PRELU fused in (find_fusions) the convolution
      // adds the ADD's other operand and writes the last fused operator's output.
      const tflite::Operator* add = add_of_[k] >= 0 ? &model_.operators[std::size_t(add_of_[k])] : nullptr;
      const tflite::Operator* prelu = prelu_of_[k] >= 0 ? &model_.operators[std::size_t(prelu_of_[k])] : nullptr;
      const int32_t output = prelu ? prelu->outputs[0] : add ? add->outputs[0] : op.outputs[0];
      Activation act = fused(model_, k, add ? add->options.activation : o.activation);
      std::vector<float> slopes;
      if (prelu) act = Activation::prelu, slopes = model_.tensor(prelu->inputs[1]).values;
      convs_.push_back(std::make_unique<Conv2d>(ctx_, gemm_, s, w, bias, act, slopes));
      const Conv2d& conv = *convs_.back();
      macs_ += double(cout) * os.h * os.w * cin_per_group * kh * kw;
      const Tensor& x = value(op.inputs[0]);
      const Tensor* residual = add ? &value(add->inputs[0] == op.outputs[0] ? add->inputs[1] : add->inputs[0]) : nullptr;
      const Tensor& y = define(output);
      const std::size_t scratch_floats = conv.scratch_floats(1, is.h, is.w);
      const Tensor* scratch = scratch_floats ? &pool_.acquire(scratch_floats) : nullptr;
      conv.record(seq_, x, y, 1, is.h, is.w, scratch, residual);
      if (scratch) pool_.release(*scratch);
      break;
    }
    case OpCode::add: case OpCode::mul: {
      const TensorInfo &a = in_info(0), &b = in_info(1);
      if (a.shape != b.shape || a.shape != out_info.shape)
        unsupported(model_, k, "broadcasting between different shapes is not supported");
      const Tensor &ta = value(op.inputs[0]), &tb = value(op.inputs[1]);
      const Tensor& y = define(op.outputs[0]);
      const Activation act = fused(model_, k, o.activation);
      if (op.code == OpCode::add) record_add(ctx_, seq_, ta, tb, y, uint32_t(out_info.elements()), act);
      else record_mul(ctx_, seq_, ta, tb, y, uint32_t(out_info.elements()), act);
      break;
    }
    case OpCode::relu: case OpCode::relu6: case OpCode::logistic: {
      const Activation act = op.code == OpCode::relu    ? Activation::relu
                             : op.code == OpCode::relu6 ? Activation::relu6
                                                        : Activation::sigmoid;
      const Tensor& x = value(op.inputs[0]);
      record_activation(ctx_, seq_, x, define(op.outputs[0]), uint32_t(out_info.elements()), act);
      break;
    }
    case OpCode::prelu: {
      const TensorInfo& x_info = in_info(0);
      const std::vector<float>& alpha = constant_floats(1);
      if (!is_chw(x_info)) unsupported(model_, k, "PReLU on a tensor that is not an image");
      const Chw s = chw_of(x_info);
      const bool per_channel = alpha.size() == s.c;  // else one slope per element
      if (!per_channel && alpha.size() != s.size()) unsupported(model_, k, "alpha shape does not broadcast to the input");
      const Tensor& alpha_t = constant(per_channel ? alpha : hwc_to_chw(alpha, s));
      const Tensor& x = value(op.inputs[0]);
      record_prelu(ctx_, seq_, x, s, alpha_t, per_channel, define(op.outputs[0]));
      break;
    }
    case OpCode::max_pool_2d: case OpCode::average_pool_2d: {
      const Chw is = need_chw(in_info(0)), os = need_chw(out_info);
      const Padding1d py = pad_1d(o.padding, is.h, uint32_t(o.filter_h), uint32_t(o.stride_h), 1);
      const Padding1d px = pad_1d(o.padding, is.w, uint32_t(o.filter_w), uint32_t(o.stride_w), 1);
      if (py.out != os.h || px.out != os.w || os.c != is.c) unsupported(model_, k, "output size does not match the padding");
      if (o.activation != tflite::Fused::none) unsupported(model_, k, "fused activation on pooling is not supported");
      Pool2dShape s{uint32_t(o.filter_h), uint32_t(o.filter_w), uint32_t(o.stride_h), uint32_t(o.stride_w),
                    py.before, px.before, op.code == OpCode::max_pool_2d ? PoolMode::max : PoolMode::average_valid};
      s.pb = int32_t(py.after), s.pr = int32_t(px.after);
      const Tensor& x = value(op.inputs[0]);
      record_pool2d(ctx_, seq_, x, define(op.outputs[0]), is.c, 1, is.h, is.w, s);
      break;
    }
    case OpCode::mean: {
      const Chw is = need_chw(in_info(0));
      std::vector<int32_t> axes = constant_ints(1);
      for (int32_t& a : axes) a = a < 0 ? a + 4 : a;
      std::sort(axes.begin(), axes.end());
      if (axes != std::vector<int32_t>{1, 2}) unsupported(model_, k, "only the mean over height and width is supported");
      const Tensor& x = value(op.inputs[0]);
      record_pool2d(ctx_, seq_, x, define(op.outputs[0]), is.c, 1, is.h, is.w, {is.h, is.w, 1, 1, 0, 0, PoolMode::average});
      break;
    }
    case OpCode::pad: {
      const Chw is = need_chw(in_info(0)), os = need_chw(out_info);
      const std::vector<int32_t>& pads = constant_ints(1);  // [4][2] in NHWC order
      if (pads.size() != 8 || pads[0] || pads[1]) unsupported(model_, k, "only padding of height, width and channels is supported");
      for (int32_t v : pads)
        if (v < 0) unsupported(model_, k, "negative padding");
      if (int32_t(is.h) + pads[2] + pads[3] != int32_t(os.h) || int32_t(is.w) + pads[4] + pads[5] != int32_t(os.w) ||
          int32_t(is.c) + pads[6] + pads[7] != int32_t(os.c))
        unsupported(model_, k, "padding does not match the output shape");
      const Tensor& x = value(op.inputs[0]);
      record_pad(ctx_, seq_, x, is, define(op.outputs[0]), os, uint32_t(pads[6]), uint32_t(pads[2]), uint32_t(pads[4]));
      break;
    }
    case OpCode::resize_bilinear: {
      const Chw is = need_chw(in_info(0)), os = need_chw(out_info);
      const std::vector<int32_t>& size = constant_ints(1);
      if (size.size() != 2 || size[0] != int32_t(os.h) || size[1] != int32_t(os.w) || os.c != is.c)
        unsupported(model_, k, "size does not match the output shape");
      const Tensor& x = value(op.inputs[0]);
      record_resize_bilinear(ctx_, seq_, x, is, define(op.outputs[0]), os.h, os.w, o.align_corners, o.half_pixel_centers);
      break;
    }
    case OpCode::depth_to_space: {
      const Chw is = need_chw(in_info(0)), os = need_chw(out_info);
      const uint32_t b = uint32_t(o.block_size);
      if (b == 0 || os.c * b * b != is.c || os.h != is.h * b || os.w != is.w * b)
        unsupported(model_, k, "block size does not match the shapes");
      const Tensor& x = value(op.inputs[0]);
      record_depth_to_space(ctx_, seq_, x, is, define(op.outputs[0]), b);
      break;
    }
    case OpCode::reshape: {
      const TensorInfo& x_info = in_info(0);
      if (x_info.elements() != out_info.elements()) unsupported(model_, k, "element counts differ");
      const Tensor& flat = nhwc(op.inputs[0], temporaries);  // the values in TFLite's order
      const Tensor& y = define(op.outputs[0]);
      if (layouts_agree(out_info)) seq_.copy(flat, y, out_info.elements() * 4);
      else record_hwc_to_chw(ctx_, seq_, flat, chw_of(out_info), y);
      break;
    }
    case OpCode::concatenation: {
      const std::size_t rank = out_info.shape.size();
      const int32_t axis = o.axis < 0 ? o.axis + int32_t(rank) : o.axis;
      if (axis < 0 || std::size_t(axis) >= rank) unsupported(model_, k, "bad axis");
      // Physical dimensions, outermost first: rank-4 tensors are [C][H][W] (N = 1 leads).
      std::vector<int> physical;
      if (is_chw(out_info)) physical = {0, 3, 1, 2};
      else for (std::size_t d = 0; d < rank; ++d) physical.push_back(int(d));
      const std::size_t position = std::find(physical.begin(), physical.end(), axis) - physical.begin();
      uint32_t outer = 1, inner = 1;
      for (std::size_t d = 0; d < position; ++d) outer *= uint32_t(out_info.shape[std::size_t(physical[d])]);
      for (std::size_t d = position + 1; d < rank; ++d) inner *= uint32_t(out_info.shape[std::size_t(physical[d])]);
      std::vector<const Tensor*> parts;
      for (std::size_t i = 0; i < op.inputs.size(); ++i) {
        if (in_info(i).shape.size() != rank) unsupported(model_, k, "inputs of different ranks");
        parts.push_back(&value(op.inputs[i]));
      }
      if (o.activation != tflite::Fused::none) unsupported(model_, k, "fused activation on concatenation is not supported");
      const Tensor& y = define(op.outputs[0]);
      uint32_t offset = 0;
      const uint32_t axis_out = uint32_t(out_info.shape[std::size_t(axis)]);
      for (std::size_t i = 0; i < parts.size(); ++i) {
        const uint32_t axis_in = uint32_t(in_info(i).shape[std::size_t(axis)]);
        record_copy_block(ctx_, seq_, *parts[i], y, outer, axis_in, axis_out, offset, inner);
        offset += axis_in;
      }
      if (offset != axis_out) unsupported(model_, k, "input sizes do not add up to the output");
      break;
    }
    case OpCode::fully_connected: {
      const TensorInfo& w_info = in_info(1);
      if (w_info.shape.size() != 2) unsupported(model_, k, "weights are not a matrix");
      const uint32_t outputs = uint32_t(w_info.shape[0]), inputs = uint32_t(w_info.shape[1]);
      const TensorInfo& x_info = in_info(0);
      if (inputs == 0 || x_info.elements() % inputs) unsupported(model_, k, "input size does not match the weights");
      const uint32_t rows = uint32_t(x_info.elements() / inputs);
      if (!layouts_agree(out_info)) unsupported(model_, k, "an image-shaped output is not supported");
      // y[rows][out] = x[rows][in] W^T + b: B = W^T, row-major [in][out], packed once.
      const std::vector<float>& w = constant_floats(1);
      std::vector<float> wt(w.size());
      for (uint32_t r = 0; r < outputs; ++r)
        for (uint32_t c = 0; c < inputs; ++c) wt[std::size_t(c) * outputs + r] = w[std::size_t(r) * inputs + c];
      const Tensor& wt_t = constant(std::move(wt));
      std::vector<float> bias(outputs, 0.f);
      if (op.inputs.size() > 2 && op.inputs[2] >= 0) bias = constant_floats(2);
      if (bias.size() != outputs) unsupported(model_, k, "bias does not match the outputs");
      const Tensor& bias_t = constant(std::move(bias));
      macs_ += double(rows) * outputs * inputs;
      const Tensor& x = nhwc(op.inputs[0], temporaries);
      gemm_.record(seq_, x, wt_t, &bias_t, define(op.outputs[0]), {rows, outputs, inputs}, BiasMode::per_column,
                   fused(model_, k, o.activation));
      break;
    }
    case OpCode::strided_slice: {
      const TensorInfo& x_info = in_info(0);
      const std::size_t rank = x_info.shape.size();
      const std::vector<int32_t> &begin = constant_ints(1), &end = constant_ints(2), &step = constant_ints(3);
      if (rank == 0 || rank > 4 || begin.size() != rank || end.size() != rank || step.size() != rank)
        unsupported(model_, k, "begin, end and strides must have one value per dimension (rank 1-4)");
      if (o.ellipsis_mask || o.new_axis_mask) unsupported(model_, k, "ellipsis and new-axis masks are not supported");
      // Per logical dimension: first index, step and count (TFLite's clamping rules).
      std::vector<int64_t> first(rank), count(rank);
      for (std::size_t d = 0; d < rank; ++d) {
        const int64_t size = x_info.shape[d], s = step[d];
        if (s == 0) unsupported(model_, k, "zero stride");
        auto clamp_index = [&](int64_t v) {
          if (v < 0) v += size;
          return s > 0 ? std::clamp<int64_t>(v, 0, size) : std::clamp<int64_t>(v, -1, size - 1);
        };
        int64_t b = (o.begin_mask >> d) & 1 ? (s > 0 ? 0 : size - 1) : clamp_index(begin[d]);
        int64_t e = (o.end_mask >> d) & 1 ? (s > 0 ? size : -1) : clamp_index(end[d]);
        if ((o.shrink_axis_mask >> d) & 1) {
          b = begin[d] < 0 ? begin[d] + size : begin[d];
          if (b < 0 || b >= size) unsupported(model_, k, "shrunk index out of range");
          e = b + 1;
        }
        first[d] = b;
        count[d] = s > 0 ? std::max<int64_t>(0, (e - b + s - 1) / s) : std::max<int64_t>(0, (b - e + (-s) - 1) / (-s));
        if ((o.shrink_axis_mask >> d) & 1) count[d] = 1;
      }
      // Input strides per logical dimension in its physical layout.
      std::vector<int64_t> in_stride(rank);
      if (is_chw(x_info)) {
        const int64_t H = x_info.shape[1], W = x_info.shape[2];
        in_stride = {0, W, 1, H * W};  // n (batch 1), h, w, c of [C][H][W]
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
      if (is_chw(out_info)) {
        if (kept.size() != 4) unsupported(model_, k, "output rank does not match");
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
      if (elements != out_info.elements()) unsupported(model_, k, "computed slice does not match the output shape");
      const Tensor& x = value(op.inputs[0]);
      if (elements > 0) record_strided_gather(ctx_, seq_, x, define(op.outputs[0]), g);
      else define(op.outputs[0]);
      break;
    }
    default: unsupported(model_, k, "not implemented on the engine");
  }
  for (const Tensor* t : temporaries) pool_.release(*t);
}

std::vector<std::vector<float>> TfliteNetwork::run(const std::vector<std::vector<float>>& inputs) {
  if (inputs.size() != inputs_.size())
    throw Error(model_.path + ": expected " + std::to_string(inputs_.size()) + " inputs, got " + std::to_string(inputs.size()));
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const TensorInfo& info = model_.tensor(model_.inputs[i]);
    if (inputs[i].size() != info.elements())
      throw Error(model_.path + ": input '" + info.name + "' needs " + std::to_string(info.elements()) + " values, got " +
                  std::to_string(inputs[i].size()));
    const std::vector<float> data = is_chw(info) ? hwc_to_chw(inputs[i], chw_of(info)) : inputs[i];
    inputs_[i]->upload<float>(data);
  }
  seq_.submit();
  std::vector<std::vector<float>> outputs;
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const TensorInfo& info = model_.tensor(model_.outputs[i]);
    std::vector<float> v(info.elements());
    outputs_[i]->read(v.data(), v.size() * 4);
    outputs.push_back(is_chw(info) ? chw_to_hwc(v, chw_of(info)) : v);
  }
  return outputs;
}

}  // namespace vkm::models
