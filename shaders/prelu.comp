#version 450
#extension GL_GOOGLE_include_directive : require
// PReLU on [C][H][W]: y = x >= 0 ? x : alpha * x, alpha per channel
// (PER_CHANNEL = 1, alpha[c]) or per element (alpha laid out like x).
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint PER_CHANNEL = 1;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) readonly buffer Alpha { float alpha[]; };
layout(std430, binding = 2) writeonly buffer Out { float y[]; };
layout(push_constant) uniform Params { uint n, plane; } p;

void main() {
  const uint id = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (id >= p.n) return;
  const float v = x[id];
  const float a = PER_CHANNEL == 1u ? alpha[id / p.plane] : alpha[id];
  y[id] = v >= 0.0 ? v : a * v;
}
