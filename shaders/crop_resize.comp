#version 450
// Every crop of a frame in one dispatch: for crop i and output pixel (x, y),
// the bilinear sample of its canvas as cv::resize INTER_LINEAR computes it for
// 8-bit images (half-pixel mapping, borders clamped, 11-bit fixed-point
// weights, its vectorised rounding), then normalised:
// out[c][i][y][x] = (v[perm[c]] / 255 - mean[c]) / std[c].
// The canvas is a window of the frame whose pixels outside `valid` are zero.
// Frame: H x W x 3 bytes (BGR), packed four to a word.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Frame { uint bytes[]; };
struct Crop {
  int canvas_x, canvas_y, canvas_w, canvas_h;  // canvas window in frame pixels
  int valid_x0, valid_y0, valid_x1, valid_y1;  // frame pixels that are not zero, [x0, x1) x [y0, y1)
  uint flip, swap_rb, pad0, pad1;               // mirror horizontally; BGR -> RGB
  vec4 mean, inv_std;
};
layout(std430, binding = 1) readonly buffer Crops { Crop crops[]; };
layout(std430, binding = 2) writeonly buffer Out { float result[]; };  // [3][N][S][S]
layout(push_constant) uniform Params { uint width, height, count, size; } p;

int channel(int x, int y, uint c, Crop k) {
  if (x < k.valid_x0 || x >= k.valid_x1 || y < k.valid_y0 || y >= k.valid_y1) return 0;
  const uint index = (uint(y) * p.width + uint(x)) * 3u + c;
  return int((bytes[index >> 2] >> ((index & 3u) * 8u)) & 255u);
}

void main() {
  const uint id = gl_GlobalInvocationID.x;
  const uint plane = p.size * p.size;
  if (id >= p.count * plane) return;
  const uint i = id / plane, ox = id % p.size, oy = (id / p.size) % p.size;
  const Crop k = crops[i];
  const uint x_out = k.flip != 0u ? p.size - 1u - ox : ox;
  // Source position in canvas pixels, clamped at the canvas border as cv::resize does.
  const float sx = (float(x_out) + 0.5) * float(k.canvas_w) / float(p.size) - 0.5;
  const float sy = (float(oy) + 0.5) * float(k.canvas_h) / float(p.size) - 0.5;
  int x0 = int(floor(sx)), y0 = int(floor(sy));
  float fx = sx - float(x0), fy = sy - float(y0);
  if (x0 < 0) { x0 = 0; fx = 0.0; }
  if (y0 < 0) { y0 = 0; fy = 0.0; }
  if (x0 >= k.canvas_w - 1) { x0 = k.canvas_w - 1; fx = 0.0; }
  if (y0 >= k.canvas_h - 1) { y0 = k.canvas_h - 1; fy = 0.0; }
  const int x1 = min(x0 + 1, k.canvas_w - 1), y1 = min(y0 + 1, k.canvas_h - 1);
  const int cx0 = int(round((1.0 - fx) * 2048.0)), cx1 = 2048 - cx0;
  const int cy0 = int(round((1.0 - fy) * 2048.0)), cy1 = 2048 - cy0;
  for (uint c = 0u; c < 3u; ++c) {
    const uint src = k.swap_rb != 0u ? 2u - c : c;
    const int top = channel(k.canvas_x + x0, k.canvas_y + y0, src, k) * cx0 + channel(k.canvas_x + x1, k.canvas_y + y0, src, k) * cx1;
    const int bottom = channel(k.canvas_x + x0, k.canvas_y + y1, src, k) * cx0 + channel(k.canvas_x + x1, k.canvas_y + y1, src, k) * cx1;
    const int v = clamp(((((top >> 4) * cy0) >> 16) + (((bottom >> 4) * cy1) >> 16) + 2) >> 2, 0, 255);  // the uint8 crop
    result[((c * p.count + i) * p.size + oy) * p.size + ox] = (float(v) / 255.0 - k.mean[c]) * k.inv_std[c];
  }
}
