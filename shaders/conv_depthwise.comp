#version 450
#extension GL_GOOGLE_include_directive : require
// Depthwise convolution (one input channel per group), [C][N][H][W]:
// y[o][n][oy][ox] = act(b[o] + sum_{ky,kx} w[o][ky][kx] x[o / M][n][iy][ix]),
// M = output channels per input channel. Each invocation makes a run of TX
// outputs along a row: the KH x KW weights are loaded once, and each input
// row segment the run covers, SEG = (TX-1)*SW + (KW-1)*DW + 1 values, is
// loaded once and reused by every tap (loads cost more than FMAs on a CPU
// device). The grid: x = run within the plane (one division per invocation),
// z = channel and image.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint KH = 3;
layout(constant_id = 1) const uint KW = 3;
layout(constant_id = 2) const uint TX = 4;
layout(constant_id = 3) const uint SW = 1;
layout(constant_id = 4) const uint DW = 1;
const uint SEG = (TX - 1u) * SW + (KW - 1u) * DW + 1u;
layout(binding = 0) uniform samplerBuffer x;  // input, one float per texel
layout(binding = 1) uniform samplerBuffer w;  // [Cout][1][KH][KW]
layout(binding = 2) uniform samplerBuffer bias;
layout(std430, binding = 3) writeonly buffer Out { float y[]; };
#include "conv_params.glsl"
#include "activation.glsl"

void main() {
  const uint runs = (p.Wo + TX - 1u) / TX;
  const uint id = gl_GlobalInvocationID.x, plane = gl_GlobalInvocationID.z;
  if (id >= runs * p.Ho || plane >= p.Cout * p.N) return;
  const uint oy = id / runs, ox0 = (id - oy * runs) * TX;
  const uint o = plane / p.N, n = plane - o * p.N;
  const uint c = o / (p.Cout / p.groups);
  float k[KH * KW];
  for (uint i = 0u; i < KH * KW; ++i) k[i] = texelFetch(w, int(o * KH * KW + i)).r;
  float acc[TX];
  const float b = texelFetch(bias, int(o)).r;
  for (uint t = 0u; t < TX; ++t) acc[t] = b;
  const uint base = (c * p.N + n) * p.H;
  const int ix0 = int(ox0 * SW) - p.pw;
  for (uint ky = 0u; ky < KH; ++ky) {
    const int iy = int(oy * p.sh + ky * p.dh) - p.ph;
    if (iy < 0 || iy >= int(p.H)) continue;
    const uint row = (base + uint(iy)) * p.W;
    float seg[SEG];
    for (uint i = 0u; i < SEG; ++i) {
      const int ix = ix0 + int(i);
      seg[i] = ix >= 0 && ix < int(p.W) ? texelFetch(x, int(row) + ix).r : 0.0;
    }
    for (uint kx = 0u; kx < KW; ++kx)
      for (uint t = 0u; t < TX; ++t) acc[t] += k[ky * KW + kx] * seg[t * SW + kx * DW];
  }
  const uint out_row = (plane * p.Ho + oy) * p.Wo;
  for (uint t = 0u; t < TX; ++t)
    if (ox0 + t < p.Wo) y[out_row + ox0 + t] = activate(acc[t], p.activation);
}
