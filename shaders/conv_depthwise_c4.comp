#version 450
#extension GL_GOOGLE_include_directive : require
// Depthwise convolution (one filter per channel, depth multiplier 1) on
// channel quads C4 = [C/4][N][H][W][4] (N images):
// y[c][n][oy][ox] = act(b[c] + sum_{ky,kx} w[c][ky][kx] x[c][n][oy*sh + ky*dh - ph][ox*SW + kx*DW - pw]).
// An invocation computes TX neighbouring outputs of one row for four
// channels: per kernel row it fetches the SEG input texels the run reads
// (each four channels of one pixel) and one weight texel per tap, then does
// 4*TX FMAs per tap on whole vec4s. Lanes run along the rows of one quad
// (the lanes of a subgroup fetch the same weight texels, but where a plane
// ends), and any width
// works (no texel straddles two rows: a texel is one pixel), which is what
// the row-quad kernel on [C][H][W] could not do for rows 14 or 7 wide.
// Padding (any amount on any side) reads zeros.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint KH = 3;
layout(constant_id = 1) const uint KW = 3;
layout(constant_id = 2) const uint SW = 1;
layout(constant_id = 3) const uint DW = 1;
layout(constant_id = 4) const uint TX = 4;
// The epilogue is a constant of the pipeline (llvmpipe pays for both sides
// of a branch on a push constant): 0 none, 1 ReLU, 2 ReLU6, 3 sigmoid, 4 PReLU.
layout(constant_id = 5) const uint ACTIVATION = 0;
const uint SEG = (TX - 1u) * SW + (KW - 1u) * DW + 1u;  // input pixels a run reads per kernel row

layout(binding = 0) uniform samplerBuffer x4;      // input, C4
layout(binding = 1) uniform samplerBuffer w4;      // texel c4 * KH*KW + ky*KW + kx: that tap's four channels
layout(binding = 2) uniform samplerBuffer bias4;   // texel c4
layout(std430, binding = 3) writeonly buffer Out { vec4 y4[]; };  // output, C4
layout(binding = 4) uniform samplerBuffer slopes4;  // PReLU slopes, texel c4 (ACTIVATION 4)
layout(push_constant) uniform Params {
  uint C4, N, H, W, Ho, Wo;
  uint sh, dh;
  int ph, pw;
} p;

#include "activation.glsl"
#include "quotient.glsl"

void main() {
  // One index over (plane, output row, run along the row), so that small
  // planes (7 x 7: 14 runs) share workgroups instead of leaving most of one
  // idle per quad; plane c4*N + n is image n's channel quad c4.
  const uint runs = (p.Wo + TX - 1u) / TX;
  const uint g = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (g >= runs * p.Ho * p.C4 * p.N) return;
  const uint row = quotient(g, runs), image_plane = quotient(row, p.Ho), c4 = quotient(image_plane, p.N);
  const uint oy = row - image_plane * p.Ho, ox0 = (g - row * runs) * TX;
  const int x0 = int(ox0 * SW) - p.pw;
  const vec4 b = texelFetch(bias4, int(c4));
  vec4 acc[TX];
  for (uint t = 0u; t < TX; ++t) acc[t] = b;
  const int plane = int(image_plane * p.H * p.W);
  for (uint ky = 0u; ky < KH; ++ky) {
    const int iy = int(oy * p.sh + ky * p.dh) - p.ph;
    if (iy < 0 || iy >= int(p.H)) continue;
    const int row = plane + iy * int(p.W);
    vec4 seg[SEG];
    for (uint s = 0u; s < SEG; ++s) {
      const int ix = x0 + int(s);
      seg[s] = ix >= 0 && ix < int(p.W) ? texelFetch(x4, row + ix) : vec4(0.0);
    }
    for (uint kx = 0u; kx < KW; ++kx) {
      const vec4 w = texelFetch(w4, int(c4 * KH * KW + ky * KW + kx));
      for (uint t = 0u; t < TX; ++t) acc[t] = fma(w, seg[t * SW + kx * DW], acc[t]);
    }
  }
  const vec4 slope = ACTIVATION == 4u ? texelFetch(slopes4, int(c4)) : vec4(0.0);
  const uint out_row = (image_plane * p.Ho + oy) * p.Wo;
  for (uint t = 0u; t < TX; ++t)
    if (ox0 + t < p.Wo) y4[out_row + ox0 + t] = activate4(acc[t], ACTIVATION, slope);
}
