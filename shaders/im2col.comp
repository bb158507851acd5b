#version 450
#extension GL_GOOGLE_include_directive : require
// Unfolds the receptive fields of a convolution into GEMM columns:
// cols[(c*kh + ky)*kw + kx][(n*Ho + oy)*Wo + ox] = x[c0+c][n][oy*sh - ph + ky*dh][ox*sw - pw + kx*dw]
// (zero outside the image). Input layout [C][N][H][W].
// One invocation per output column, looping over the rows (c, ky, kx): the
// column's position is divided out once, not per element — per lane, integer
// division is scalar on a CPU device and costs more than the copy itself.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Cols { float cols[]; };
#include "conv_params.glsl"

void main() {
  const uint col = linear_id();
  const uint columns = p.N * p.Ho * p.Wo;
  if (col >= columns) return;
  const uint ox = col % p.Wo, oy = (col / p.Wo) % p.Ho, n = col / (p.Wo * p.Ho);
  const int y0 = int(oy * p.sh) - p.ph, x0 = int(ox * p.sw) - p.pw;
  uint row = 0u;
  for (uint c = 0u; c < p.C; ++c) {
    const uint plane = ((p.c0 + c) * p.N + n) * p.H;
    for (uint ky = 0u; ky < p.kh; ++ky) {
      const int iy = y0 + int(ky * p.dh);
      const bool row_inside = iy >= 0 && iy < int(p.H);
      for (uint kx = 0u; kx < p.kw; ++kx, ++row) {
        const int ix = x0 + int(kx * p.dw);
        float v = 0.0;
        if (row_inside && ix >= 0 && ix < int(p.W)) v = x[(plane + uint(iy)) * p.W + uint(ix)];
        cols[row * columns + col] = v;
      }
    }
  }
}
