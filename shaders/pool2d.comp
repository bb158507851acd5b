#version 450
#extension GL_GOOGLE_include_directive : require
// Max or average pooling over kh x kw windows, layout [C][N][H][W].
// MODE 0: max (padding ignored); 1: average counting the padding (PyTorch's
// count_include_pad=True); 2: average over the valid pixels only.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint MODE = 0;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
#include "conv_params.glsl"

void main() {
  const uint id = linear_id();
  const uint plane = p.N * p.Ho * p.Wo;
  if (id >= p.C * plane) return;
  const uint c = id / plane, rest = id % plane;
  const uint ox = rest % p.Wo, oy = (rest / p.Wo) % p.Ho, n = rest / (p.Wo * p.Ho);
  float acc = MODE == 0u ? -3.402823466e38 : 0.0;
  uint valid = 0u;
  for (uint ky = 0; ky < p.kh; ++ky) {
    const int iy = int(oy * p.sh + ky) - p.ph;
    if (iy < 0 || iy >= int(p.H)) continue;
    for (uint kx = 0; kx < p.kw; ++kx) {
      const int ix = int(ox * p.sw + kx) - p.pw;
      if (ix < 0 || ix >= int(p.W)) continue;
      const float v = x[((c * p.N + n) * p.H + uint(iy)) * p.W + uint(ix)];
      acc = MODE == 0u ? max(acc, v) : acc + v;
      ++valid;
    }
  }
  if (MODE == 1u) acc /= float(p.kh * p.kw);
  if (MODE == 2u) acc /= float(max(valid, 1u));
  y[id] = acc;
}
