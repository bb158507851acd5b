#version 450
#extension GL_GOOGLE_include_directive : require
// TFLite DEPTH_TO_SPACE (NHWC, block b) on [C][N][H][W]:
// y[c][n][j][i] = x[((j % b) * b + i % b) * Co + c][n][j / b][i / b].
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
#include "layout_params.glsl"

void main() {
  const uint id = linear_id();
  if (id >= p.Co * p.images * p.Ho * p.Wo) return;
  const uint i = id % p.Wo, j = (id / p.Wo) % p.Ho, plane = id / (p.Wo * p.Ho);
  const uint c = plane / p.images, n = plane % p.images;  // plane c*N + n of [C][N][H][W]
  const uint b = p.block;
  const uint cin = ((j % b) * b + i % b) * p.Co + c;
  y[id] = x[((cin * p.images + n) * p.H + j / b) * p.W + i / b];
}
