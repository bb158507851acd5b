// Push constants of the layout kernels (pad, depth_to_space, resize_bilinear,
// chw_hwc, copy_block). Activations are [C][N][H][W] (channel-major, the
// images of a batch inside a channel); the kernels that treat every plane
// alike (pad, resize) are given c*n planes of one image by the host.
layout(push_constant) uniform Params {
  uint C, H, W;        // input
  uint Co, Ho, Wo;     // output
  int c0, y0, x0;      // pad: where the input starts inside the output
  uint block;          // depth_to_space: block size
  float scale_y, scale_x;  // resize: input pixels per output pixel
  uint half_pixel;     // resize: 1 = half-pixel centres, 0 = corner-aligned sampling
  uint outer, axis_in, axis_out, axis_offset, inner;  // copy_block
  uint to_hwc;         // chw_hwc: 1 = CHW -> HWC, 0 = HWC -> CHW
  uint images;         // depth_to_space: N, the images of the batch
} p;

uint linear_id() { return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x; }
