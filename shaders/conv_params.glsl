// Shared push constants of the convolution and pooling kernels. Activations
// are stored channel-major with the batch inside: [C][N][H][W], so that a
// convolution is one GEMM (weights [Cout][Cin*kh*kw] times columns
// [Cin*kh*kw][N*Ho*Wo]) for the whole batch, and channel concatenation is a
// copy of contiguous rows.
layout(push_constant) uniform Params {
  uint C, N, H, W;           // input channels (of this group), batch, height, width
  uint kh, kw, sh, sw;       // kernel, stride
  int ph, pw;                // padding (top/left)
  uint dh, dw;               // dilation
  uint Ho, Wo;               // output size
  uint c0;                   // first input channel (groups)
  uint C_total;              // channels of the input tensor
  uint Cout, cout0;          // output channels of this group, first output channel
  uint activation;           // direct convolution: 0 none, 1 ReLU, 2 ReLU6
  uint groups;               // direct convolution: number of groups (C and Cout per group / total)
} p;

uint linear_id() { return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x; }
