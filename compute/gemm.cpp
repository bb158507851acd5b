#include "compute/gemm.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "compute/context.hpp"
#include "compute/device.hpp"
#include "compute/error.hpp"
#include "compute/sequence.hpp"
#include "shaders/shader_ids.hpp"

namespace vkm {
namespace {

struct GemmPush {
  uint32_t M, N, K, lda, ldb, ldc, bias_mode, activation, b_panel, residual;
};

// Matches shaders/gemm_quads.comp.
struct QuadsPush {
  uint32_t M, N, K, lda, ldb, ldc, bias_mode, activation;
};

uint32_t ceil_div(uint32_t a, uint32_t b) { return (a + b - 1) / b; }

}  // namespace

GemmVariant GemmVariant::for_device(const DeviceInfo& device) {
  if (const char* env = std::getenv("VKMOCAP_GEMM")) return parse(env);
  GemmVariant v;
  if (device.kind != DeviceKind::cpu) {
    v.kind = Kind::tiled;  // 16x16 threads, 4x4 register tiles, 16-deep shared tiles
  } else if (device.runs_shuffle_kernels()) {
    // Texel fetches where the shapes allow (bench/README.md); bcast with 4x4
    // per lane (2x2 at 16 lanes) otherwise, the best ratio of FMAs to loads
    // before the accumulators crowd out everything else.
    v.kind = Kind::quads;
    v.wg = device.subgroup_size;
    v.tm = std::min(8u, device.subgroup_size);
    v.tn = device.subgroup_size >= 16 ? 2 : 4;
  } else {
    v.kind = Kind::lanes;
    v.wg = 8, v.tm = 6, v.tn = 2;
  }
  return v;
}

GemmVariant GemmVariant::parse(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
  auto number = [&](std::size_t i) {
    try {
      unsigned long v = std::stoul(parts.at(i));
      if (v == 0 || v > 1024) throw std::out_of_range("");
      return static_cast<uint32_t>(v);
    } catch (...) {
      throw Error("bad GEMM variant '" + text + "' (want quads:S:RB, bcast:S:R:TN, lanes:WG:TM:TN or tiled:WX:WY:T:BK)");
    }
  };
  GemmVariant v;
  if (!parts.empty() && parts[0] == "lanes" && parts.size() == 4) {
    v.kind = Kind::lanes;
    v.wg = number(1), v.tm = number(2), v.tn = number(3);
  } else if (!parts.empty() && parts[0] == "bcast" && parts.size() == 4) {
    v.kind = Kind::bcast;
    v.wg = number(1), v.tm = number(2), v.tn = number(3);
  } else if (!parts.empty() && parts[0] == "quads" && parts.size() == 3) {
    v.kind = Kind::quads;
    v.wg = number(1), v.tm = number(2);
    v.tn = v.wg >= 16 ? 2 : 4;  // of the bcast fallback
    if (v.tm > v.wg) number(99);
  } else if (!parts.empty() && parts[0] == "tiled" && parts.size() == 5) {
    v.kind = Kind::tiled;
    v.wx = number(1), v.wy = number(2), v.t = number(3), v.bk = number(4);
  } else {
    number(99);  // throws the message above
  }
  return v;
}

uint32_t GemmVariant::panel_width() const {
  switch (kind) {
    case Kind::bcast: return wg * tn;
    case Kind::quads: return wg * tn;  // panels go to the bcast fallback
    case Kind::lanes: return wg * tn;
    default: return wx * t;
  }
}

std::vector<float> pack_b_panels(const float* b, uint32_t K, uint32_t N, uint32_t P) {
  uint32_t panels = (N + P - 1) / P;
  std::vector<float> packed(size_t(panels) * P * K, 0.f);
  for (uint32_t k = 0; k < K; ++k)
    for (uint32_t n = 0; n < N; ++n) packed[size_t(n / P) * P * K + size_t(k) * P + n % P] = b[size_t(k) * N + n];
  return packed;
}

std::string GemmVariant::describe() const {
  std::ostringstream s;
  if (kind == Kind::lanes)
    s << "lanes:" << wg << ":" << tm << ":" << tn;
  else if (kind == Kind::bcast)
    s << "bcast:" << wg << ":" << tm << ":" << tn;
  else if (kind == Kind::quads)
    s << "quads:" << wg << ":" << tm;
  else
    s << "tiled:" << wx << ":" << wy << ":" << t << ":" << bk;
  return s.str();
}

Gemm::Gemm(Context& context, std::optional<GemmVariant> variant)
    : context_(context),
      variant_(variant ? *variant : GemmVariant::for_device(context.device().info())),
      no_bias_(context, 16) {
  const DeviceInfo& info = context.device().info();
  uint32_t invocations = variant_.kind != GemmVariant::Kind::tiled ? variant_.wg : variant_.wx * variant_.wy;
  if (invocations > info.max_workgroup_invocations)
    throw Error("GEMM variant " + variant_.describe() + " exceeds the device's workgroup size");
  // The shuffles of the bcast and quads kernels need the workgroup to be exactly one subgroup.
  const bool shuffles = variant_.kind == GemmVariant::Kind::bcast || variant_.kind == GemmVariant::Kind::quads;
  if (shuffles && (!info.subgroup_shuffle || variant_.wg != info.subgroup_size))
    throw Error("GEMM variant " + variant_.describe() + " needs subgroup shuffles with subgroup size " +
                std::to_string(variant_.wg) + " (device: " + std::to_string(info.subgroup_size) + ")");
}

void Gemm::record(Sequence& seq, const Tensor& a, const Tensor& b, const Tensor* bias, const Tensor& c,
                  GemmShape s, BiasMode bias_mode, Activation activation, const Tensor* residual,
                  const Tensor* prelu_slopes) const {
  if (s.lda == 0) s.lda = s.K;
  if (s.ldb == 0) s.ldb = s.N;
  if (s.ldc == 0) s.ldc = s.N;
  if (s.M == 0 || s.N == 0) return;
  auto need = [](const Tensor& t, uint64_t floats, const char* what) {
    if (t.bytes() < floats * 4) throw Error(std::string("GEMM: tensor ") + what + " is too small for the shape");
  };
  if (s.K > 0) {
    need(a, uint64_t(s.M - 1) * s.lda + s.K, "A");
    need(b, s.b_panel ? uint64_t(s.N + s.b_panel - 1) / s.b_panel * s.b_panel * s.K : uint64_t(s.K - 1) * s.ldb + s.N,
         "B");
  }
  need(c, uint64_t(s.M - 1) * s.ldc + s.N, "C");
  if (residual) need(*residual, uint64_t(s.M - 1) * s.ldc + s.N, "residual");
  if (!bias) bias_mode = BiasMode::none;
  if (bias_mode == BiasMode::per_row) need(*bias, s.M, "bias");
  if (bias_mode == BiasMode::per_column) need(*bias, s.N, "bias");
  const bool prelu = activation == Activation::prelu;
  if (prelu && !prelu_slopes) throw Error("GEMM: PReLU needs its slopes");
  if (prelu) need(*prelu_slopes, s.M, "of PReLU slopes");

  GemmPush push{s.M, s.N, s.K, s.lda, s.ldb, s.ldc, static_cast<uint32_t>(bias_mode),
                static_cast<uint32_t>(activation), s.b_panel, residual ? 1u : 0u};
  const Tensor& bias_tensor = bias ? *bias : no_bias_;
  const Tensor& residual_tensor = residual ? *residual : no_bias_;
  const Tensor& slopes = prelu ? *prelu_slopes : no_bias_;
  const uint32_t prelu_spec = prelu ? 1u : 0u;
  const GemmVariant& v = variant_;
  // quads fetches rows of A, B and C in texels of 4 floats, A's last quad
  // reaching into the row's padding.
  const bool quads_fit = s.N % 4 == 0 && s.lda % 4 == 0 && s.ldb % 4 == 0 && s.ldc % 4 == 0 && s.K > 0 &&
                         s.b_panel == 0 && bias_mode != BiasMode::per_column &&
                         a.bytes() >= (uint64_t(s.M - 1) * s.lda + (s.K + 3) / 4 * 4) * 4;
  if (v.kind == GemmVariant::Kind::quads && quads_fit) {
    QuadsPush qp{s.M, s.N, s.K, s.lda, s.ldb, s.ldc, static_cast<uint32_t>(bias_mode), static_cast<uint32_t>(activation)};
    Groups groups{ceil_div(s.M, v.tm), ceil_div(s.N, 4 * v.wg), 1};
    seq.dispatch(context_.kernel(shaders::id::gemm_quads),
                 {texels(a, 4), texels(b, 4), texels(bias_tensor), out(c), texels(slopes), texels(residual_tensor, 4)}, qp,
                 groups, {v.wg, v.tm, prelu_spec, residual ? 1u : 0u});
  } else if (v.kind == GemmVariant::Kind::bcast || v.kind == GemmVariant::Kind::quads) {
    const uint32_t rows_per_lane = v.kind == GemmVariant::Kind::quads ? v.tn : v.tm;  // quads falls back to R = TN
    Groups groups{ceil_div(s.N, v.wg * v.tn), ceil_div(s.M, v.wg * rows_per_lane), 1};
    seq.dispatch(context_.kernel(shaders::id::gemm_bcast), {in(a), in(b), in(bias_tensor), out(c), in(residual_tensor), in(slopes)},
                 push, groups, {v.wg, rows_per_lane, v.tn, prelu_spec});
  } else if (v.kind == GemmVariant::Kind::lanes) {
    Groups groups{ceil_div(s.N, v.wg * v.tn), ceil_div(s.M, v.tm), 1};
    seq.dispatch(context_.kernel(shaders::id::gemm_lanes), {in(a), in(b), in(bias_tensor), out(c), in(residual_tensor), in(slopes)},
                 push, groups, {v.wg, v.tm, v.tn, prelu_spec});
  } else {
    Groups groups{ceil_div(s.N, v.wx * v.t), ceil_div(s.M, v.wy * v.t), 1};
    seq.dispatch(context_.kernel(shaders::id::gemm_tiled), {in(a), in(b), in(bias_tensor), out(c), in(residual_tensor), in(slopes)},
                 push, groups, {v.wx, v.wy, v.t, v.bk, prelu_spec});
  }
}

}  // namespace vkm
