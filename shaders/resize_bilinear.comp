#version 450
#extension GL_GOOGLE_include_directive : require
// TFLite RESIZE_BILINEAR on [C][H][W]. The source position of output pixel j
// is (j + 0.5) * scale - 0.5 with half-pixel centres, j * scale otherwise;
// its lower neighbour is clamped at 0 and the upper one at the last pixel,
// with the weights taken from the unclamped position, as TFLite computes it.
// An epilogue may add a residual (laid out as the output) and apply an
// activation (a 1x1 convolution after the resize, run before it instead:
// resize_bilinear_c4.comp).
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint ACTIVATION = 0;  // activation.glsl's codes, PReLU aside
layout(constant_id = 1) const bool RESIDUAL = false;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
layout(std430, binding = 2) readonly buffer Residual { float r[]; };
#include "layout_params.glsl"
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
  const uint i = id % p.Wo, j = (id / p.Wo) % p.Ho, c = id / (p.Wo * p.Ho);
  uint y0, y1, x0, x1;
  float ty, tx;
  source(j, p.scale_y, p.H, y0, y1, ty);
  source(i, p.scale_x, p.W, x0, x1, tx);
  const uint plane = c * p.H;
  const float top = x[(plane + y0) * p.W + x0] * (1.0 - tx) + x[(plane + y0) * p.W + x1] * tx;
  const float bottom = x[(plane + y1) * p.W + x0] * (1.0 - tx) + x[(plane + y1) * p.W + x1] * tx;
  float v = top * (1.0 - ty) + bottom * ty;
  if (RESIDUAL) v += r[id];
  y[id] = activate(v, ACTIVATION);
}
