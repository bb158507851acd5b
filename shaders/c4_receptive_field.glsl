// Where the output pixels of a C4 convolution read their receptive fields,
// shared by conv_c4.comp and conv_c4_channel_lanes.comp. The including shader
// declares the push constants both have (p.H, p.W, p.Ho, p.Wo, strides,
// padding, dilation) and defines LANE_PIXELS, the pixels a lane fetches.
#include "quotient.glsl"

// Output column `column`'s receptive-field corner and the first texel of its image.
void pixel_origin(uint column, out int x_origin, out int y_origin, out int image_base) {
  const uint row = quotient(column, p.Wo), n = quotient(row, p.Ho);
  const uint ox = column - row * p.Wo, oy = row - n * p.Ho;
  x_origin = int(ox * p.sw) - p.pw;
  y_origin = int(oy * p.sh) - p.ph;
  image_base = int(n * p.H * p.W);
}

// Tap (ky, kx)'s input texel for each pixel the lane fetches, and 0 in the padding.
void tap_texels(uint ky, uint kx, int x_origin[LANE_PIXELS], int y_origin[LANE_PIXELS], int image_base[LANE_PIXELS],
                out int texel[LANE_PIXELS], out float inside[LANE_PIXELS]) {
  for (uint j = 0; j < LANE_PIXELS; ++j) {
    const int iy = y_origin[j] + int(ky * p.dh), ix = x_origin[j] + int(kx * p.dw);
    const bool ok = iy >= 0 && iy < int(p.H) && ix >= 0 && ix < int(p.W);
    texel[j] = ok ? image_base[j] + iy * int(p.W) + ix : 0;
    inside[j] = ok ? 1.0 : 0.0;
  }
}
