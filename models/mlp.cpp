#include "models/mlp.hpp"

#include <cmath>
#include <random>

#include "compute/error.hpp"
#include "compute/layout_ops.hpp"
#include "models/formats/npz.hpp"

namespace vkm::models {
namespace {

std::unique_ptr<Tensor> tensor_of(Context& ctx, const float* data, std::size_t count) {
  auto t = std::make_unique<Tensor>(ctx, std::max<std::size_t>(count, 1) * 4);
  if (count) t->write(data, count * 4);
  return t;
}

std::unique_ptr<Tensor> zeros(Context& ctx, std::size_t count) {
  std::vector<float> z(std::max<std::size_t>(count, 1), 0.f);
  return tensor_of(ctx, z.data(), z.size());
}

std::vector<uint32_t> sizes_of(const MlpWeights& w) {
  if (w.layers() == 0) throw Error("MLP: no layers");
  std::vector<uint32_t> sizes{w.inputs()};
  for (std::size_t l = 0; l < w.layers(); ++l) {
    if (w.weight[l].cols() != sizes.back() || w.bias[l].size() != w.weight[l].rows())
      throw Error("MLP: layer " + std::to_string(l) + " does not fit the previous one");
    sizes.push_back(uint32_t(w.weight[l].rows()));
  }
  return sizes;
}

// Rows of a (B, n) matrix as [n][padded] columns, zero-padded.
std::vector<float> columns(const MatrixRF& rows, uint32_t padded) {
  std::vector<float> out(std::size_t(rows.cols()) * padded, 0.f);
  for (Eigen::Index b = 0; b < rows.rows(); ++b)
    for (Eigen::Index i = 0; i < rows.cols(); ++i) out[std::size_t(i) * padded + std::size_t(b)] = rows(b, i);
  return out;
}

}  // namespace

MlpWeights MlpWeights::initial(const std::vector<uint32_t>& sizes, uint32_t seed) {
  if (sizes.size() < 2) throw Error("MLP: needs at least an input and an output size");
  std::mt19937 rng(seed);
  MlpWeights w;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    // He initialisation for ReLU layers: N(0, 2 / fan_in), by Box-Muller on the
    // generator's raw words so that the values do not depend on the library.
    const double sd = std::sqrt(2.0 / sizes[l]);
    MatrixRF m(sizes[l + 1], sizes[l]);
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      const double u1 = (double(rng()) + 1.0) / 4294967297.0, u2 = double(rng()) / 4294967296.0;
      m.data()[i] = float(sd * std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2));
    }
    w.weight.push_back(std::move(m));
    w.bias.push_back(Eigen::VectorXf::Zero(sizes[l + 1]));
  }
  return w;
}

void MlpWeights::save(const std::string& path, const std::map<std::string, double>& meta) const {
  std::map<std::string, formats::NpzEntry> arrays;
  for (std::size_t l = 0; l < layers(); ++l) {
    formats::NpzEntry w{{std::size_t(weight[l].rows()), std::size_t(weight[l].cols())}, {}, true};
    for (Eigen::Index i = 0; i < weight[l].size(); ++i) w.values.push_back(weight[l].data()[i]);
    formats::NpzEntry b{{std::size_t(bias[l].size())}, {}, true};
    for (Eigen::Index i = 0; i < bias[l].size(); ++i) b.values.push_back(bias[l][i]);
    arrays["layer" + std::to_string(l) + ".weight"] = std::move(w);
    arrays["layer" + std::to_string(l) + ".bias"] = std::move(b);
  }
  for (const auto& [name, value] : meta) arrays["meta." + name] = formats::NpzEntry{{}, {value}, false};
  formats::write_npz(path, arrays);
}

MlpWeights MlpWeights::load(const std::string& path) {
  const formats::NpzFile f = formats::read_npz(path);
  MlpWeights w;
  for (std::size_t l = 0;; ++l) {
    const std::string key = "layer" + std::to_string(l);
    if (!f.count(key + ".weight")) break;
    if (!f.count(key + ".bias")) throw formats::FormatError(path + ": '" + key + ".bias' is missing");
    const formats::NpyArray& a = f.at(key + ".weight");
    const formats::NpyArray& b = f.at(key + ".bias");
    if (a.shape.size() != 2 || b.shape.size() != 1 || b.shape[0] != a.shape[0] || a.shape[0] == 0 || a.shape[1] == 0)
      throw formats::FormatError(path + ": '" + key + "' must be a (out, in) weight and an (out) bias");
    if (l > 0 && a.shape[1] != std::size_t(w.weight.back().rows()))
      throw formats::FormatError(path + ": '" + key + ".weight' does not take the previous layer's " +
                                 std::to_string(w.weight.back().rows()) + " outputs");
    MatrixRF m(a.shape[0], a.shape[1]);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = float(a.values[std::size_t(i)]);
    Eigen::VectorXf v(b.shape[0]);
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = float(b.values[std::size_t(i)]);
    w.weight.push_back(std::move(m));
    w.bias.push_back(std::move(v));
  }
  if (w.layers() == 0) throw formats::FormatError(path + ": no 'layer0.weight': not an MLP weights file");
  return w;
}

