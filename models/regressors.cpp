#include "models/regressors.hpp"

#include "compute/device.hpp"
#include "compute/elementwise.hpp"
#include "compute/error.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm::models {
namespace {

constexpr uint32_t kBodyEstimate = kBodyPose6d + 10 + 3;  // 157
constexpr uint32_t kBodyZ = ResNet50::kFeatures + kBodyEstimate;  // 2205
constexpr uint32_t kHandZ = 1024 + kHandParams;  // 1085

// Stacks decpose, decshape, deccam into one layer: one GEMM gives the whole update.
Linear stack(const std::vector<const Linear*>& layers) {
  Eigen::Index rows = 0;
  for (auto* l : layers) rows += l->weight.rows();
  Linear out;
  out.weight.resize(rows, layers[0]->weight.cols());
  out.bias.resize(rows);
  Eigen::Index r = 0;
  for (auto* l : layers) {
    out.weight.middleRows(r, l->weight.rows()) = l->weight;
    out.bias.segment(r, l->weight.rows()) = l->bias;
    r += l->weight.rows();
  }
  return out;
}

// [value][batch] rows of a downloaded tensor -> (batch, values) matrix.
RowMatrixF batch_major(const std::vector<float>& v, uint32_t first_row, uint32_t rows, uint32_t batch) {
  RowMatrixF m(batch, rows);
  for (uint32_t r = 0; r < rows; ++r)
    for (uint32_t b = 0; b < batch; ++b) m(b, r) = v[std::size_t(first_row + r) * batch + b];
  return m;
}

void check_images(const std::vector<float>& images, uint32_t batch) {
  if (batch == 0 || images.size() != std::size_t(batch) * 3 * 224 * 224)
    throw Error("regressor input must be (B, 3, 224, 224) float32 with B >= 1");
}

void record_rotations(Context& ctx, Sequence& seq, uint32_t mode, const Tensor& src, const Tensor& dst,
                      uint32_t joints, uint32_t batch, VkDeviceSize src_bytes) {
  struct Push {
    uint32_t joints, batch;
  } push{joints, batch};
  seq.dispatch(ctx.kernel(shaders::id::rotations), {in(src, 0, src_bytes), out(dst)}, push, {(joints * batch + 63) / 64, 1, 1},
               {mode});
}

}  // namespace

std::vector<float> nchw_to_channel_major(const std::vector<float>& x, uint32_t b, uint32_t c, uint32_t hw) {
  std::vector<float> y(x.size());
  for (uint32_t n = 0; n < b; ++n)
    for (uint32_t ch = 0; ch < c; ++ch)
      std::copy_n(x.begin() + (std::size_t(n) * c + ch) * hw, hw, y.begin() + (std::size_t(ch) * b + n) * hw);
  return y;
}

FullyConnected::FullyConnected(Context& ctx, const Gemm& gemm, const Linear& l)
    : gemm_(gemm), in_(uint32_t(l.weight.cols())), out_(uint32_t(l.weight.rows())) {
  const std::span<const float> w(l.weight.data(), l.weight.size()), b(l.bias.data(), l.bias.size());
  // On CPU devices only: the kernel shares values by shuffles across a
  // workgroup of one subgroup, and some GPUs may run a workgroup in smaller
  // subgroups than they report.
  const DeviceInfo& device = ctx.device().info();
  if (device.kind == DeviceKind::cpu && device.runs_shuffle_kernels()) {
    gemv_ = std::make_unique<Gemv>(ctx, out_, in_, w, b);
  } else {
    weight_ = std::make_unique<Tensor>(Tensor::from<float>(ctx, w));
    bias_ = std::make_unique<Tensor>(Tensor::from<float>(ctx, b));
  }
}

void FullyConnected::record(Sequence& seq, const Tensor& x, const Tensor& y, uint32_t batch, Activation act) const {
  if (gemv_)
    gemv_->record(seq, x, y, batch, act);
  else
    gemm_.record(seq, *weight_, x, bias_.get(), y, {out_, batch, in_}, BiasMode::per_row, act);
}

