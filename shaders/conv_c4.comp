#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// Convolution as an implicit GEMM on activations laid out in channel quads,
// C4 = [C/4][N*H*W][4] (texel (c4, column) holds channels 4c4 .. 4c4+3 of one
// pixel), for CPU Vulkan (lavapipe). There a storage-buffer load is a loop over
// the lanes with a branch per lane, while fetching an RGBA32F texel is eight
// 16-byte loads and a transpose: 32 floats for the price of one 8-float gather.
// So both operands are fetched as RGBA texels and nothing is unfolded in
// memory (no im2col buffer).
//
// GEMM view: C[cout][column] = sum_q W[cout][q] . X[q][column] with
// q = (ky*kw + kx)*Cin4 + c4 running over taps and channel quads.
// The workgroup is one subgroup of S lanes computing S*R output channels by
// S*TN output pixels: lane l owns pixels n0 + l + j*S and fetches, per q, one
// texel of weights for channel m0 + r*S + l (shared by subgroup shuffles) and
// one input texel per pixel — R + TN fetches for 4*R*S*TN FMAs.
// Weights are packed at load per block of S output channels:
// texel (m/S)*(taps*Cin4*S) + q*S + m%S, so a fetch reads S neighbouring texels.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint R = 1;
layout(constant_id = 2) const uint TN = 2;
// One loop over all (tap, quad) instead of taps then quads: llvmpipe pays for
// every loop level (execution masks, masked stores of the accumulators), so
// convolutions with one or two quads per tap (the 7x7 RGB stem: 10.4 ->
// 5.9 ms) want it, and the others are faster nested (bench/README.md).
layout(constant_id = 3) const bool FLAT_TAPS = false;
// The epilogue's activation and whether it adds a residual are constants of
// the pipeline: llvmpipe runs both sides of a branch on a push constant under
// an execution mask, so with them in push constants every output paid for the
// sigmoid's exp and for the residual fetch.
layout(constant_id = 4) const uint ACTIVATION = 0;
layout(constant_id = 5) const bool RESIDUAL = false;

layout(binding = 0) uniform samplerBuffer x4;  // input, C4
layout(binding = 1) uniform samplerBuffer w4;  // weights, packed as above
layout(binding = 2) uniform samplerBuffer bias4;  // four output channels per texel
layout(std430, binding = 3) writeonly buffer Out { vec4 y4[]; };       // output, C4
layout(binding = 4) uniform samplerBuffer r4;                         // residual, C4, added before the activation
layout(binding = 5) uniform samplerBuffer slopes4;  // PReLU slopes, four output channels per texel (ACTIVATION 4)
layout(push_constant) uniform Params {
  uint Cin4, N, H, W;
  uint kh, kw, sh, sw;
  int ph, pw;
  uint dh, dw;
  uint Ho, Wo, Cout;
} p;

#include "activation.glsl"
#define LANE_PIXELS TN
#include "c4_receptive_field.glsl"

float acc[R * gl_WorkGroupSize.x][TN];  // acc[i][j]: output channel m0 + i, pixel n0 + j*S

// acc += W[rows][quad q] x X[channel quad c4][the lane's pixels at this tap]
// (a macro: written as a function with array parameters it ran slower).
#define ACCUMULATE_QUAD(q, c4)                                                                     \
  {                                                                                                \
    vec4 wq[R], xq[TN];                                                                            \
    for (uint r = 0; r < R; ++r) wq[r] = texelFetch(w4, w_row[r] + int((q) * S));                  \
    for (uint j = 0; j < TN; ++j) xq[j] = texelFetch(x4, int((c4) * plane) + texel[j]) * inside[j]; \
    for (uint kk = 0; kk < 4; ++kk)                                                                \
      for (uint r = 0; r < R; ++r)                                                                 \
        for (uint i = 0; i < S; ++i) {                                                             \
          const float w = subgroupShuffle(wq[r][kk], i); /* W[m0 + r*S + i][4q + kk] */           \
          for (uint j = 0; j < TN; ++j) acc[r * S + i][j] = fma(w, xq[j][kk], acc[r * S + i][j]);  \
        }                                                                                          \
  }

void main() {
  const uint S = gl_WorkGroupSize.x;
  const uint lane = gl_LocalInvocationID.x;
  const uint columns = p.N * p.Ho * p.Wo, plane = p.N * p.H * p.W;
  // Workgroups that follow each other share their pixels (x runs over the
  // output-channel blocks): the input they stream stays in cache.
  const uint n0 = gl_WorkGroupID.y * S * TN + lane;
  const uint m0 = gl_WorkGroupID.x * S * R;
  const uint quads = p.kh * p.kw * p.Cin4;

  // Where each of the lane's pixels reads its receptive field (columns past
  // the end are clamped and their results dropped).
  int x_origin[TN], y_origin[TN], image_base[TN];
  for (uint j = 0; j < TN; ++j)
    pixel_origin(min(n0 + j * S, columns - 1u), x_origin[j], y_origin[j], image_base[j]);
  int w_row[R];  // texel of W[m0 + r*S + lane][q = 0]
  for (uint r = 0; r < R; ++r) w_row[r] = int((gl_WorkGroupID.x * R + r) * quads * S + lane);
  for (uint i = 0; i < R * S; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;

  if (FLAT_TAPS) {
    int texel[TN];
    float inside[TN];
    uint ky = 0u, kx = 0u, c4 = 0u;
    for (uint q = 0u; q < quads; ++q) {
      if (c4 == 0u) tap_texels(ky, kx, x_origin, y_origin, image_base, texel, inside);
      ACCUMULATE_QUAD(q, c4);
      if (++c4 == p.Cin4) {
        c4 = 0u;
        if (++kx == p.kw) kx = 0u, ++ky;
      }
    }
  } else {
    uint q = 0u;
    for (uint ky = 0u; ky < p.kh; ++ky)
      for (uint kx = 0u; kx < p.kw; ++kx) {
        int texel[TN];
        float inside[TN];
        tap_texels(ky, kx, x_origin, y_origin, image_base, texel, inside);
        for (uint c4 = 0u; c4 < p.Cin4; ++c4, ++q) ACCUMULATE_QUAD(q, c4);
      }
  }

  // Four output channels at a time: one C4 texel per pixel.
  for (uint i = 0; i < R * S; i += 4) {
    const uint m = m0 + i;
    if (m >= p.Cout) break;
    // One texel fetch: four storage-buffer loads of bias were 10% of the stem's time.
    const vec4 b = texelFetch(bias4, int(m / 4u));
    for (uint j = 0; j < TN; ++j) {
      const uint n = n0 + j * S;
      if (n >= columns) continue;
      const uint at = (m / 4u) * columns + n;
      vec4 v = vec4(acc[i][j], acc[i + 1][j], acc[i + 2][j], acc[i + 3][j]) + b;
      if (RESIDUAL) v += texelFetch(r4, int(at));
      y4[at] = activate4(v, ACTIVATION, ACTIVATION == 4u ? texelFetch(slopes4, int(m / 4u)) : vec4(0.0));
    }
  }
}