MatrixRF mlp_forward_cpu(const MlpWeights& w, const MatrixRF& inputs) {
  Eigen::MatrixXf x = inputs.transpose();  // [in][B]
  for (std::size_t l = 0; l < w.layers(); ++l) {
    x = (w.weight[l] * x).colwise() + w.bias[l];
    if (l + 1 < w.layers()) x = x.cwiseMax(0.f);
  }
  return x.transpose();
}

// ---- Inference ----

Mlp::Mlp(Context& ctx, const MlpWeights& w) : ctx_(ctx), gemm_(ctx), sizes_(sizes_of(w)) {
  for (std::size_t l = 0; l < w.layers(); ++l) {
    layers_.push_back(std::make_unique<FullyConnected>(ctx, gemm_, Linear{w.weight[l], w.bias[l]}));
    weight_.push_back(tensor_of(ctx, w.weight[l].data(), std::size_t(w.weight[l].size())));
    bias_.push_back(tensor_of(ctx, w.bias[l].data(), std::size_t(w.bias[l].size())));
  }
}

Mlp::~Mlp() = default;

void Mlp::record(uint32_t batch) {
  activation_.clear();
  for (uint32_t s : sizes_) activation_.push_back(zeros(ctx_, std::size_t(s) * batch));
  seq_ = std::make_unique<Sequence>(ctx_);
  for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
    const bool last = l + 2 == sizes_.size();
    seq_->set_label("mlp layer " + std::to_string(l));
    const Activation act = last ? Activation::none : Activation::relu;
    if (batch <= kSmallBatch)
      layers_[l]->record(*seq_, *activation_[l], *activation_[l + 1], batch, act);
    else
      gemm_.record(*seq_, *weight_[l], *activation_[l], bias_[l].get(), *activation_[l + 1],
                   {sizes_[l + 1], batch, sizes_[l]}, BiasMode::per_row, act);
  }
  batch_ = batch;
}

MatrixRF Mlp::run(const MatrixRF& inputs) {
  if (inputs.cols() != sizes_.front())
    throw Error("MLP: inputs have " + std::to_string(inputs.cols()) + " columns, the network takes " +
                std::to_string(sizes_.front()));
  const uint32_t rows = uint32_t(inputs.rows());
  MatrixRF out(rows, sizes_.back());
  if (rows == 0) return out;
  const uint32_t padded = rows;
  if (padded != batch_) record(padded);
  activation_.front()->upload<float>(columns(inputs, padded));
  seq_->submit();
  const std::vector<float> y = activation_.back()->download<float>();
  for (uint32_t b = 0; b < rows; ++b)
    for (uint32_t o = 0; o < sizes_.back(); ++o) out(b, o) = y[std::size_t(o) * padded + b];
  return out;
}

// ---- Training ----

MlpTrainer::MlpTrainer(Context& ctx, const MlpWeights& w, uint32_t batch, AdamSettings adam)
    : ctx_(ctx), gemm_(ctx), sizes_(sizes_of(w)), batch_(batch), adam_(adam) {
  if (batch == 0 || batch % 4) throw Error("MLP training: the batch must be a positive multiple of 4");
  for (std::size_t l = 0; l < w.layers(); ++l) {
    const std::size_t n = std::size_t(w.weight[l].size()), m = std::size_t(w.bias[l].size());
    Layer L;
    L.w = tensor_of(ctx, w.weight[l].data(), n);
    L.b = tensor_of(ctx, w.bias[l].data(), m);
    L.wt = zeros(ctx, n), L.dw = zeros(ctx, n), L.mw = zeros(ctx, n), L.vw = zeros(ctx, n);
    L.db = zeros(ctx, m), L.mb = zeros(ctx, m), L.vb = zeros(ctx, m);
    layers_.push_back(std::move(L));
  }
  for (uint32_t s : sizes_) {
    x_.push_back(zeros(ctx, std::size_t(s) * batch));
    xt_.push_back(zeros(ctx, std::size_t(s) * batch));
    g_.push_back(zeros(ctx, std::size_t(s) * batch));
  }
  target_ = zeros(ctx, std::size_t(sizes_.back()) * batch);
  std::vector<float> ones(batch, 1.f);
  ones_ = tensor_of(ctx, ones.data(), ones.size());
  schedule_ = zeros(ctx, 2);
  record();
}

