#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// conv_c4.comp with the roles of the operands swapped: each lane owns one
// output channel quad (a C4 texel) and the input pixels are shared by subgroup
// shuffles. The maths, the layouts (C4 activations, weights packed per block
// of S output channels) and the epilogue are those of conv_c4.comp. What
// changes is the tile: 4*S channels by P pixels, where P is free instead of a
// multiple of S. At batch 1 ResNet's layers 2 to 4 have 784, 196 and 49
// pixels: conv_c4's 32-pixel tiles compute 800, 224 and 64 of them, tiles of
// P = 16, 14 and 13 compute 784, 196 and 52 (ConvC4Tile::channel_lane_pixels).
//
// Lane l owns output channels m0 + 4l .. m0 + 4l + 3 for the tile's P pixels
// n0 .. n0 + P - 1. Per (tap, channel quad) q it fetches its four channels'
// weight texels and one input texel for each of the pixels n0 + l + f*S
// (f < F), and gets pixel i's texel from lane i % S: 4 + F fetches and 4*P
// shuffles for 16*P FMAs per lane (conv_c4 at 16:1:2: 3 fetches and 64
// shuffles for 128).
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint P = 14;
layout(constant_id = 2) const uint ACTIVATION = 0;  // see conv_c4.comp
layout(constant_id = 3) const bool RESIDUAL = false;

layout(binding = 0) uniform samplerBuffer x4;     // input, C4
layout(binding = 1) uniform samplerBuffer w4;     // weights, packed as for conv_c4
layout(binding = 2) uniform samplerBuffer bias4;  // four output channels per texel
layout(std430, binding = 3) writeonly buffer Out { vec4 y4[]; };  // output, C4
layout(binding = 4) uniform samplerBuffer r4;                    // residual, C4, added before the activation
layout(binding = 5) uniform samplerBuffer slopes4;  // PReLU slopes, four output channels per texel (ACTIVATION 4)
layout(push_constant) uniform Params {
  uint Cin4, N, H, W;
  uint kh, kw, sh, sw;
  int ph, pw;
  uint dh, dw;
  uint Ho, Wo, Cout;
} p;

#include "activation.glsl"

const uint S = gl_WorkGroupSize.x;
const uint F = (P + S - 1) / S;  // input fetches per quad
float acc[4][P];                 // acc[c][i]: output channel m0 + 4*lane + c, pixel n0 + i

#define LANE_PIXELS F
#include "c4_receptive_field.glsl"

// acc += W[the lane's four channels][quad q] x X[channel quad c4][the tile's pixels at this tap].
#define ACCUMULATE_QUAD(q, c4)                                                                     \
  {                                                                                                \
    vec4 wq[4], xq[F];                                                                             \
    for (uint c = 0; c < 4; ++c) wq[c] = texelFetch(w4, w_texel[c] + int((q) * S));                \
    for (uint f = 0; f < F; ++f) xq[f] = texelFetch(x4, int((c4) * plane) + texel[f]) * inside[f]; \
    for (uint kk = 0; kk < 4; ++kk)                                                                \
      for (uint i = 0; i < P; ++i) {                                                               \
        const float x = subgroupShuffle(xq[i / S][kk], i % S); /* X[4 c4 + kk][pixel n0 + i] */    \
        for (uint c = 0; c < 4; ++c) acc[c][i] = fma(wq[c][kk], x, acc[c][i]);                     \
      }                                                                                            \
  }

void main() {
  const uint lane = gl_LocalInvocationID.x;
  const uint columns = p.N * p.Ho * p.Wo, plane = p.N * p.H * p.W;
  // As in conv_c4, workgroups that follow each other share their pixels
  // (sharing the weights instead measured the same at batch 1).
  const uint n0 = gl_WorkGroupID.y * P;
  const uint m0 = gl_WorkGroupID.x * 4u * S;
  const uint quads = p.kh * p.kw * p.Cin4;

  // Where each pixel the lane fetches reads its receptive field (pixels past
  // the tile or the end are clamped; their products are never stored).
  int x_origin[F], y_origin[F], image_base[F];
  for (uint f = 0; f < F; ++f)
    pixel_origin(min(n0 + min(lane + f * S, P - 1u), columns - 1u), x_origin[f], y_origin[f], image_base[f]);
  // Texel of W[m][q = 0] for the lane's channels m = m0 + 4*lane + c (blocks of S channels).
  int w_texel[4];
  for (uint c = 0; c < 4; ++c) {
    const uint m = m0 + 4u * lane + c;
    w_texel[c] = int((m / S) * quads * S + m % S);
  }
  for (uint c = 0; c < 4; ++c)
    for (uint i = 0; i < P; ++i) acc[c][i] = 0.0;

  uint q = 0u;
  for (uint ky = 0u; ky < p.kh; ++ky)
    for (uint kx = 0u; kx < p.kw; ++kx) {
      int texel[F];
      float inside[F];
      tap_texels(ky, kx, x_origin, y_origin, image_base, texel, inside);
      for (uint c4 = 0u; c4 < p.Cin4; ++c4, ++q) ACCUMULATE_QUAD(q, c4);
    }

  // The lane's quad of channels is one C4 texel per pixel.
  const uint m = m0 + 4u * lane;
  if (m >= p.Cout) return;
  const vec4 b = texelFetch(bias4, int(m / 4u));
  for (uint i = 0; i < P; ++i) {
    const uint n = n0 + i;
    if (n >= columns) break;
    const uint at = (m / 4u) * columns + n;
    vec4 v = vec4(acc[0][i], acc[1][i], acc[2][i], acc[3][i]) + b;
    if (RESIDUAL) v += texelFetch(r4, int(at));
    y4[at] = activate4(v, ACTIVATION, ACTIVATION == 4u ? texelFetch(slopes4, int(m / 4u)) : vec4(0.0));
  }
}
