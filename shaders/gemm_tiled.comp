#version 450
#extension GL_GOOGLE_include_directive : require
// GEMM shaped for GPUs: a WX x WY workgroup computes a (WY*T) x (WX*T) tile of
// C, staging BK-deep slices of A and B in shared memory; each invocation keeps
// a T x T register tile. Many warps hide the latency of global loads.
layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const uint T = 4;
layout(constant_id = 3) const uint BK = 16;
layout(constant_id = 4) const bool PRELU = false;  // gemm_params.glsl

#include "gemm_params.glsl"

const uint WX = gl_WorkGroupSize.x;
const uint WY = gl_WorkGroupSize.y;
const uint BM = WY * T;
const uint BN = WX * T;
shared float tile_a[BK * BM];  // [k][m]
shared float tile_b[BK * BN];  // [k][n]

void main() {
  const uint tx = gl_LocalInvocationID.x, ty = gl_LocalInvocationID.y;
  const uint tid = ty * WX + tx;
  const uint threads = WX * WY;
  const uint m_base = gl_WorkGroupID.y * BM;
  const uint n_base = gl_WorkGroupID.x * BN;

  float acc[T][T];
  for (uint i = 0; i < T; ++i)
    for (uint j = 0; j < T; ++j) acc[i][j] = 0.0;

  for (uint k0 = 0; k0 < p.K; k0 += BK) {
    for (uint e = tid; e < BK * BM; e += threads) {
      const uint kk = e % BK, mm = e / BK;
      const uint m = m_base + mm, k = k0 + kk;
      tile_a[kk * BM + mm] = (m < p.M && k < p.K) ? a[m * p.lda + k] : 0.0;
    }
    for (uint e = tid; e < BK * BN; e += threads) {
      const uint nn = e % BN, kk = e / BN;
      const uint n = n_base + nn, k = k0 + kk;
      tile_b[kk * BN + nn] = (n < p.N && k < p.K) ? b[b_index(k, n)] : 0.0;
    }
    barrier();
    for (uint kk = 0; kk < BK; ++kk) {
      float av[T], bv[T];
      for (uint i = 0; i < T; ++i) av[i] = tile_a[kk * BM + ty + i * WY];
      for (uint j = 0; j < T; ++j) bv[j] = tile_b[kk * BN + tx + j * WX];
      for (uint i = 0; i < T; ++i)
        for (uint j = 0; j < T; ++j) acc[i][j] = fma(av[i], bv[j], acc[i][j]);
    }
    barrier();
  }

  for (uint i = 0; i < T; ++i) {
    const uint m = m_base + ty + i * WY;
    if (m >= p.M) break;
    for (uint j = 0; j < T; ++j) {
      const uint n = n_base + tx + j * WX;
      if (n < p.N) store_c(m, n, acc[i][j]);
    }
  }
}
