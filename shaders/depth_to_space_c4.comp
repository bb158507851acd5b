#version 450
#extension GL_GOOGLE_include_directive : require
// TFLite DEPTH_TO_SPACE (NHWC, block b) on channel quads, for output channel
// counts that are whole quads: output texel (q, j, i) is input texel
// (((j % b) * b + i % b) * Co + q, j / b, i / b) (Co: output quads).
layout(local_size_x = 64) in;
layout(binding = 0) uniform samplerBuffer x4;
layout(std430, binding = 1) writeonly buffer Out { vec4 y4[]; };
#include "layout_params.glsl"
#include "quotient.glsl"

void main() {
  const uint id = linear_id();
  if (id >= p.Co * p.images * p.Ho * p.Wo) return;
  const uint row = quotient(id, p.Wo), plane = quotient(row, p.Ho);
  const uint q = quotient(plane, p.images), n = plane - q * p.images;  // plane q*N + n of [Co/4][N][H][W]
  const uint i = id - row * p.Wo, j = row - plane * p.Ho, b = p.block;
  const uint jb = quotient(j, b), ib = quotient(i, b);
  const uint cin = ((j - jb * b) * b + (i - ib * b)) * p.Co + q;
  y4[id] = texelFetch(x4, int(((cin * p.images + n) * p.H + jb) * p.W + ib));
}
