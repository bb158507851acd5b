#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// y[m][n] = act(sum_k W[m][k] x[k][n] + b[m]) for a few columns (N <= 8): a
// fully connected layer at a small batch. A GEMM tile of 32 columns would
// compute 31 of them for nothing; here the lanes run over output rows
// instead. Per chunk of S values of k, lane l fetches x[k0 + l][n] (one float
// per column) and shares it by subgroup shuffles, and fetches its rows'
// weights for the chunk as S/4 RGBA texels (W packed in quads of k, K padded
// with zeros to Kq quads): the weights, read once, are what costs.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint R = 2;  // rows per lane: m0 + r*S + lane
layout(constant_id = 2) const uint N = 1;  // columns of this dispatch

layout(binding = 0) uniform samplerBuffer w4;    // texel m*Kq + q = W[m][4q .. 4q+3]
layout(binding = 1) uniform samplerBuffer x;     // x[k][n0 + n] at k*ldx + n0 + n
layout(binding = 2) uniform samplerBuffer bias;  // b[m]
layout(std430, binding = 3) writeonly buffer Y { float y[]; };  // y[m][n0 + n] at m*ldy + n0 + n
layout(push_constant) uniform Params { uint M, K, Kq, ldx, ldy, n0, activation; } p;

#include "activation.glsl"

void main() {
  const uint S = gl_WorkGroupSize.x;
  const uint lane = gl_LocalInvocationID.x;
  const uint m0 = gl_WorkGroupID.x * S * R;
  int row[R];  // first texel of the lane's rows (clamped at the end; their results are dropped)
  for (uint r = 0; r < R; ++r) row[r] = int(min(m0 + r * S + lane, p.M - 1u) * p.Kq);
  float acc[R][N];
  for (uint r = 0; r < R; ++r)
    for (uint n = 0; n < N; ++n) acc[r][n] = 0.0;

  for (uint k0 = 0u; k0 < p.K; k0 += S) {
    float xk[N];  // x[k0 + lane][n], 0 past K
    for (uint n = 0; n < N; ++n)
      xk[n] = k0 + lane < p.K ? texelFetch(x, int((k0 + lane) * p.ldx + p.n0 + n)).x : 0.0;
    for (uint c = 0; c < S / 4u; ++c) {
      // Quads past Kq only meet k >= K, where x is 0.
      const int q = int(min(k0 / 4u + c, p.Kq - 1u));
      vec4 wq[R];
      for (uint r = 0; r < R; ++r) wq[r] = texelFetch(w4, row[r] + q);
      for (uint kk = 0; kk < 4u; ++kk)
        for (uint n = 0; n < N; ++n) {
          const float xb = subgroupShuffle(xk[n], 4u * c + kk);  // x[k0 + 4c + kk][n]
          for (uint r = 0; r < R; ++r) acc[r][n] = fma(wq[r][kk], xb, acc[r][n]);
        }
    }
  }

  for (uint r = 0; r < R; ++r) {
    const uint m = m0 + r * S + lane;
    if (m >= p.M) continue;
    const float b = texelFetch(bias, int(m)).x;
    for (uint n = 0; n < N; ++n) y[m * p.ldy + p.n0 + n] = activate(acc[r][n] + b, p.activation);
  }
}
