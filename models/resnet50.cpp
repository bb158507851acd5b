#include "models/resnet50.hpp"


#include "compute/context.hpp"
#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"

namespace vkm::models {
namespace {

const formats::TensorData& get(const formats::StateDict& sd, const std::string& name, std::size_t numel) {
  auto it = sd.find(name);
  if (it == sd.end()) throw formats::FormatError("checkpoint: missing tensor '" + name + "' (ResNet-50)");
  if (std::size_t(it->second.numel()) != numel)
    throw formats::FormatError("checkpoint: tensor '" + name + "' has " + std::to_string(it->second.numel()) +
                          " values, expected " + std::to_string(numel));
  return it->second;
}

std::span<const float> values(const formats::TensorData& t) { return t.values; }

}  // namespace

ResNet50::Layout ResNet50::layout_for(const DeviceInfo& device) {
  return runs_channel_quads(device, "VKMOCAP_RESNET_LAYOUT") ? Layout::c4 : Layout::plain;
}

ResNet50::Conv ResNet50::conv_bn(const formats::StateDict& sd, const std::string& conv, const std::string& bn,
                                 Conv2dShape s, Activation act) {
  std::vector<float> w = get(sd, prefix_ + conv + ".weight", std::size_t(s.cout) * s.cin * s.kh * s.kw).values;
  std::vector<float> b;
  const std::string p = prefix_ + bn;
  fold_batch_norm(w, b, s.cout, values(get(sd, p + ".weight", s.cout)), values(get(sd, p + ".bias", s.cout)),
                  values(get(sd, p + ".running_mean", s.cout)), values(get(sd, p + ".running_var", s.cout)), 1e-5f);
  Conv c;
  if (layout_ == Layout::c4)
    c.c4 = std::make_unique<Conv2dC4>(ctx_, s, w, b, act, ConvC4Tile::for_device(ctx_.device().info()));
  else
    c.plain = std::make_unique<Conv2d>(ctx_, gemm_, s, w, b, act);
  return c;
}

ResNet50::ResNet50(Context& ctx, const Gemm& gemm, const formats::StateDict& sd, const std::string& prefix)
    : ctx_(ctx), gemm_(gemm), prefix_(prefix), layout_(layout_for(ctx.device().info())) {
  stem_ = conv_bn(sd, "conv1", "bn1", {3, 64, 7, 7, 2, 2, 3, 3}, Activation::relu);
  const uint32_t blocks[4] = {3, 4, 6, 3}, planes[4] = {64, 128, 256, 512};
  uint32_t inplanes = 64;
  for (int layer = 0; layer < 4; ++layer)
    for (uint32_t i = 0; i < blocks[layer]; ++i) {
      const std::string name = "layer" + std::to_string(layer + 1) + "." + std::to_string(i);
      const uint32_t p = planes[layer], stride = (i == 0 && layer > 0) ? 2 : 1;
      Block b;
      b.conv1 = conv_bn(sd, name + ".conv1", name + ".bn1", {inplanes, p, 1, 1}, Activation::relu);
      b.conv2 = conv_bn(sd, name + ".conv2", name + ".bn2", {p, p, 3, 3, stride, stride, 1, 1}, Activation::relu);
      // relu(bn3(conv3) + shortcut): the shortcut is added in conv3's GEMM epilogue.
      b.conv3 = conv_bn(sd, name + ".conv3", name + ".bn3", {p, p * 4, 1, 1}, Activation::relu);
      if (i == 0)
        b.downsample = conv_bn(sd, name + ".downsample.0", name + ".downsample.1",
                               {inplanes, p * 4, 1, 1, stride, stride}, Activation::none);
      inplanes = p * 4;
      blocks_.push_back(std::move(b));
      block_names_.push_back(name);
    }
}

const Tensor& ResNet50::run(Sequence& seq, const Conv& conv, const Tensor& x, uint32_t n, uint32_t& h,
                            uint32_t& w, TensorPool& pool, const Tensor* residual) const {
  const Conv2dShape& s = conv.shape();
  const uint32_t ho = s.out_h(h), wo = s.out_w(w);
  const Tensor& y = pool.acquire(std::size_t(s.cout) * n * ho * wo);
  if (conv.c4) {
    conv.c4->record(seq, x, y, n, h, w, residual);
  } else {
    const std::size_t scratch_floats = conv.plain->scratch_floats(n, h, w);
    const Tensor* scratch = scratch_floats ? &pool.acquire(scratch_floats) : nullptr;
    conv.plain->record(seq, x, y, n, h, w, scratch, residual);
    if (scratch) pool.release(*scratch);
  }
  h = ho, w = wo;
  return y;
}

void ResNet50::record(Sequence& seq, const Tensor& input, const Tensor& features, uint32_t n, uint32_t h,
                      uint32_t w, TensorPool& pool) const {
  const bool c4 = layout_ == Layout::c4;
  const Tensor* image = &input;
  if (c4) {
    seq.set_label("to_c4");
    image = &pool.acquire(std::size_t(4) * n * h * w);
    record_to_c4(ctx_, seq, input, *image, 3, n * h * w);
  }
  seq.set_label("conv1");
  const Tensor* x = &run(seq, stem_, *image, n, h, w, pool);
  if (image != &input) pool.release(*image);
  {
    seq.set_label("maxpool");
    Pool2dShape max_pool{3, 3, 2, 2, 1, 1, PoolMode::max};
    const Tensor& y = pool.acquire(std::size_t(64) * n * max_pool.out_h(h) * max_pool.out_w(w));
    if (c4)
      record_pool2d_c4(ctx_, seq, *x, y, 64, n, h, w, max_pool);
    else
      record_pool2d(ctx_, seq, *x, y, 64, n, h, w, max_pool);
    pool.release(*x);
    h = max_pool.out_h(h), w = max_pool.out_w(w);
    x = &y;
  }
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    const Block& b = blocks_[i];
    const std::string& name = block_names_[i];
    uint32_t h1 = h, w1 = w;
    seq.set_label(name + "/conv1");
    const Tensor& t1 = run(seq, b.conv1, *x, n, h1, w1, pool);
    seq.set_label(name + "/conv2");
    const Tensor& t2 = run(seq, b.conv2, t1, n, h1, w1, pool);
    pool.release(t1);
    const Tensor* identity = x;
    if (b.downsample) {
      uint32_t hd = h, wd = w;
      seq.set_label(name + "/downsample");
      identity = &run(seq, b.downsample, *x, n, hd, wd, pool);
    }
    seq.set_label(name + "/conv3");
    const Tensor& t3 = run(seq, b.conv3, t2, n, h1, w1, pool, identity);  // relu(F(x) + x)
    pool.release(t2);
    if (identity != x) pool.release(*identity);
    pool.release(*x);
    x = &t3;
    h = h1, w = w1;
  }
  seq.set_label("avgpool");
  const Pool2dShape global_average{h, w, 1, 1, 0, 0, PoolMode::average};
  if (c4)
    record_pool2d_c4(ctx_, seq, *x, features, kFeatures, n, h, w, global_average, /*plain_output=*/true);
  else
    record_pool2d(ctx_, seq, *x, features, kFeatures, n, h, w, global_average);
  pool.release(*x);
  seq.set_label("");
}

double ResNet50::macs(uint32_t h, uint32_t w) const {
  double total = 0;
  auto add = [&](const Conv& c, uint32_t& hh, uint32_t& ww) {
    const Conv2dShape& s = c.shape();
    uint32_t ho = s.out_h(hh), wo = s.out_w(ww);
    total += double(s.cout) * ho * wo * (s.cin / s.groups) * s.kh * s.kw;
    hh = ho, ww = wo;
  };
  add(stem_, h, w);
  h = (h + 2 - 3) / 2 + 1, w = (w + 2 - 3) / 2 + 1;
  for (const Block& b : blocks_) {
    uint32_t h1 = h, w1 = w, hd = h, wd = w;
    add(b.conv1, h1, w1);
    add(b.conv2, h1, w1);
    add(b.conv3, h1, w1);
    if (b.downsample) add(b.downsample, hd, wd);
    h = h1, w = w1;
  }
  return total;
}

}  // namespace vkm::models
