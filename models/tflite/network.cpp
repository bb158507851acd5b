#include "models/tflite/network.hpp"

#include <algorithm>

#include "compute/context.hpp"
#include "compute/conv2d_c4.hpp"
#include "compute/device.hpp"
#include "compute/elementwise.hpp"
#include "compute/error.hpp"
#include "compute/quotient.hpp"
#include "compute/layout_ops.hpp"
#include "models/formats/npz.hpp"
#include "models/tflite/layout.hpp"
#include "models/tflite/operator.hpp"

namespace vkm::models::tflite {
namespace {

namespace fmt = formats::tflite;
using fmt::OpCode;
using fmt::TensorInfo;

[[noreturn]] void unsupported(const fmt::Model& m, std::size_t op, const std::string& what) {
  throw formats::FormatError(m.path + ": operator " + std::to_string(op) + " (" +
                        fmt::op_name(int32_t(m.operators[op].code)) + "): " + what);
}

Activation fused(const fmt::Model& m, std::size_t op, fmt::Fused f) {
  switch (f) {
    case fmt::Fused::none: return Activation::none;
    case fmt::Fused::relu: return Activation::relu;
    case fmt::Fused::relu6: return Activation::relu6;
    default: unsupported(m, op, "fused activation " + std::to_string(int(f)) + " is not supported");
  }
}

}  // namespace

Network::Layout Network::layout_for(const Context& ctx) {
  return runs_channel_quads(ctx.device().info(), "VKMOCAP_TFLITE_LAYOUT") ? Layout::c4 : Layout::plain;
}

Network::Network(Context& ctx, const Gemm& gemm, fmt::Model model, const std::vector<std::size_t>& outputs_needed)
    : Network(ctx, gemm, std::move(model), outputs_needed, layout_for(ctx)) {}

Network::Network(Context& ctx, const Gemm& gemm, fmt::Model model, const std::vector<std::size_t>& outputs_needed,
                 Layout layout, uint32_t batch, std::shared_ptr<TensorPool> pool)
    : Network(ctx, gemm, std::move(model), outputs_needed, layout, batch, std::make_shared<Weights>(),
              pool ? std::move(pool) : std::make_shared<TensorPool>(ctx)) {}

namespace {

// other's graph at batch 1 again (every activation of a batch network leads with its batch).
fmt::Model unbatched(const fmt::Model& model, uint32_t batch) {
  fmt::Model m = model;
  if (batch > 1)
    for (TensorInfo& t : m.tensors)
      if (!t.constant) t.shape[0] = 1;
  return m;
}

}  // namespace

Network::Network(const Network& other, uint32_t batch)
    : Network(other.ctx_, other.gemm_, unbatched(other.model_, other.batch_), other.outputs_needed_, other.layout_, batch,
              other.weights_, other.pool_) {}

Network::Network(Context& ctx, const Gemm& gemm, fmt::Model model, const std::vector<std::size_t>& outputs_needed,
                 Layout layout, uint32_t batch, std::shared_ptr<Weights> weights, std::shared_ptr<TensorPool> pool)
    : ctx_(ctx), gemm_(gemm), model_(std::move(model)), layout_(layout), batch_(batch), seq_(ctx), pool_(std::move(pool)),
      outputs_needed_(outputs_needed), weights_(std::move(weights)) {
  if (layout_ == Layout::c4 && !ctx_.device().info().runs_shuffle_kernels())
    throw Error(model_.path + ": the C4 layout needs subgroup shuffles, which this device lacks");
  if (batch_ == 0) throw Error(model_.path + ": a batch of no images");
  const std::size_t n = model_.tensors.size();
  values_.assign(n, nullptr);
  quads_.assign(n, nullptr);
  quads_pooled_.assign(n, false);
  last_use_.assign(n, -1);
  is_output_.assign(n, false);
  pooled_.assign(n, false);
  find_needed_operators(outputs_needed);
  for (std::size_t k = 0; k < model_.operators.size(); ++k)
    for (int32_t t : model_.operators[k].inputs)
      if (t >= 0 && needed_[k]) last_use_[std::size_t(t)] = int(k);
  for (std::size_t i = 0; i < model_.outputs.size(); ++i)
    if (outputs_wanted_[i]) is_output_[std::size_t(model_.outputs[i])] = true;
  for (const TensorInfo& t : model_.tensors)
    if (!t.constant && t.shape.size() == 4 && t.shape[0] != 1)
      throw formats::FormatError(model_.path + ": tensor '" + t.name + "' has batch " + std::to_string(t.shape[0]) +
                            "; only batch 1 graphs are supported");
  if (batch_ > 1) set_batch();
  for (int32_t t : model_.inputs) {
    const TensorInfo& info = model_.tensor(t);
    if (info.type != fmt::TensorType::float32) throw formats::FormatError(model_.path + ": input '" + info.name + "' is not float32");
    // An image goes up in channel quads where the graph runs on them (run() converts on the host).
    const bool quads = may_define_quads(t);
    owned_.push_back(std::make_unique<Tensor>(ctx_, (quads ? chw_of(info).quad_floats() : std::max<std::size_t>(info.elements(), 1)) * 4));
    (quads ? quads_ : values_)[std::size_t(t)] = owned_.back().get();
    inputs_.push_back(owned_.back().get());
    input_quads_.push_back(quads);
  }
  find_fusions();
  record();
  for (std::size_t i = 0; i < model_.outputs.size(); ++i) {
    const int32_t t = model_.outputs[i];
    if (outputs_wanted_[i] && !values_[std::size_t(t)])
      throw formats::FormatError(model_.path + ": output '" + model_.tensor(t).name + "' is never computed");
    outputs_.push_back(outputs_wanted_[i] ? values_[std::size_t(t)] : nullptr);
  }
}

void Network::set_batch() {
  // Every activation becomes [batch, ...]: the recorders read the batch from
  // the shapes (chw_of's n; the element counts of row-major tensors). That
  // holds only where an activation's leading dimension is the batch.
  for (TensorInfo& t : model_.tensors) {
    if (t.constant) continue;
    if (t.shape.empty() || t.shape[0] != 1)
      throw formats::FormatError(model_.path + ": tensor '" + t.name +
                                 "' does not lead with a batch dimension of 1; the graph cannot run batches");
    t.shape[0] = int32_t(batch_);
  }
}

void Network::find_needed_operators(const std::vector<std::size_t>& outputs_needed) {
  outputs_wanted_.assign(model_.outputs.size(), outputs_needed.empty());
  for (std::size_t i : outputs_needed) {
    if (i >= model_.outputs.size())
      throw Error(model_.path + ": output " + std::to_string(i) + " requested, the graph has " +
                  std::to_string(model_.outputs.size()));
    outputs_wanted_[i] = true;
  }
  // Backwards from the needed outputs: an operator is needed when a needed
  // tensor is one of its outputs, and then so are its inputs.
  std::vector<bool> tensor_needed(model_.tensors.size(), false);
  for (std::size_t i = 0; i < model_.outputs.size(); ++i)
    if (outputs_wanted_[i]) tensor_needed[std::size_t(model_.outputs[i])] = true;
  needed_.assign(model_.operators.size(), false);
  for (std::size_t k = model_.operators.size(); k-- > 0;) {
    const fmt::Operator& op = model_.operators[k];
    for (int32_t t : op.outputs)
      if (t >= 0 && tensor_needed[std::size_t(t)]) needed_[k] = true;
    if (!needed_[k]) continue;
    for (int32_t t : op.inputs)
      if (t >= 0) tensor_needed[std::size_t(t)] = true;
  }
}

Network::~Network() = default;

const Tensor& Network::constant(std::vector<float> v) {
  if (v.empty()) v.push_back(0.f);
  owned_.push_back(std::make_unique<Tensor>(Tensor::from<float>(ctx_, v)));
  return *owned_.back();
}

const Tensor& Network::constant_indices(const std::vector<int32_t>& v) {
  // (an empty list still gets a buffer to bind)
  std::vector<uint32_t> indices(std::max<std::size_t>(v.size(), 1), 0u);
  std::copy(v.begin(), v.end(), indices.begin());
  owned_.push_back(std::make_unique<Tensor>(Tensor::from<uint32_t>(ctx_, indices)));
  return *owned_.back();
}

const Tensor& Network::value(int32_t t) {
  if (t < 0) throw formats::FormatError(model_.path + ": a required input is missing");
  if (values_[std::size_t(t)]) return *values_[std::size_t(t)];
  const TensorInfo& info = model_.tensor(t);
  if (const Tensor* q = quads_[std::size_t(t)]) {
    // Computed in C4: this reader wants it plain (a copy kept until its last
    // reader, or for good where it is a graph output: define() decides).
    const Chw s = chw_of(info);
    const Tensor& plain = define(t);
    record_from_c4(ctx_, seq_, *q, plain, s.c, uint32_t(s.pixels()));
    return plain;
  }
  if (!info.constant)
    throw formats::FormatError(model_.path + ": tensor '" + info.name + "' is read before it is computed");
  if (info.values.empty()) throw formats::FormatError(model_.path + ": tensor '" + info.name + "' is not a float tensor");
  // A constant operand (of ADD, MUL, ...) goes to the device in the engine's layout.
  values_[std::size_t(t)] = &constant(is_chw(info) ? hwc_to_chw(info.values, chw_of(info)) : info.values);
  return *values_[std::size_t(t)];
}

const Tensor& Network::define(int32_t t) {
  const std::size_t floats = std::max<std::size_t>(model_.tensor(t).elements(), 1);
  if (is_output_[std::size_t(t)]) {
    owned_.push_back(std::make_unique<Tensor>(ctx_, floats * 4));
    values_[std::size_t(t)] = owned_.back().get();
  } else {
    values_[std::size_t(t)] = &pool_->acquire(floats);
    pooled_[std::size_t(t)] = true;
  }
  return *values_[std::size_t(t)];
}

const Tensor& Network::quads(int32_t t) {
  if (t < 0) throw formats::FormatError(model_.path + ": a required input is missing");
  if (quads_[std::size_t(t)]) return *quads_[std::size_t(t)];
  const TensorInfo& info = model_.tensor(t);
  if (!is_chw(info)) throw formats::FormatError(model_.path + ": tensor '" + info.name + "' is not an image");
  const Chw s = chw_of(info);
  if (info.constant && !values_[std::size_t(t)]) {
    if (info.values.empty()) throw formats::FormatError(model_.path + ": tensor '" + info.name + "' is not a float tensor");
    quads_[std::size_t(t)] = &constant(hwc_to_c4(info.values, s));
    return *quads_[std::size_t(t)];
  }
  const Tensor& plain = value(t);  // (the graph's inputs, and what plain operators computed)
  const Tensor& q = pool_->acquire(s.quad_floats());
  record_to_c4(ctx_, seq_, plain, q, s.c, uint32_t(s.pixels()));
  quads_[std::size_t(t)] = &q;
  quads_pooled_[std::size_t(t)] = true;
  return q;
}

bool Network::may_define_quads(int32_t t) const {
  // (the C4 kernels split texel indices with float divisions, exact below
  // 2^22: larger images stay plain)
  return layout_ == Layout::c4 && t >= 0 && is_chw(model_.tensor(t)) &&
         chw_of(model_.tensor(t)).quad_floats() / 4 < kFloatQuotientLimit;
}

const Tensor& Network::define_quads(int32_t t) {
  if (!may_define_quads(t)) throw Error(model_.path + ": tensor '" + model_.tensor(t).name + "' cannot be C4");
  quads_[std::size_t(t)] = &pool_->acquire(chw_of(model_.tensor(t)).quad_floats());
  quads_pooled_[std::size_t(t)] = true;
  return *quads_[std::size_t(t)];
}

const Tensor& Network::nhwc(int32_t t, std::vector<const Tensor*>& temporaries) {
  if (t >= 0 && !values_[std::size_t(t)] && quads_[std::size_t(t)]) {
    // Only on channel quads: straight to TFLite's order.
    const TensorInfo& info = model_.tensor(t);
    const Tensor& out = pool_->acquire(std::max<std::size_t>(info.elements(), 1));
    record_c4_to_hwc(ctx_, seq_, *quads_[std::size_t(t)], chw_of(info), out);
    temporaries.push_back(&out);
    return out;
  }
  const Tensor& v = value(t);
  const TensorInfo& info = model_.tensor(t);
  if (layouts_agree(info)) return v;
  const Tensor& out = pool_->acquire(info.elements());
  record_chw_to_hwc(ctx_, seq_, v, chw_of(info), out);
  temporaries.push_back(&out);
  return out;
}

void Network::find_fusions() {
  const std::size_t ops = model_.operators.size(), tensors = model_.tensors.size();
  add_of_.assign(ops, -1);
  prelu_of_.assign(ops, -1);
  pad_of_.assign(ops, -1);
  resize_of_.assign(ops, -1);
  fused_away_.assign(ops, false);
  std::vector<int> readers(tensors, 0), reader(tensors, -1), producer(tensors, -1);
  std::vector<std::vector<int>> readers_of(tensors);  // the operators that read each tensor, once each
  for (std::size_t k = 0; k < ops; ++k) {
    if (!needed_[k]) continue;
    for (int32_t t : model_.operators[k].inputs)
      if (t >= 0) {
        ++readers[std::size_t(t)], reader[std::size_t(t)] = int(k);
        if (readers_of[std::size_t(t)].empty() || readers_of[std::size_t(t)].back() != int(k))
          readers_of[std::size_t(t)].push_back(int(k));
      }
    for (int32_t t : model_.operators[k].outputs)
      if (t >= 0) producer[std::size_t(t)] = int(k);
  }
  // The operator that alone reads tensor t, if it is of this kind (else -1).
  auto sole_reader = [&](int32_t t, OpCode code) {
    if (t < 0 || is_output_[std::size_t(t)] || readers[std::size_t(t)] != 1) return -1;
    const int j = reader[std::size_t(t)];
    return model_.operators[std::size_t(j)].code == code ? j : -1;
  };
  // x -> PAD (height and width only, zeros) -> convolutions: each
  // convolution pads instead (its kernels read zeros outside the input
  // anyway), which saves writing and reading the padded copy. Every reader
  // must be a convolution that takes the padded tensor as its input (the
  // pose detector's heads read one PAD with two).
  for (std::size_t k = 0; k < ops; ++k) {
    const fmt::Operator& pad = model_.operators[k];
    if (!needed_[k] || pad.code != OpCode::pad || pad.inputs.size() < 2 || pad.inputs[0] < 0 || pad.inputs[1] < 0 || pad.outputs.empty())
      continue;
    const TensorInfo& amounts = model_.tensor(pad.inputs[1]);
    if (!amounts.constant || amounts.integers.size() != 8 || !is_chw(model_.tensor(pad.inputs[0]))) continue;
    const std::vector<int32_t>& a = amounts.integers;
    if (a[0] || a[1] || a[6] || a[7] || std::any_of(a.begin(), a.end(), [](int32_t v) { return v < 0 || v > 64; })) continue;
    const int32_t padded = pad.outputs[0];
    if (padded < 0 || is_output_[std::size_t(padded)] || readers_of[std::size_t(padded)].empty()) continue;
    const bool all_convolutions = std::all_of(
        readers_of[std::size_t(padded)].begin(), readers_of[std::size_t(padded)].end(), [&](int j) {
          const fmt::Operator& conv = model_.operators[std::size_t(j)];
          return (conv.code == OpCode::conv_2d || conv.code == OpCode::depthwise_conv_2d) && !conv.inputs.empty() &&
                 conv.inputs[0] == padded && std::count(conv.inputs.begin(), conv.inputs.end(), padded) == 1;
        });
    if (!all_convolutions) continue;
    fused_away_[k] = true;
    for (const int j : readers_of[std::size_t(padded)]) {
      pad_of_[std::size_t(j)] = int(k);
      int& last = last_use_[std::size_t(pad.inputs[0])];
      last = std::max(last, j);  // the convolution reads the PAD's input
    }
  }
  for (std::size_t k = 0; k < ops; ++k) {
    const fmt::Operator& conv = model_.operators[k];
    if (!needed_[k] || conv.code != OpCode::conv_2d || conv.options.activation != fmt::Fused::none || conv.outputs.empty()) continue;
    int32_t t = conv.outputs[0];
    if (t < 0 || !is_chw(model_.tensor(t))) continue;
    // y = conv(x) + s: s must be computed before the convolution runs.
    if (const int j = sole_reader(t, OpCode::add); j >= 0) {
      const fmt::Operator& add = model_.operators[std::size_t(j)];
      const int32_t other = add.inputs.size() == 2 ? (add.inputs[0] == t ? add.inputs[1] : add.inputs[0]) : -1;
      const bool ready = other >= 0 && other != t && !model_.tensor(other).constant && producer[std::size_t(other)] < int(k);
      if (ready && model_.tensor(other).shape == model_.tensor(t).shape &&
          model_.tensor(add.outputs[0]).shape == model_.tensor(t).shape) {
        add_of_[k] = j;
        fused_away_[std::size_t(j)] = true;
        if (add.options.activation != fmt::Fused::none) continue;  // ReLU/ReLU6 taken, no PReLU after it
        t = add.outputs[0];
      }
    }
    if (const int j = sole_reader(t, OpCode::prelu); j >= 0) {
      const fmt::Operator& prelu = model_.operators[std::size_t(j)];
      // Per-channel slopes only (TFLite shapes them [1, 1, C] for an NHWC input).
      if (prelu.inputs.size() < 2 || prelu.inputs[0] != t || prelu.inputs[1] < 0) continue;
      const TensorInfo& alpha = model_.tensor(prelu.inputs[1]);
      if (!alpha.constant || alpha.values.size() != chw_of(model_.tensor(t)).c) continue;
      prelu_of_[k] = j;
      fused_away_[std::size_t(j)] = true;
    }
  }
  // x -> RESIZE_BILINEAR -> 1x1 CONV_2D (stride 1) -> [+ s] [act]: the
  // convolution runs on x and the resize on its output, adding s and
  // applying the activation (ReLU, ReLU6 or none: the resize's epilogue has
  // no other). The pose detector's feature pyramid upsamples 1152 channels
  // from 7x7 and then reduces them to 192: 4x fewer pixels for the GEMM and
  // 6x fewer channels to resize.
  for (std::size_t k = 0; k < ops; ++k) {
    const fmt::Operator& resize = model_.operators[k];
    if (!needed_[k] || resize.code != OpCode::resize_bilinear || resize.inputs.empty() || resize.inputs[0] < 0 ||
        resize.outputs.empty() || !is_chw(model_.tensor(resize.inputs[0])) || !is_chw(model_.tensor(resize.outputs[0])))
      continue;
    const int j = sole_reader(resize.outputs[0], OpCode::conv_2d);
    if (j < 0) continue;
    const fmt::Operator& conv = model_.operators[std::size_t(j)];
    if (conv.inputs.size() < 2 || conv.inputs[0] != resize.outputs[0] || conv.inputs[1] < 0 || prelu_of_[std::size_t(j)] >= 0 ||
        pad_of_[std::size_t(j)] >= 0)
      continue;
    const std::vector<int32_t>& filter = model_.tensor(conv.inputs[1]).shape;
    if (filter.size() != 4 || filter[1] != 1 || filter[2] != 1 || conv.options.stride_h != 1 || conv.options.stride_w != 1)
      continue;
    const fmt::Fused act = add_of_[std::size_t(j)] >= 0 ? model_.operators[std::size_t(add_of_[std::size_t(j)])].options.activation
                                                        : conv.options.activation;
    if (act != fmt::Fused::none && act != fmt::Fused::relu && act != fmt::Fused::relu6) continue;
    resize_of_[std::size_t(j)] = int(k);
    fused_away_[k] = true;
    int& last = last_use_[std::size_t(resize.inputs[0])];
    last = std::max(last, j);  // the convolution reads the resize's input
  }
}

void Network::record() {
  for (std::size_t k = 0; k < model_.operators.size(); ++k) {
    seq_.set_label(std::string(fmt::op_name(int32_t(model_.operators[k].code))) + " " + std::to_string(k));
    if (needed_[k] && !fused_away_[k]) record_op(k);
    release_after(k);
  }
  // Graph outputs computed in C4 go to their own tensors at the end, in
  // TFLite's order already.
  seq_.set_label("outputs");
  std::vector<bool> converted(model_.tensors.size(), false);  // per tensor (a graph may list one output twice)
  for (std::size_t i = 0; i < model_.outputs.size(); ++i) {
    const int32_t t = model_.outputs[i];
    if (!outputs_wanted_[i] || values_[std::size_t(t)] || !quads_[std::size_t(t)]) continue;
    const Tensor& quads = *quads_[std::size_t(t)];
    record_c4_to_hwc(ctx_, seq_, quads, chw_of(model_.tensor(t)), define(t));  // (an output: its own tensor)
    converted[std::size_t(t)] = true;
  }
  output_nhwc_.assign(model_.outputs.size(), false);
  for (std::size_t i = 0; i < model_.outputs.size(); ++i) output_nhwc_[i] = converted[std::size_t(model_.outputs[i])];
  seq_.set_label("");
}

void Network::release_after(std::size_t k) {
  // A convolution with a PAD or RESIZE_BILINEAR folded in also reads its input.
  std::vector<int32_t> reads = model_.operators[k].inputs;
  for (const int folded : {pad_of_[k], resize_of_[k]})
    if (folded >= 0) {
      const std::vector<int32_t>& folded_inputs = model_.operators[std::size_t(folded)].inputs;
      reads.insert(reads.end(), folded_inputs.begin(), folded_inputs.end());
    }
  for (int32_t t : reads) {
    if (t < 0 || last_use_[std::size_t(t)] != int(k)) continue;
    // (flags cleared: an operator may read one tensor twice, x + x)
    if (pooled_[std::size_t(t)]) pool_->release(*values_[std::size_t(t)]), pooled_[std::size_t(t)] = false;
    // (a graph output's C4 value is read once more, at the end of the graph)
    if (quads_pooled_[std::size_t(t)] && !is_output_[std::size_t(t)])
      pool_->release(*quads_[std::size_t(t)]), quads_pooled_[std::size_t(t)] = false;
  }
}

void Network::record_op(std::size_t k) {
  const OperatorKind* kind = find_operator_kind(model_.operators[k].code);
  if (!kind) unsupported(model_, k, "not implemented on the engine");
  OperatorRecorder recorder(*this, k);
  kind->record(recorder);
}

OperatorRecorder::OperatorRecorder(Network& net, std::size_t index)
    : model(net.model_), op(net.model_.operators[index]), options(op.options), ctx(net.ctx_), seq(net.seq_),
      gemm(net.gemm_), pool(*net.pool_), macs(net.macs_), net_(net), index_(index) {}

OperatorRecorder::~OperatorRecorder() {
  for (const Tensor* t : temporaries_) pool.release(*t);
}

const TensorInfo& OperatorRecorder::in_info(std::size_t i) const {
  if (i >= op.inputs.size() || op.inputs[i] < 0) unsupported("input " + std::to_string(i) + " is missing");
  return model.tensor(op.inputs[i]);
}

const TensorInfo& OperatorRecorder::out_info() const { return model.tensor(op.outputs[0]); }

Chw OperatorRecorder::need_chw(const TensorInfo& t) const {
  if (!is_chw(t)) unsupported("expects a rank-4 tensor, '" + t.name + "' has rank " + std::to_string(t.shape.size()));
  return chw_of(t);
}

const std::vector<float>& OperatorRecorder::constant_floats(std::size_t i) const {
  const TensorInfo& t = in_info(i);
  if (!t.constant || t.values.size() != t.elements()) unsupported("input '" + t.name + "' must be a float constant");
  return t.values;
}

const std::vector<int32_t>& OperatorRecorder::constant_ints(std::size_t i) const {
  const TensorInfo& t = in_info(i);
  if (!t.constant || t.integers.size() != t.elements()) unsupported("input '" + t.name + "' must be an int32 constant");
  return t.integers;
}

Activation OperatorRecorder::fused(fmt::Fused f) const { return tflite::fused(model, index_, f); }
const Tensor& OperatorRecorder::value(int32_t t) { return net_.value(t); }
const Tensor& OperatorRecorder::define(int32_t t) { return net_.define(t); }
const Tensor& OperatorRecorder::quads(int32_t t) { return net_.quads(t); }
const Tensor& OperatorRecorder::define_quads(int32_t t) { return net_.define_quads(t); }
bool OperatorRecorder::may_define_quads(int32_t t) const { return net_.may_define_quads(t); }
bool OperatorRecorder::has_quads(int32_t t) const { return t >= 0 && net_.quads_[std::size_t(t)]; }
const Tensor& OperatorRecorder::nhwc(int32_t t) { return net_.nhwc(t, temporaries_); }
const Tensor& OperatorRecorder::constant(std::vector<float> values) { return net_.constant(std::move(values)); }
const Tensor& OperatorRecorder::constant_indices(const std::vector<int32_t>& values) {
  return net_.constant_indices(values);
}

namespace {

template <class T>
const T& get_or_make(std::map<std::pair<std::size_t, int>, std::unique_ptr<T>>& objects, std::pair<std::size_t, int> key,
                     const std::function<std::unique_ptr<T>()>& make) {
  std::unique_ptr<T>& object = objects[key];
  if (!object) object = make();
  return *object;
}

}  // namespace

const Conv2d& OperatorRecorder::conv(const std::function<std::unique_ptr<Conv2d>()>& make) {
  return get_or_make(net_.weights_->convs, {index_, made_[0]++}, make);
}

const Conv2dC4& OperatorRecorder::conv_c4(const std::function<std::unique_ptr<Conv2dC4>()>& make) {
  return get_or_make(net_.weights_->convs_c4, {index_, made_[1]++}, make);
}

const DepthwiseConvC4& OperatorRecorder::depthwise_c4(const std::function<std::unique_ptr<DepthwiseConvC4>()>& make) {
  return get_or_make(net_.weights_->depthwise_c4, {index_, made_[2]++}, make);
}

const Tensor& OperatorRecorder::shared_constant(const std::function<std::vector<float>()>& values) {
  const std::function<std::unique_ptr<Tensor>()> make = [&] {
    std::vector<float> v = values();
    if (v.empty()) v.push_back(0.f);
    return std::make_unique<Tensor>(Tensor::from<float>(ctx, v));
  };
  return get_or_make(net_.weights_->constants, {index_, made_[3]++}, make);
}

const fmt::Operator* OperatorRecorder::fused_add() const {
  const int j = net_.add_of_[index_];
  return j >= 0 ? &model.operators[std::size_t(j)] : nullptr;
}

const fmt::Operator* OperatorRecorder::fused_pad() const {
  const int j = net_.pad_of_[index_];
  return j >= 0 ? &model.operators[std::size_t(j)] : nullptr;
}

const fmt::Operator* OperatorRecorder::fused_resize() const {
  const int j = net_.resize_of_[index_];
  return j >= 0 ? &model.operators[std::size_t(j)] : nullptr;
}

const fmt::Operator* OperatorRecorder::fused_prelu() const {
  const int j = net_.prelu_of_[index_];
  return j >= 0 ? &model.operators[std::size_t(j)] : nullptr;
}

void OperatorRecorder::unsupported(const std::string& what) const { tflite::unsupported(model, index_, what); }

std::size_t Network::largest_layer_bytes() const {
  auto bytes = [&](int32_t t) -> std::size_t {
    if (t < 0 || model_.tensor(t).constant) return 0;
    const TensorInfo& info = model_.tensor(t);
    return 4 * (quads_[std::size_t(t)] ? chw_of(info).quad_floats() : info.elements());
  };
  std::size_t largest = 0;
  for (std::size_t k = 0; k < model_.operators.size(); ++k) {
    if (!needed_[k] || fused_away_[k]) continue;  // (a folded PAD's output is never made)
    std::size_t layer = 0;
    std::vector<int32_t> inputs = model_.operators[k].inputs;
    // A convolution with a PAD or resize folded in reads the folded operator's
    // input; the tensor between them is never made.
    for (const int folded : {pad_of_[k], resize_of_[k]})
      if (folded >= 0 && !inputs.empty()) inputs[0] = model_.operators[std::size_t(folded)].inputs[0];
    for (int32_t t : inputs) layer += bytes(t);
    for (int32_t t : model_.operators[k].outputs) layer += bytes(t);
    largest = std::max(largest, layer);
  }
  return largest;
}

std::vector<std::vector<float>> Network::run(const std::vector<std::vector<float>>& inputs) {
  if (inputs.size() != inputs_.size())
    throw Error(model_.path + ": expected " + std::to_string(inputs_.size()) + " inputs, got " + std::to_string(inputs.size()));
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const TensorInfo& info = model_.tensor(model_.inputs[i]);
    if (inputs[i].size() != info.elements())
      throw Error(model_.path + ": input '" + info.name + "' needs " + std::to_string(info.elements()) + " values, got " +
                  std::to_string(inputs[i].size()));
    const std::vector<float> data = input_quads_[i] ? hwc_to_c4(inputs[i], chw_of(info))
                                    : is_chw(info)   ? hwc_to_chw(inputs[i], chw_of(info))
                                                     : inputs[i];
    inputs_[i]->upload<float>(data);
  }
  seq_.submit();
  std::vector<std::vector<float>> outputs;
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    if (!outputs_[i]) {
      outputs.emplace_back();
      continue;
    }
    const TensorInfo& info = model_.tensor(model_.outputs[i]);
    std::vector<float> v(info.elements());
    outputs_[i]->read(v.data(), v.size() * 4);
    outputs.push_back(is_chw(info) && !output_nhwc_[i] ? chw_to_hwc(v, chw_of(info)) : v);
  }
  return outputs;
}

}  // namespace vkm::models::tflite
