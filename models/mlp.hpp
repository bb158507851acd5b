#pragma once
// A multilayer perceptron on the Vulkan engine: y = L_n(relu(... relu(L_1 x))),
// each L = W x + b one GEMM with its bias and ReLU fused. Activations are
// [features][batch] (the engine's channel-major layout), so a layer is
// C[out][B] = W[out][in] X[in][B]. Mlp runs it; MlpTrainer trains it on the
// device (forward, back-propagation, Adam) with one submit per step.
#include <Eigen/Dense>

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor.hpp"
#include "compute/training.hpp"
#include "models/regressors.hpp"

namespace vkm::models {

using MatrixRF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct MlpWeights {
  std::vector<MatrixRF> weight;           // per layer (out, in), as PyTorch's nn.Linear stores it
  std::vector<Eigen::VectorXf> bias;      // per layer (out)

  std::size_t layers() const { return weight.size(); }
  uint32_t inputs() const { return uint32_t(weight.front().cols()); }
  uint32_t outputs() const { return uint32_t(weight.back().rows()); }
  // He-initialised weights for the layer sizes (e.g. 8, 128, ..., 6), zero
  // biases, from a seeded generator: the same seed gives the same weights.
  static MlpWeights initial(const std::vector<uint32_t>& sizes, uint32_t seed);
  // NPZ keys layer<i>.weight (out, in) and layer<i>.bias (out), float32; each
  // `meta` entry becomes a scalar array meta.<name> (how the weights were made).
  void save(const std::string& path, const std::map<std::string, double>& meta = {}) const;
  // Throws formats::FormatError naming the file and the key for a missing or misshaped array.
  static MlpWeights load(const std::string& path);
};

// The forward pass on the CPU (Eigen, float): inputs (B, in) -> outputs (B, out).
MatrixRF mlp_forward_cpu(const MlpWeights& weights, const MatrixRF& inputs);

// Inference: up to kSmallBatch rows each layer is a FullyConnected (Gemv,
// lanes over output rows, on CPU devices; the GEMM elsewhere), above it the
// GEMM (measured in bench/README.md: Gemv's time grows with the batch, the
// GEMM's barely does).
class Mlp {
 public:
  static constexpr uint32_t kSmallBatch = 32;
  Mlp(Context& context, const MlpWeights& weights);
  ~Mlp();
  // inputs (B, in) -> outputs (B, out): every row in one submit.
  MatrixRF run(const MatrixRF& inputs);
  const Sequence& sequence() const { return *seq_; }

 private:
  void record(uint32_t batch);
  Context& ctx_;
  Gemm gemm_;
  std::vector<uint32_t> sizes_;
  std::vector<std::unique_ptr<FullyConnected>> layers_;
  std::vector<std::unique_ptr<Tensor>> weight_, bias_;  // for the GEMM
  std::vector<std::unique_ptr<Tensor>> activation_;  // [0] input, [i] layer i's output
  std::unique_ptr<Sequence> seq_;
  uint32_t batch_ = 0;  // recorded batch
};

class MlpTrainer {
 public:
  // batch: rows per step, a multiple of 4 (the lavapipe GEMM's texel width).
  MlpTrainer(Context& context, const MlpWeights& initial, uint32_t batch, AdamSettings adam = {});
  // One step on a batch (rows of x, targets t): forward, mean squared error,
  // back-propagation, Adam. Returns the batch's loss before the update.
  float step(const MatrixRF& x, const MatrixRF& t);
  // The learning rate of the steps from now on (a schedule; Adam's moments are kept).
  void set_learning_rate(float rate) { adam_.learning_rate = rate; }
  // The gradients of the last step's loss (before its update), per layer.
  MlpWeights gradients() const;
  MlpWeights weights() const;
  uint32_t batch() const { return batch_; }

 private:
  void record();
  Context& ctx_;
  Gemm gemm_;
  std::vector<uint32_t> sizes_;
  uint32_t batch_;
  AdamSettings adam_;
  uint32_t steps_ = 0;
  struct Layer {
    std::unique_ptr<Tensor> w, b, wt, dw, db, mw, vw, mb, vb;
  };
  std::vector<Layer> layers_;
  std::vector<std::unique_ptr<Tensor>> x_, xt_, g_;  // activations [in][B], their transposes [B][in], gradients
  std::unique_ptr<Tensor> target_, ones_, schedule_;
  std::unique_ptr<Sequence> seq_;
};

}  // namespace vkm::models
