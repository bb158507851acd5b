#version 450
#extension GL_GOOGLE_include_directive : require
// Zero padding on channel quads C4 = [C/4][H][W][4] (TFLite PAD on NHWC):
// output texel (q, j, i) = input texel (q - c0, j - y0, i - x0), zeros outside.
// C, Co and c0 count quads here: the channel padding before is whole quads.
layout(local_size_x = 64) in;
layout(binding = 0) uniform samplerBuffer x4;
layout(std430, binding = 1) writeonly buffer Out { vec4 y4[]; };
#include "layout_params.glsl"
#include "quotient.glsl"

void main() {
  const uint id = linear_id();
  if (id >= p.Co * p.Ho * p.Wo) return;
  const uint row = quotient(id, p.Wo), q = quotient(row, p.Ho);
  const int i = int(id - row * p.Wo) - p.x0, j = int(row - q * p.Ho) - p.y0, c = int(q) - p.c0;
  const bool inside = c >= 0 && c < int(p.C) && j >= 0 && j < int(p.H) && i >= 0 && i < int(p.W);
  y4[id] = inside ? texelFetch(x4, (c * int(p.H) + j) * int(p.W) + i) : vec4(0.0);
}
