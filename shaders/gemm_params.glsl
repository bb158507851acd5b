// Shared interface of the GEMM kernels:
//   C[M,N] = act(A[M,K] * B[K,N] + bias [+ R]), all row-major with leading dimensions.
// bias_mode: 0 none, 1 one value per row (bias[m]), 2 one value per column (bias[n]).
// b_panel: 0 = B row-major with leading dimension ldb; P > 0 = B packed in
// column panels of width P, panel-major: B[k][n] at (n/P)*P*K + k*P + n%P, so
// that a workgroup streams its columns of B from contiguous memory.
layout(std430, binding = 0) readonly buffer MatA { float a[]; };
layout(std430, binding = 1) readonly buffer MatB { float b[]; };
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };
layout(std430, binding = 3) writeonly buffer MatC { float c[]; };
// residual: 1 = add R[m][n] (leading dimension ldc) before the activation —
// a ResNet block's shortcut fused into its last convolution.
layout(std430, binding = 4) readonly buffer MatR { float r[]; };
// PReLU's slopes, one per row (an output channel of a convolution), read
// when the including shader's specialization constant PRELU is true (a
// constant: llvmpipe would pay for the load on every output otherwise).
layout(std430, binding = 5) readonly buffer Slopes { float slope[]; };
layout(push_constant) uniform Params {
  uint M, N, K, lda, ldb, ldc, bias_mode, activation, b_panel, residual;
} p;

#include "activation.glsl"

// Index of B[k][n] and the step from B[k][n] to B[k+1][n].
uint b_index(uint k, uint n) {
  if (p.b_panel == 0u) return k * p.ldb + n;
  return (n / p.b_panel) * p.b_panel * p.K + k * p.b_panel + n % p.b_panel;
}
uint b_row_step() { return p.b_panel == 0u ? p.ldb : p.b_panel; }

void store_c(uint m, uint n, float value) {
  if (p.bias_mode == 1u) value += bias[m];
  else if (p.bias_mode == 2u) value += bias[n];
  if (p.residual == 1u) value += r[m * p.ldc + n];
  c[m * p.ldc + n] = PRELU ? prelu(value, slope[m]) : activate(value, p.activation);
}
