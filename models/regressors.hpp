#pragma once
// FrankMocap's body and hand regression modules on the Vulkan engine:
// ResNet-50 features, then the iterative heads (three refinements of the
// estimate from the mean parameters), recorded into one command buffer per
// batch size and run with one submit. Activations are [value][batch] (the
// engine's channel-major layout), so a fully connected layer is one GEMM and
// concatenating the feature with the estimate is a copy of rows.
#include <memory>

#include "compute/context.hpp"
#include "compute/gemm.hpp"
#include "compute/gemv.hpp"
#include "compute/sequence.hpp"
#include "compute/tensor_pool.hpp"
#include "models/heads.hpp"
#include "models/resnet50.hpp"

namespace vkm::models {

// y [out][N] = act(W x + b), W (out, in) as PyTorch stores it.
// A linear layer on [in][batch] -> [out][batch]: Gemv (lanes over output
// rows, for the heads' batches of 1-3) on CPU devices with subgroup
// shuffles, else the GEMM.
class FullyConnected {
 public:
  FullyConnected(Context& ctx, const Gemm& gemm, const Linear& layer);
  void record(Sequence& seq, const Tensor& x, const Tensor& y, uint32_t batch, Activation act = Activation::none) const;
  uint32_t out() const { return out_; }

 private:
  const Gemm& gemm_;
  uint32_t in_, out_;
  std::unique_ptr<Gemv> gemv_;
  std::unique_ptr<Tensor> weight_, bias_;  // for the GEMM when there is no Gemv
};

struct BodyOutput {
  RowMatrixF pose6d, betas, camera, axis_angle_72, smplx_global_orient, smplx_body_pose;  // rows = batch
  std::vector<float> rotmat;  // (B, 24, 3, 3) row-major
  RowMatrixF feature_2048;
};

class BodyRegressor {
 public:
  BodyRegressor(Context& ctx, const formats::StateDict& checkpoint);
  // images: (B, 3, 224, 224) NCHW, normalised as the reference crops are.
  BodyOutput run(const std::vector<float>& images, uint32_t batch);
  // The device input of a batch ([3][B][224][224]) for crops made on the device, then run on it.
  Tensor& input(uint32_t batch);
  BodyOutput run_on_input(uint32_t batch);
  const Sequence* sequence() const { return seq_.get(); }
  double backbone_macs() const { return backbone_.macs(224, 224); }

 private:
  void record(uint32_t batch);
  Context& ctx_;
  Gemm gemm_;
  ResNet50 backbone_;
  FullyConnected fc1_, fc2_, dec_;
  std::vector<float> init_;  // 157 = pose 144, shape 10, cam 3
  TensorPool pool_;
  uint32_t batch_ = 0;
  std::unique_ptr<Tensor> input_, z_, h1_, h2_, delta_, estimate_, rotmat_, axis_angle_;
  std::unique_ptr<Sequence> seq_;
};

struct HandOutput {
  RowMatrixF output_61, feature_2048;
};

class HandRegressor {
 public:
  // mean_pose48: FrankMocap's mean_mano_params.pkl `mean_pose`.
  HandRegressor(Context& ctx, const formats::StateDict& checkpoint, std::vector<float> mean_pose48);
  HandOutput run(const std::vector<float>& images, uint32_t batch);
  Tensor& input(uint32_t batch);
  HandOutput run_on_input(uint32_t batch);
  const Sequence* sequence() const { return seq_.get(); }

 private:
  void record(uint32_t batch);
  Context& ctx_;
  Gemm gemm_;
  ResNet50 backbone_;
  FullyConnected fc1_, feat_, regressor_;
  std::vector<float> mean_pose_;
  TensorPool pool_;
  uint32_t batch_ = 0;
  std::unique_ptr<Tensor> input_, features_, e_, z_, delta_, estimate_;
  std::unique_ptr<Sequence> seq_;
};

// NCHW (B, C, H, W) -> the engine's [C][B][H][W].
std::vector<float> nchw_to_channel_major(const std::vector<float>& x, uint32_t b, uint32_t c, uint32_t hw);

}  // namespace vkm::models
