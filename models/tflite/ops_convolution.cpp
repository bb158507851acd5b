// CONV_2D, DEPTHWISE_CONV_2D and FULLY_CONNECTED: the engine's convolution
// (with the fused ADD / PRELU epilogues) and GEMM.
#include "compute/context.hpp"
#include "compute/conv2d_c4.hpp"
#include "compute/conv_depthwise_c4.hpp"
#include "compute/device.hpp"
#include "compute/gemm.hpp"
#include "compute/layout_ops.hpp"
#include "models/tflite/layout.hpp"
#include "models/tflite/operator.hpp"

namespace vkm::models::tflite {

using fmt::OpCode;
using fmt::TensorInfo;

void op_convolution(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const fmt::OpOptions& o = r.options;
  const bool depthwise = op.code == OpCode::depthwise_conv_2d;
  // With a PAD folded in, the convolution reads the PAD's input and pads it
  // by the PAD's amounts (NHWC: [n][h][w][c] x (before, after)) more.
  const fmt::Operator* pad = r.fused_pad();
  // With a RESIZE_BILINEAR folded in (a 1x1 convolution), the convolution
  // reads the resize's input and writes `os` at that size; the resize then
  // makes the output from it, with the epilogue.
  const fmt::Operator* resize = r.fused_resize();
  const int32_t input = pad ? pad->inputs[0] : resize ? resize->inputs[0] : op.inputs[0];
  const std::vector<int32_t> extra = pad ? r.model.tensor(pad->inputs[1]).integers : std::vector<int32_t>(8, 0);
  const Chw is = r.need_chw(r.model.tensor(input)), final_os = r.need_chw(r.out_info());
  const Chw os = resize ? Chw{final_os.c, is.h, is.w, is.n} : final_os;
  const uint32_t padded_h = is.h + uint32_t(extra[2] + extra[3]), padded_w = is.w + uint32_t(extra[4] + extra[5]);
  const TensorInfo& filter = r.in_info(1);
  if (filter.shape.size() != 4) r.unsupported("filter is not rank 4");
  const uint32_t kh = uint32_t(filter.shape[1]), kw = uint32_t(filter.shape[2]);
  const std::vector<float>& f = r.constant_floats(1);
  // TFLite filters: conv [Cout][kh][kw][Cin], depthwise [1][kh][kw][Cout]; the engine's [Cout][Cin/g][kh][kw].
  const uint32_t cin_per_group = depthwise ? 1 : uint32_t(filter.shape[3]);
  const uint32_t cout = depthwise ? uint32_t(filter.shape[3]) : uint32_t(filter.shape[0]);
  if (cout != os.c || (!depthwise && cin_per_group != is.c) || (depthwise && cout != is.c * uint32_t(o.depth_multiplier)))
    r.unsupported("filter does not match the channels");
  // (reordered only where no network of another batch size made this operator's convolution)
  auto engine_weights = [&] {
    std::vector<float> w(f.size());
    for (uint32_t oc = 0; oc < cout; ++oc)
      for (uint32_t c = 0; c < cin_per_group; ++c)
        for (uint32_t y = 0; y < kh; ++y)
          for (uint32_t x = 0; x < kw; ++x)
            w[((std::size_t(oc) * cin_per_group + c) * kh + y) * kw + x] =
                depthwise ? f[(std::size_t(y) * kw + x) * cout + oc] : f[((std::size_t(oc) * kh + y) * kw + x) * cin_per_group + c];
    return w;
  };
  std::vector<float> bias(cout, 0.f);
  if (op.inputs.size() > 2 && op.inputs[2] >= 0) bias = r.constant_floats(2);
  if (bias.size() != cout) r.unsupported("bias does not match the output channels");
  const Padding1d py = pad_1d(o.padding, padded_h, kh, uint32_t(o.stride_h), uint32_t(o.dilation_h));
  const Padding1d px = pad_1d(o.padding, padded_w, kw, uint32_t(o.stride_w), uint32_t(o.dilation_w));
  if (py.out != os.h || px.out != os.w) r.unsupported("output size does not match the padding");
  Conv2dShape s{is.c, cout, kh, kw, uint32_t(o.stride_h), uint32_t(o.stride_w), py.before + uint32_t(extra[2]),
                px.before + uint32_t(extra[4]), uint32_t(o.dilation_h), uint32_t(o.dilation_w), depthwise ? is.c : 1u};
  s.pb = int32_t(py.after) + extra[3], s.pr = int32_t(px.after) + extra[5];
  // With an ADD and/or a PRELU fused in (find_fusions) the convolution
  // adds the ADD's other operand and writes the last fused operator's output.
  const fmt::Operator* add = r.fused_add();
  const fmt::Operator* prelu = r.fused_prelu();
  const int32_t output = prelu ? prelu->outputs[0] : add ? add->outputs[0] : op.outputs[0];
  Activation act = r.fused(add ? add->options.activation : o.activation);
  std::vector<float> slopes;
  if (prelu) act = Activation::prelu, slopes = r.model.tensor(prelu->inputs[1]).values;
  r.macs += double(cout) * os.pixels() * cin_per_group * kh * kw;
  const int32_t residual_input = add ? (add->inputs[0] == op.outputs[0] ? add->inputs[1] : add->inputs[0]) : -1;
  if (resize) {
    // conv(x) at x's size into a temporary, then resize + residual + act.
    const Conv2dShape quads = [&] {
      Conv2dShape q = s;
      q.cout = (cout + 3) / 4 * 4;
      return q;
    }();
    const bool align = resize->options.align_corners, half = resize->options.half_pixel_centers;
    if (r.may_define_quads(output)) {
      std::vector<float> padded_bias = bias;
      padded_bias.resize(quads.cout, 0.f);
      ConvC4Tile tile = ConvC4Tile::for_device(r.ctx.device().info());
      tile.p = tile.channel_lane_pixels(uint64_t(os.h) * os.w, quads.cout);
      const Conv2dC4& conv = r.conv_c4([&] {
        std::vector<float> w = engine_weights();
        w.resize(std::size_t(quads.cout) * cin_per_group, 0.f);
        return std::make_unique<Conv2dC4>(r.ctx, quads, w, padded_bias, Activation::none, tile);
      });
      const Tensor& small = r.pool.acquire(os.quad_floats());
      conv.record(r.seq, r.quads(input), small, is.n, is.h, is.w);
      record_resize_bilinear_c4(r.ctx, r.seq, small, os, r.define_quads(output), final_os.h, final_os.w, align, half, act,
                                add ? &r.quads(residual_input) : nullptr);
      r.pool.release(small);
      return;
    }
    const Conv2d& conv = r.conv([&] { return std::make_unique<Conv2d>(r.ctx, r.gemm, s, engine_weights(), bias, Activation::none); });
    const Tensor& small = r.pool.acquire(os.size());
    const std::size_t scratch_floats = conv.scratch_floats(is.n, is.h, is.w);
    const Tensor* scratch = scratch_floats ? &r.pool.acquire(scratch_floats) : nullptr;
    conv.record(r.seq, r.value(input), small, is.n, is.h, is.w, scratch);
    if (scratch) r.pool.release(*scratch);
    record_resize_bilinear(r.ctx, r.seq, small, os, r.define(output), final_os.h, final_os.w, align, half, act,
                           add ? &r.value(residual_input) : nullptr);
    r.pool.release(small);
    return;
  }
  // On channel quads (network.hpp): the implicit-GEMM convolution for whole
  // quads of outputs, the depthwise kernel for one filter per channel.
  const bool c4_depthwise = depthwise && cout == is.c && kw <= 9 && s.sw <= 4 && s.dw <= 4;
  if (r.may_define_quads(output) && (!depthwise || c4_depthwise)) {
    if (depthwise) {
      const DepthwiseConvC4& conv = r.depthwise_c4([&] { return std::make_unique<DepthwiseConvC4>(r.ctx, s, engine_weights(), bias, act, slopes); });
      const Tensor& x = r.quads(input);
      conv.record(r.seq, x, r.define_quads(output), is.n, is.h, is.w);
    } else {
      // Output channels up to whole quads with zero filters, bias and slopes:
      // the padding channels come out zero, as C4 values need (a 3x3
      // convolution to one channel, the segmentation mask's, was 16 ms on
      // the plain path's im2col).
      Conv2dShape quads = s;
      quads.cout = (cout + 3) / 4 * 4;
      bias.resize(quads.cout, 0.f);
      if (!slopes.empty()) slopes.resize(quads.cout, 0.f);
      // The kernel and its tile are chosen for one image's pixels, whatever
      // the batch: every batch size then runs the pipelines batch 1 (and
      // `vkmocap warmup`) built.
      ConvC4Tile tile = ConvC4Tile::for_device(r.ctx.device().info());
      tile.p = tile.channel_lane_pixels(uint64_t(os.h) * os.w, quads.cout);
      const Conv2dC4& conv = r.conv_c4([&] {
        std::vector<float> w = engine_weights();
        w.resize(std::size_t(quads.cout) * cin_per_group * kh * kw, 0.f);
        return std::make_unique<Conv2dC4>(r.ctx, quads, w, bias, act, tile, slopes);
      });
      const Tensor& x = r.quads(input);
      const Tensor* residual = add ? &r.quads(residual_input) : nullptr;
      conv.record(r.seq, x, r.define_quads(output), is.n, is.h, is.w, residual);
    }
    return;
  }
  const Conv2d& conv = r.conv([&] { return std::make_unique<Conv2d>(r.ctx, r.gemm, s, engine_weights(), bias, act, slopes); });
  const Tensor& x = r.value(input);
  const Tensor* residual = add ? &r.value(residual_input) : nullptr;
  const Tensor& y = r.define(output);
  const std::size_t scratch_floats = conv.scratch_floats(is.n, is.h, is.w);
  const Tensor* scratch = scratch_floats ? &r.pool.acquire(scratch_floats) : nullptr;
  conv.record(r.seq, x, y, is.n, is.h, is.w, scratch, residual);
  if (scratch) r.pool.release(*scratch);
}

void op_fully_connected(OperatorRecorder& r) {
  const fmt::Operator& op = r.op;
  const fmt::OpOptions& o = r.options;
  const TensorInfo& w_info = r.in_info(1);
  if (w_info.shape.size() != 2) r.unsupported("weights are not a matrix");
  const uint32_t outputs = uint32_t(w_info.shape[0]), inputs = uint32_t(w_info.shape[1]);
  const TensorInfo& x_info = r.in_info(0);
  if (inputs == 0 || x_info.elements() % inputs) r.unsupported("input size does not match the weights");
  const uint32_t rows = uint32_t(x_info.elements() / inputs);
  if (!layouts_agree(r.out_info())) r.unsupported("an image-shaped output is not supported");
  // y[rows][out] = x[rows][in] W^T + b: B = W^T, row-major [in][out], packed once.
  const std::vector<float>& w = r.constant_floats(1);
  const Tensor& wt_t = r.shared_constant([&] {
    std::vector<float> wt(w.size());
    for (uint32_t row = 0; row < outputs; ++row)
      for (uint32_t c = 0; c < inputs; ++c) wt[std::size_t(c) * outputs + row] = w[std::size_t(row) * inputs + c];
    return wt;
  });
  std::vector<float> bias(outputs, 0.f);
  if (op.inputs.size() > 2 && op.inputs[2] >= 0) bias = r.constant_floats(2);
  if (bias.size() != outputs) r.unsupported("bias does not match the outputs");
  const Tensor& bias_t = r.constant(std::move(bias));
  r.macs += double(rows) * outputs * inputs;
  const Tensor& x = r.nhwc(op.inputs[0]);
  r.gemm.record(r.seq, x, wt_t, &bias_t, r.define(op.outputs[0]), {rows, outputs, inputs}, BiasMode::per_column,
               r.fused(o.activation));
}

}  // namespace vkm::models::tflite