// ---- Body ----

BodyRegressor::BodyRegressor(Context& ctx, const formats::StateDict& sd)
    : ctx_(ctx), gemm_(ctx), backbone_(ctx, gemm_, sd, ""),
      fc1_(ctx, gemm_, Linear::from(sd, "fc1", kBodyZ, 1024)),
      fc2_(ctx, gemm_, Linear::from(sd, "fc2", 1024, 1024)),
      dec_(ctx, gemm_, [&] {
        Linear p = Linear::from(sd, "decpose", 1024, kBodyPose6d), s = Linear::from(sd, "decshape", 1024, 10),
               c = Linear::from(sd, "deccam", 1024, 3);
        return stack({&p, &s, &c});
      }()),
      pool_(ctx) {
  BodyHead head = BodyHead::from(sd);  // validates and reads the mean-parameter buffers
  init_.assign(head.init_pose.data(), head.init_pose.data() + kBodyPose6d);
  init_.insert(init_.end(), head.init_shape.data(), head.init_shape.data() + 10);
  init_.insert(init_.end(), head.init_cam.data(), head.init_cam.data() + 3);
}

void BodyRegressor::record(uint32_t B) {
  auto floats = [&](std::size_t n) { return std::make_unique<Tensor>(ctx_, n * 4); };
  input_ = floats(std::size_t(3) * B * 224 * 224);
  z_ = floats(std::size_t(kBodyZ) * B);
  h1_ = floats(1024 * B), h2_ = floats(1024 * B), delta_ = floats(kBodyEstimate * B);
  estimate_ = floats(kBodyEstimate * B);
  rotmat_ = floats(24 * 9 * B), axis_angle_ = floats(24 * 3 * B);
  seq_ = std::make_unique<Sequence>(ctx_);
  Sequence& seq = *seq_;
  // The features land in the first 2048 rows of z; the estimate follows them.
  backbone_.record(seq, *input_, *z_, B, 224, 224, pool_);
  const VkDeviceSize feature_bytes = VkDeviceSize(ResNet50::kFeatures) * B * 4;
  for (int it = 0; it < 3; ++it) {
    seq.copy(*estimate_, *z_, kBodyEstimate * B * 4, 0, feature_bytes);
    fc1_.record(seq, *z_, *h1_, B);  // no activation in this head; dropout is the identity
    fc2_.record(seq, *h1_, *h2_, B);
    dec_.record(seq, *h2_, *delta_, B);
    record_add(ctx_, seq, *estimate_, *delta_, *estimate_, kBodyEstimate * B);
  }
  record_rotations(ctx_, seq, 0, *estimate_, *rotmat_, 24, B, VkDeviceSize(kBodyPose6d) * B * 4);
  record_rotations(ctx_, seq, 1, *rotmat_, *axis_angle_, 24, B, VkDeviceSize(24 * 9) * B * 4);
  batch_ = B;
}

Tensor& BodyRegressor::input(uint32_t B) {
  if (B == 0) throw Error("regressor: empty batch");
  if (B != batch_) record(B);
  return *input_;
}

BodyOutput BodyRegressor::run(const std::vector<float>& images, uint32_t B) {
  check_images(images, B);
  input(B).upload<float>(nchw_to_channel_major(images, B, 3, 224 * 224));
  return run_on_input(B);
}

