#version 450
#extension GL_GOOGLE_include_directive : require
// GEMM shaped for CPU Vulkan (lavapipe): no shared memory, no barriers.
// A workgroup is WG invocations that the driver runs as SIMD lanes. All lanes
// share the same TM rows of A, so those loads are uniform (one scalar load,
// broadcast); lane l owns columns n0 + l + WG*j (j < TN), so each B load of a
// lane group reads WG consecutive floats. Each k step costs TN vector loads,
// TM broadcasts and TM*TN vector FMAs; TM*TN accumulators must fit the
// vector registers (16 on AVX2) or they spill.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint TM = 4;
layout(constant_id = 2) const uint TN = 2;
layout(constant_id = 3) const bool PRELU = false;  // gemm_params.glsl

#include "gemm_params.glsl"

void main() {
  const uint WG = gl_WorkGroupSize.x;
  const uint lane = gl_LocalInvocationID.x;
  const uint n0 = gl_WorkGroupID.x * WG * TN + lane;
  const uint m0 = gl_WorkGroupID.y * TM;

  uint col[TN];
  float acc[TM][TN];
  // Out-of-range rows and columns are clamped for loading (so the inner loop
  // has no branches) and skipped when storing.
  for (uint j = 0; j < TN; ++j) col[j] = b_index(0u, min(n0 + j * WG, p.N - 1u));
  const uint b_step = b_row_step();
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;

  for (uint k = 0; k < p.K; ++k) {
    float bk[TN];
    const uint brow = k * b_step;
    for (uint j = 0; j < TN; ++j) bk[j] = b[brow + col[j]];
    for (uint i = 0; i < TM; ++i) {
      // The same address in every lane (the row comes from the workgroup id).
      const float aik = a[min(m0 + i, p.M - 1u) * p.lda + k];
      for (uint j = 0; j < TN; ++j) acc[i][j] = fma(aik, bk[j], acc[i][j]);
    }
  }

  for (uint i = 0; i < TM; ++i) {
    const uint m = m0 + i;
    if (m >= p.M) break;
    for (uint j = 0; j < TN; ++j) {
      const uint n = n0 + j * WG;
      if (n < p.N) store_c(m, n, acc[i][j]);
    }
  }
}
