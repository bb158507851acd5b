#version 450
// MediaPipe's TransformLandmarks (version 2): each landmark's (x, y) through
// the affine map M (row-major 4 x 4; rows 0 and 1 used), any further
// coordinate (z) copied.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };  // [N][stride]
layout(std430, binding = 1) readonly buffer Matrix { float m[16]; };
layout(std430, binding = 2) writeonly buffer Out { float y[]; };
layout(push_constant) uniform Params {
  uint count, stride;
} p;

void main() {
  const uint id = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (id >= p.count) return;
  const uint base = id * p.stride;
  const float u = x[base], v = x[base + 1u];
  y[base] = m[0] * u + m[1] * v + m[3];
  y[base + 1u] = m[4] * u + m[5] * v + m[7];
  for (uint k = 2u; k < p.stride; ++k) y[base + k] = x[base + k];
}