BodyOutput BodyRegressor::run_on_input(uint32_t B) {
  if (B != batch_) throw Error("regressor: run_on_input for a batch that was not prepared with input()");
  std::vector<float> init(std::size_t(kBodyEstimate) * B);
  for (uint32_t r = 0; r < kBodyEstimate; ++r)
    for (uint32_t b = 0; b < B; ++b) init[std::size_t(r) * B + b] = init_[r];
  estimate_->upload<float>(init);  // the head starts from the mean parameters
  seq_->submit();

  std::vector<float> est = estimate_->download<float>(), rot = rotmat_->download<float>(),
                     aa = axis_angle_->download<float>(), z = z_->download<float>();
  BodyOutput out;
  out.feature_2048 = batch_major(z, 0, ResNet50::kFeatures, B);
  out.pose6d = batch_major(est, 0, kBodyPose6d, B);
  out.betas = batch_major(est, kBodyPose6d, 10, B);
  out.camera = batch_major(est, kBodyPose6d + 10, 3, B);
  out.axis_angle_72 = batch_major(aa, 0, 72, B);
  out.smplx_global_orient = out.axis_angle_72.leftCols(3);
  out.smplx_body_pose = out.axis_angle_72.middleCols(3, 63);
  RowMatrixF r = batch_major(rot, 0, 24 * 9, B);
  out.rotmat.assign(r.data(), r.data() + r.size());
  return out;
}

// ---- Hand ----

HandRegressor::HandRegressor(Context& ctx, const formats::StateDict& sd, std::vector<float> mean_pose48)
    : ctx_(ctx), gemm_(ctx), backbone_(ctx, gemm_, sd, "main_encoder."),
      fc1_(ctx, gemm_, Linear::from(sd, "main_encoder.fc1", 2048, 1024)),
      feat_(ctx, gemm_, Linear::from(sd, "feat_encoder.1", 1024, 1024)),
      regressor_(ctx, gemm_, Linear::from(sd, "regressor.0", kHandZ, kHandParams)),
      mean_pose_(std::move(mean_pose48)),
      pool_(ctx) {
  hand_mean_params(mean_pose_, 1);  // validates the 48 values
}

void HandRegressor::record(uint32_t B) {
  auto floats = [&](std::size_t n) { return std::make_unique<Tensor>(ctx_, n * 4); };
  input_ = floats(std::size_t(3) * B * 224 * 224);
  features_ = floats(std::size_t(ResNet50::kFeatures) * B);
  e_ = floats(1024 * B), z_ = floats(std::size_t(kHandZ) * B);
  delta_ = floats(kHandParams * B), estimate_ = floats(kHandParams * B);
  seq_ = std::make_unique<Sequence>(ctx_);
  Sequence& seq = *seq_;
  backbone_.record(seq, *input_, *features_, B, 224, 224, pool_);
  fc1_.record(seq, *features_, *e_, B, Activation::relu);  // the ReLU before fc1 is a no-op: features >= 0
  feat_.record(seq, *e_, *z_, B, Activation::relu);        // f fills the first 1024 rows of z
  for (int it = 0; it < 3; ++it) {
    seq.copy(*estimate_, *z_, kHandParams * B * 4, 0, VkDeviceSize(1024) * B * 4);
    regressor_.record(seq, *z_, *delta_, B);
    record_add(ctx_, seq, *estimate_, *delta_, *estimate_, kHandParams * B);
  }
  batch_ = B;
}

Tensor& HandRegressor::input(uint32_t B) {
  if (B == 0) throw Error("regressor: empty batch");
  if (B != batch_) record(B);
  return *input_;
}

HandOutput HandRegressor::run(const std::vector<float>& images, uint32_t B) {
  check_images(images, B);
  input(B).upload<float>(nchw_to_channel_major(images, B, 3, 224 * 224));
  return run_on_input(B);
}

HandOutput HandRegressor::run_on_input(uint32_t B) {
  if (B != batch_) throw Error("regressor: run_on_input for a batch that was not prepared with input()");
  RowMatrixF mean = hand_mean_params(mean_pose_, int(B));
  std::vector<float> init(std::size_t(kHandParams) * B);
  for (uint32_t r = 0; r < kHandParams; ++r)
    for (uint32_t b = 0; b < B; ++b) init[std::size_t(r) * B + b] = mean(b, r);
  estimate_->upload<float>(init);
  seq_->submit();
  HandOutput out;
  out.output_61 = batch_major(estimate_->download<float>(), 0, kHandParams, B);
  out.feature_2048 = batch_major(features_->download<float>(), 0, ResNet50::kFeatures, B);
  return out;
}

}  // namespace vkm::models
