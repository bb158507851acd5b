#version 450
#extension GL_GOOGLE_include_directive : require
// Direct convolution, one invocation per output value, for grouped and
// depthwise convolutions (and as a simple path for any shape):
// y[o][n][oy][ox] = act(b[o] + sum_{c,ky,kx} w[o][c][ky][kx] x[g*C + c][n][iy][ix]),
// g = the group of output channel o, C = input channels per group.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) readonly buffer Weights { float w[]; };  // [Cout][C][kh][kw]
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };
layout(std430, binding = 3) writeonly buffer Out { float y[]; };
#include "conv_params.glsl"
#include "activation.glsl"

void main() {
  const uint id = linear_id();
  const uint plane = p.N * p.Ho * p.Wo;
  if (id >= p.Cout * plane) return;
  const uint o = id / plane, rest = id % plane;
  const uint ox = rest % p.Wo, oy = (rest / p.Wo) % p.Ho, n = rest / (p.Wo * p.Ho);
  const uint oc = o;
  const uint c_base = (oc / (p.Cout / p.groups)) * p.C;
  float sum = bias[oc];
  for (uint c = 0; c < p.C; ++c)
    for (uint ky = 0; ky < p.kh; ++ky) {
      const int iy = int(oy * p.sh + ky * p.dh) - p.ph;
      if (iy < 0 || iy >= int(p.H)) continue;
      for (uint kx = 0; kx < p.kw; ++kx) {
        const int ix = int(ox * p.sw + kx * p.dw) - p.pw;
        if (ix < 0 || ix >= int(p.W)) continue;
        sum += w[((oc * p.C + c) * p.kh + ky) * p.kw + kx] * x[(((c_base + c) * p.N + n) * p.H + uint(iy)) * p.W + uint(ix)];
      }
    }
  y[((oc * p.N + n) * p.Ho + oy) * p.Wo + ox] = activate(sum, p.activation);
}
