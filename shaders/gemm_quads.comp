#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// GEMM for lavapipe with both operands fetched as RGBA texels:
// C[M,N] = act(A[M,K] B[K,N] + bias[m] [+ R]), row-major, every leading dimension a
// multiple of 4 and N too. On lavapipe a storage-buffer load is a loop over
// the lanes, and an RGBA32F texel fetch costs about one 1-float gather while
// bringing four floats (compute/README.md).
//
// The workgroup is one subgroup of S lanes computing RB rows by 4*S columns:
// lane l owns columns n0 + 4l .. 4l+3 (one texel of a row of B) and, per quad
// of k, fetches 4 values of A's row m0 + l % RB (one texel), shared with the
// other lanes by subgroup shuffles. Per 4 k: 1 + 4 fetches for 16*RB FMAs per lane.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint RB = 8;  // rows per workgroup, at most S
layout(constant_id = 2) const bool PRELU = false;  // PReLU with slope[m] (gemm_params.glsl says why a constant)
layout(constant_id = 3) const bool RESIDUAL = false;  // add R[m][n] (leading dimension ldc) before the activation

layout(binding = 0) uniform samplerBuffer a4;    // texel (m*lda + k)/4, k a multiple of 4
layout(binding = 1) uniform samplerBuffer b4;    // texel (k*ldb + n)/4, n a multiple of 4
layout(binding = 2) uniform samplerBuffer bias;  // bias[m] (bias_mode 1) or unused
layout(std430, binding = 3) writeonly buffer MatC { vec4 c4[]; };  // texel (m*ldc + n)/4
layout(binding = 4) uniform samplerBuffer slopes;  // PReLU's slope[m], or unused
layout(binding = 5) uniform samplerBuffer r4;      // residual, texel (m*ldc + n)/4, or unused
layout(push_constant) uniform Params { uint M, N, K, lda, ldb, ldc, bias_mode, activation; } p;

#include "activation.glsl"

vec4 acc[RB];  // acc[i] = C[m0 + i][n .. n+3] of this lane

void accumulate(vec4 aq, uint k, uint count, int b_texel) {
  const int b_step = int(p.ldb / 4u);
  for (uint kk = 0; kk < 4; ++kk) {
    if (kk >= count) break;
    const vec4 bq = texelFetch(b4, b_texel + int(k + kk) * b_step);  // B[k + kk][n .. n+3]
    for (uint i = 0; i < RB; ++i) acc[i] = fma(vec4(subgroupShuffle(aq[kk], i)), bq, acc[i]);
  }
}

void main() {
  const uint S = gl_WorkGroupSize.x;
  const uint lane = gl_LocalInvocationID.x;
  const uint m0 = gl_WorkGroupID.x * RB;
  const uint n = gl_WorkGroupID.y * 4u * S + 4u * lane;
  // Rows and columns past the end are clamped (their results are dropped).
  const int a_texel = int((min(m0 + lane % RB, p.M - 1u) * p.lda) / 4u);
  const int b_texel = int(min(n, p.N - 4u) / 4u);
  for (uint i = 0; i < RB; ++i) acc[i] = vec4(0.0);

  const uint full_quads = p.K / 4u;
  for (uint q = 0u; q < full_quads; ++q) accumulate(texelFetch(a4, a_texel + int(q)), 4u * q, 4u, b_texel);
  // The last quad of A reaches past K into the row's padding (lda >= K rounded up).
  if (p.K % 4u != 0u) accumulate(texelFetch(a4, a_texel + int(full_quads)), 4u * full_quads, p.K % 4u, b_texel);

  if (n >= p.N) return;
  for (uint i = 0; i < RB; ++i) {
    const uint m = m0 + i;
    if (m >= p.M) break;
    vec4 v = acc[i] + (p.bias_mode == 1u ? vec4(texelFetch(bias, int(m)).x) : vec4(0.0));
    if (RESIDUAL) v += texelFetch(r4, int((m * p.ldc + n) / 4u));
    if (PRELU) {
      const float s = texelFetch(slopes, int(m)).x;
      c4[(m * p.ldc + n) / 4u] = vec4(prelu(v.x, s), prelu(v.y, s), prelu(v.z, s), prelu(v.w, s));
    } else {
      c4[(m * p.ldc + n) / 4u] = vec4(activate(v.x, p.activation), activate(v.y, p.activation),
                                      activate(v.z, p.activation), activate(v.w, p.activation));
    }
  }
}
