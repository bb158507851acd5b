#version 450
// MediaPipe's TransformTensorBilinear (version 2) on [C][H][W]: output pixel
// (x, y) of channel c samples the input at M (x + 1/2, y + 1/2) - 1/2 (pixel
// centres map to pixel centres), bilinearly; a position outside
// [0, W-1] x [0, H-1] gives 0, and a neighbour outside the input counts as 0.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) readonly buffer Matrix { float m[16]; };
layout(std430, binding = 2) writeonly buffer Out { float y[]; };
layout(push_constant) uniform Params {
  uint C, H, W, Ho, Wo;
} p;

float at(uint c, int row, int col) {
  if (row < 0 || col < 0 || row >= int(p.H) || col >= int(p.W)) return 0.0;
  return x[(c * p.H + uint(row)) * p.W + uint(col)];
}

void main() {
  const uint id = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (id >= p.C * p.Ho * p.Wo) return;
  const uint i = id % p.Wo, j = (id / p.Wo) % p.Ho, c = id / (p.Wo * p.Ho);
  const vec2 o = vec2(float(i) + 0.5, float(j) + 0.5);
  const vec2 s = vec2(m[0] * o.x + m[1] * o.y + m[3], m[4] * o.x + m[5] * o.y + m[7]) - 0.5;
  float value = 0.0;
  if (s.x >= 0.0 && s.x <= float(p.W - 1u) && s.y >= 0.0 && s.y <= float(p.H - 1u)) {
    const vec2 f = floor(s), t = s - f;
    const int x0 = int(f.x), y0 = int(f.y);
    const float top = mix(at(c, y0, x0), at(c, y0, x0 + 1), t.x);
    const float bottom = mix(at(c, y0 + 1, x0), at(c, y0 + 1, x0 + 1), t.x);
    value = mix(top, bottom, t.y);
  }
  y[id] = value;
}