void MlpTrainer::record() {
  seq_ = std::make_unique<Sequence>(ctx_);
  Sequence& seq = *seq_;
  const std::size_t L = layers_.size();
  const uint32_t B = batch_;
  // Forward: x[l + 1] = act(W_l x[l] + b_l).
  for (std::size_t l = 0; l < L; ++l) {
    seq.set_label("forward " + std::to_string(l));
    gemm_.record(seq, *layers_[l].w, *x_[l], layers_[l].b.get(), *x_[l + 1], {sizes_[l + 1], B, sizes_[l]},
                 BiasMode::per_row, l + 1 < L ? Activation::relu : Activation::none);
  }
  // dL/dy of the mean over every output value of the batch.
  seq.set_label("loss gradient");
  record_mse_gradient(ctx_, seq, *x_[L], *target_, *g_[L], sizes_.back() * B, sizes_.back() * B);
  // Backward: g[l] = dL/d(output of layer l - 1) ... from the last layer down.
  for (std::size_t l = L; l-- > 0;) {
    const uint32_t in = sizes_[l], out = sizes_[l + 1];
    seq.set_label("backward " + std::to_string(l));
    // dW = g[l + 1] x[l]^T: x[l] [in][B] transposed to [B][in] (a [C=in][H=1][W=B] -> HWC change).
    record_chw_to_hwc(ctx_, seq, *x_[l], {in, 1, B}, *xt_[l]);
    gemm_.record(seq, *g_[l + 1], *xt_[l], nullptr, *layers_[l].dw, {out, in, B});
    // db = g[l + 1] 1.
    gemm_.record(seq, *g_[l + 1], *ones_, nullptr, *layers_[l].db, {out, 1, B});
    if (l == 0) break;
    // g[l] = (W^T g[l + 1]) * (x[l] > 0).
    record_chw_to_hwc(ctx_, seq, *layers_[l].w, {out, 1, in}, *layers_[l].wt);
    gemm_.record(seq, *layers_[l].wt, *g_[l + 1], nullptr, *g_[l], {in, B, out});
    record_relu_backward(ctx_, seq, *g_[l], *x_[l], *g_[l], in * B);
  }
  seq.set_label("adam");
  for (std::size_t l = 0; l < L; ++l) {
    const Layer& y = layers_[l];
    record_adam_step(ctx_, seq, *y.w, *y.dw, *y.mw, *y.vw, *schedule_, sizes_[l + 1] * sizes_[l], adam_);
    record_adam_step(ctx_, seq, *y.b, *y.db, *y.mb, *y.vb, *schedule_, sizes_[l + 1], adam_);
  }
  seq.set_label("");
}

float MlpTrainer::step(const MatrixRF& x, const MatrixRF& t) {
  if (x.rows() != batch_ || t.rows() != batch_ || x.cols() != sizes_.front() || t.cols() != sizes_.back())
    throw Error("MLP training: a step takes (" + std::to_string(batch_) + ", " + std::to_string(sizes_.front()) +
                ") inputs and (" + std::to_string(batch_) + ", " + std::to_string(sizes_.back()) + ") targets");
  x_.front()->upload<float>(columns(x, batch_));
  target_->upload<float>(columns(t, batch_));
  const std::array<float, 2> schedule = adam_schedule(++steps_, adam_);
  schedule_->upload<float>(schedule);
  seq_->submit();
  const std::vector<float> y = x_.back()->download<float>();
  const std::vector<float> target = columns(t, batch_);
  double loss = 0;
  for (std::size_t i = 0; i < y.size(); ++i) loss += double(y[i] - target[i]) * (y[i] - target[i]);
  return float(loss / double(y.size()));
}

MlpWeights MlpTrainer::gradients() const {
  MlpWeights g;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    MatrixRF w(sizes_[l + 1], sizes_[l]);
    layers_[l].dw->read(w.data(), std::size_t(w.size()) * 4);
    Eigen::VectorXf b(sizes_[l + 1]);
    layers_[l].db->read(b.data(), std::size_t(b.size()) * 4);
    g.weight.push_back(std::move(w));
    g.bias.push_back(std::move(b));
  }
  return g;
}

MlpWeights MlpTrainer::weights() const {
  MlpWeights w;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    MatrixRF m(sizes_[l + 1], sizes_[l]);
    layers_[l].w->read(m.data(), std::size_t(m.size()) * 4);
    Eigen::VectorXf b(sizes_[l + 1]);
    layers_[l].b->read(b.data(), std::size_t(b.size()) * 4);
    w.weight.push_back(std::move(m));
    w.bias.push_back(std::move(b));
  }
  return w;
}

}  // namespace vkm::models
