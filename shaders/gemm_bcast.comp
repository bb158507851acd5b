#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
// GEMM shaped for CPU Vulkan (lavapipe). There every GLSL scalar is one SIMD
// register across the S lanes of a subgroup, and a buffer load is a loop over
// the lanes — loads cost far more than FMAs. So each value of A and B is
// loaded by one lane only and shared by subgroup shuffles (a register move):
// the workgroup is one subgroup of S lanes computing an (S*R) x (S*TN) tile.
// Per k step a lane loads R values of A and TN of B, and does R*S*TN FMAs.
// S is the device's subgroup size (passed in, never assumed).
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint R = 4;
layout(constant_id = 2) const uint TN = 4;
layout(constant_id = 3) const bool PRELU = false;  // gemm_params.glsl

#include "gemm_params.glsl"

void main() {
  const uint S = gl_WorkGroupSize.x;
  const uint lane = gl_LocalInvocationID.x;
  const uint n0 = gl_WorkGroupID.x * S * TN + lane;
  const uint m0 = gl_WorkGroupID.y * S * R;

  // Lane l loads rows m0 + r*S + l of A and columns n0 + j*S of B (clamped at
  // the edges so the inner loop has no branches; clamped results are dropped).
  uint arow[R];
  uint col[TN];  // index of B[0][column]
  for (uint r = 0; r < R; ++r) arow[r] = min(m0 + r * S + lane, p.M - 1u) * p.lda;
  for (uint j = 0; j < TN; ++j) col[j] = b_index(0u, min(n0 + j * S, p.N - 1u));
  const uint b_step = b_row_step();
  float acc[R * S][TN];  // acc[i][j] is C[m0 + i][n0 + j*S]
  for (uint i = 0; i < R * S; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;

  for (uint k = 0; k < p.K; ++k) {
    float bk[TN], ak[R];
    for (uint j = 0; j < TN; ++j) bk[j] = b[k * b_step + col[j]];
    for (uint r = 0; r < R; ++r) ak[r] = a[arow[r] + k];
    for (uint r = 0; r < R; ++r)
      for (uint i = 0; i < S; ++i) {
        const float a_row = subgroupShuffle(ak[r], i);  // A[m0 + r*S + i][k]
        for (uint j = 0; j < TN; ++j) acc[r * S + i][j] = fma(a_row, bk[j], acc[r * S + i][j]);
      }
  }

  for (uint i = 0; i < R * S; ++i) {
    const uint m = m0 + i;
    if (m >= p.M) break;
    for (uint j = 0; j < TN; ++j) {
      const uint n = n0 + j * S;
      if (n < p.N) store_c(m, n, acc[i][j]);
    }
  }
}
