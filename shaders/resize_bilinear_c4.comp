#version 450
#extension GL_GOOGLE_include_directive : require
// TFLite RESIZE_BILINEAR on channel quads: resize_bilinear.comp's sampling
// (same source positions, clamping and weights) four channels at a time,
// four texel fetches per output texel. C counts quads. An epilogue may add a
// residual (laid out as the output) and apply an activation: a 1x1
// convolution after a resize runs before it instead, on the smaller image
// (both are linear and the sampling weights sum to 1, so the bias commutes
// too), and its epilogue comes here.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint ACTIVATION = 0;  // activation.glsl's codes, PReLU aside
layout(constant_id = 1) const bool RESIDUAL = false;
layout(binding = 0) uniform samplerBuffer x4;
layout(std430, binding = 1) writeonly buffer Out { vec4 y4[]; };
layout(binding = 2) uniform samplerBuffer r4;  // residual (RESIDUAL)
#include "layout_params.glsl"
#include "quotient.glsl"
#include "activation.glsl"

void source(uint j, float scale, uint size, out uint lo, out uint hi, out float t) {
  const float s = p.half_pixel == 1u ? (float(j) + 0.5) * scale - 0.5 : float(j) * scale;
  const float f = floor(s);
  lo = uint(max(int(f), 0));
  hi = uint(min(int(ceil(s)), int(size) - 1));
  t = s - float(lo);
}

void main() {
  const uint id = linear_id();
  if (id >= p.C * p.Ho * p.Wo) return;
  const uint row = quotient(id, p.Wo), q = quotient(row, p.Ho);
  const uint i = id - row * p.Wo, j = row - q * p.Ho;
  uint y0, y1, x0, x1;
  float ty, tx;
  source(j, p.scale_y, p.H, y0, y1, ty);
  source(i, p.scale_x, p.W, x0, x1, tx);
  const uint plane = q * p.H;
  const vec4 top = texelFetch(x4, int((plane + y0) * p.W + x0)) * (1.0 - tx) + texelFetch(x4, int((plane + y0) * p.W + x1)) * tx;
  const vec4 bottom = texelFetch(x4, int((plane + y1) * p.W + x0)) * (1.0 - tx) + texelFetch(x4, int((plane + y1) * p.W + x1)) * tx;
  vec4 v = top * (1.0 - ty) + bottom * ty;
  if (RESIDUAL) v += texelFetch(r4, int(id));
  y4[id] = activate4(v, ACTIVATION, vec4(0.0));
}
