#version 450
// Max or average pooling on channel quads C4 = [C/4][N*H*W][4], four channels
// per invocation (one texel fetch per window tap). The output is C4 too, or
// plain [C][N*Ho*Wo] (plain_output = 1: a network's pooled features).
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint MODE = 0;  // 0 max, 1 average over the window, 2 average over its valid taps
layout(binding = 0) uniform samplerBuffer x4;
layout(std430, binding = 1) writeonly buffer Out4 { vec4 y4[]; };
layout(std430, binding = 2) writeonly buffer Out { float y[]; };
layout(push_constant) uniform Params {
  uint C4, N, H, W;
  uint kh, kw, sh, sw;
  int ph, pw;
  uint Ho, Wo, plain_output;
} p;

void main() {
  const uint id = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  const uint columns = p.N * p.Ho * p.Wo;
  if (id >= p.C4 * columns) return;
  const uint c4 = id / columns, column = id % columns;
  const uint ox = column % p.Wo, oy = (column / p.Wo) % p.Ho, n = column / (p.Wo * p.Ho);
  const int y0 = int(oy * p.sh) - p.ph, x0 = int(ox * p.sw) - p.pw;
  const int base = int((c4 * p.N + n) * p.H * p.W);
  vec4 result = MODE == 0u ? vec4(-3.402823466e38) : vec4(0.0);
  uint valid = 0u;
  for (uint ky = 0u; ky < p.kh; ++ky) {
    const int iy = y0 + int(ky);
    if (iy < 0 || iy >= int(p.H)) continue;
    for (uint kx = 0u; kx < p.kw; ++kx) {
      const int ix = x0 + int(kx);
      if (ix < 0 || ix >= int(p.W)) continue;
      const vec4 v = texelFetch(x4, base + iy * int(p.W) + ix);
      result = MODE == 0u ? max(result, v) : result + v;
      ++valid;
    }
  }
  if (MODE == 1u) result /= float(p.kh * p.kw);
  if (MODE == 2u) result /= float(max(valid, 1u));
  if (p.plain_output == 0u) {
    y4[id] = result;
  } else {
    for (uint k = 0u; k < 4u; ++k) y[(4u * c4 + k) * columns + column] = result[k];
  }
}
