#version 450
#extension GL_GOOGLE_include_directive : require
// Zero padding of a [C][H][W] activation (TFLite PAD on NHWC, channels included):
// y[c][j][i] = x[c - c0][j - y0][i - x0], 0 outside x.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
#include "layout_params.glsl"

void main() {
  const uint id = linear_id();
  if (id >= p.Co * p.Ho * p.Wo) return;
  const int i = int(id % p.Wo) - p.x0, j = int((id / p.Wo) % p.Ho) - p.y0, c = int(id / (p.Wo * p.Ho)) - p.c0;
  float v = 0.0;
  if (c >= 0 && c < int(p.C) && j >= 0 && j < int(p.H) && i >= 0 && i < int(p.W))
    v = x[(uint(c) * p.H + uint(j)) * p.W + uint(i)];
  y[id] = v;
}
