#version 450
#extension GL_GOOGLE_include_directive : require
// Unfolds the receptive fields of a convolution into GEMM columns:
// cols[(c*kh + ky)*kw + kx][n*Ho*Wo + oy*Wo + ox] = x[c0+c][n][oy*sh - ph + ky*dh][ox*sw - pw + kx*dw]
// (zero outside the image). Input layout [C][N][H][W].
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Cols { float cols[]; };
#include "conv_params.glsl"

void main() {
  const uint id = linear_id();
  const uint columns = p.N * p.Ho * p.Wo;
  if (id >= p.C * p.kh * p.kw * columns) return;
  const uint col = id % columns, row = id / columns;
  const uint kx = row % p.kw, ky = (row / p.kw) % p.kh, c = row / (p.kw * p.kh);
  const uint ox = col % p.Wo, oy = (col / p.Wo) % p.Ho, n = col / (p.Wo * p.Ho);
  const int iy = int(oy * p.sh + ky * p.dh) - p.ph, ix = int(ox * p.sw + kx * p.dw) - p.pw;
  float v = 0.0;
  if (iy >= 0 && iy < int(p.H) && ix >= 0 && ix < int(p.W))
    v = x[(((p.c0 + c) * p.N + n) * p.H + uint(iy)) * p.W + uint(ix)];
  cols[id] = v;
}
