#pragma once
// C[M,N] = act(A[M,K] B[K,N] + bias [+ residual]): the building block of fully connected
// layers and 1x1 convolutions. Three kernels:
//   quads  (lavapipe, the default there): A and B fetched as RGBA texels, four
//          columns per lane, rows shared by shuffles; needs N and the leading
//          dimensions to be multiples of 4, no residual, bias per row or none,
//          B not in panels — other calls run bcast;
//   bcast  (CPU Vulkan, lavapipe): one subgroup per workgroup; every A and B
//          value is loaded once per subgroup and shared by subgroup shuffles;
//   lanes  (CPU Vulkan without subgroup shuffles): rows shared, columns per lane;
//   tiled  (GPUs): shared-memory tiles and register tiles.
// The variant is chosen from the device type and can be overridden with
// VKMOCAP_GEMM=quads:S:RB, bcast:S:R:TN, lanes:WG:TM:TN or tiled:WX:WY:T:BK.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "compute/activation.hpp"
#include "compute/tensor.hpp"

namespace vkm {

class Context;
class Sequence;
struct DeviceInfo;

enum class BiasMode : uint32_t { none = 0, per_row = 1, per_column = 2 };

struct GemmShape {
  uint32_t M = 0, N = 0, K = 0;
  uint32_t lda = 0, ldb = 0, ldc = 0;  // 0 = packed (K, N, N)
  uint32_t b_panel = 0;                // 0 = B row-major; P = B in column panels (pack_b_panels)
};

// B[K,N] row-major -> column panels of width P (panel-major, then k, then
// column within the panel; the last panel zero-padded). Weights are packed
// once at load, so every workgroup reads its part of B contiguously.
std::vector<float> pack_b_panels(const float* b, uint32_t K, uint32_t N, uint32_t P);

struct GemmVariant {
  enum class Kind { lanes, bcast, quads, tiled } kind = Kind::lanes;
  // lanes: wg = lanes per workgroup, tm = rows, tn = columns per lane.
  // bcast: wg = subgroup size, tm = rows per lane (R), tn = columns per lane.
  // quads: wg = subgroup size, tm = rows per workgroup (RB).
  // tiled: wx, wy = workgroup, t = register tile side, bk = shared-memory depth.
  uint32_t wg = 8, tm = 4, tn = 2;
  uint32_t wx = 16, wy = 16, t = 4, bk = 16;

  static GemmVariant for_device(const DeviceInfo& device);
  static GemmVariant parse(const std::string& text);  // "bcast:8:4:4", "quads:16:8", "lanes:8:4:2", "tiled:16:16:4:16"
  std::string describe() const;
  // The panel width whose panels each workgroup reads whole.
  uint32_t panel_width() const;
};

class Gemm {
 public:
  explicit Gemm(Context& context, std::optional<GemmVariant> variant = std::nullopt);

  const GemmVariant& variant() const { return variant_; }

  // bias may be null (then bias_mode is ignored); residual (M x N, leading
  // dimension ldc) is added before the activation when given.
  // Activation::prelu needs prelu_slopes, one per row of C.
  void record(Sequence& seq, const Tensor& a, const Tensor& b, const Tensor* bias, const Tensor& c,
              GemmShape shape, BiasMode bias_mode = BiasMode::none, Activation activation = Activation::none,
              const Tensor* residual = nullptr, const Tensor* prelu_slopes = nullptr) const;

 private:
  Context& context_;
  GemmVariant variant_;
  Tensor no_bias_;
};

}  // namespace vkm
