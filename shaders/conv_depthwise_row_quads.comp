#version 450
#extension GL_GOOGLE_include_directive : require
// Depthwise convolution (one input channel per group), [C][N][H][W], for
// images whose input and output rows are a multiple of 4 wide:
// y[o][n][oy][ox] = act(b[o] + sum_{ky,kx} w[o][ky][kx] x[o / M][n][iy][ix]).
// Like conv_depthwise, each invocation makes a run of TX = 8 outputs along a
// row, but the input is read as RGBA texels of four neighbouring pixels of a
// row and the outputs are written four at a time. On lavapipe a scalar load
// is a gather and a texel fetch of four floats costs about the same, so a
// row segment of a 3x3 run (10 values) is 3 or 4 fetches instead of 10.
// Rows start on a texel (W % 4 == 0), so a texel is wholly inside a row or
// wholly in the padding; and a run's first input column, ox0 * SW - pw, sits
// at the same place LEAD in its texel for every run (ox0 is a multiple of 8),
// which makes every index into the fetched values a constant.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint KH = 3;
layout(constant_id = 1) const uint KW = 3;
layout(constant_id = 2) const uint SW = 1;
layout(constant_id = 3) const uint DW = 1;
layout(constant_id = 4) const uint LEAD = 0;  // (-pw) mod 4
// The activation is a constant of the pipeline: on a push constant llvmpipe
// pays for every activation's code under an execution mask.
layout(constant_id = 5) const uint ACTIVATION = 0;
const uint TX = 8u;
const uint SEG = (TX - 1u) * SW + (KW - 1u) * DW + 1u;  // input values a run reads per row
const uint QUADS = (LEAD + SEG + 3u) / 4u;                // texels that hold them
layout(binding = 0) uniform samplerBuffer x4;    // input, texel = four pixels of a row
layout(binding = 1) uniform samplerBuffer w;     // [Cout][1][KH][KW], one float per texel
layout(binding = 2) uniform samplerBuffer bias;  // [Cout]
layout(std430, binding = 3) writeonly buffer Out { vec4 y4[]; };  // output, four pixels of a row per element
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
  const uint quads_per_row = p.W / 4u;
  const uint base = (c * p.N + n) * p.H;
  // The texel (within the row) holding input column ox0 * SW - pw - LEAD, an exact quarter.
  const int q0 = (int(ox0 * SW) - p.pw - int(LEAD)) / 4;
  for (uint ky = 0u; ky < KH; ++ky) {
    const int iy = int(oy * p.sh + ky * p.dh) - p.ph;
    if (iy < 0 || iy >= int(p.H)) continue;
    const int row = int((base + uint(iy)) * quads_per_row);
    float seg[QUADS * 4u];
    for (uint q = 0u; q < QUADS; ++q) {
      const int qx = q0 + int(q);
      const vec4 v = qx >= 0 && qx < int(quads_per_row) ? texelFetch(x4, row + qx) : vec4(0.0);
      seg[4u * q] = v.x, seg[4u * q + 1u] = v.y, seg[4u * q + 2u] = v.z, seg[4u * q + 3u] = v.w;
    }
    for (uint kx = 0u; kx < KW; ++kx)
      for (uint t = 0u; t < TX; ++t) acc[t] += k[ky * KW + kx] * seg[LEAD + t * SW + kx * DW];
  }
  const uint out_quad = ((plane * p.Ho + oy) * p.Wo + ox0) / 4u;
  for (uint t = 0u; t < TX; t += 4u)
    if (ox0 + t < p.Wo)
      y4[out_quad + t / 4u] = vec4(activate(acc[t], ACTIVATION), activate(acc[t + 1u], ACTIVATION),
                                   activate(acc[t + 2u], ACTIVATION), activate(acc[t + 3u], ACTIVATION));
}
