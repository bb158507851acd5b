#version 450
#extension GL_GOOGLE_include_directive : require
// Element-wise out[i] = act(a[i] OP b[i]); OP: 0 copy of a, 1 add, 2 multiply.
// The grid may be two-dimensional for tensors larger than one grid row.
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer InA { float a[]; };
layout(std430, binding = 1) readonly buffer InB { float b[]; };
layout(std430, binding = 2) writeonly buffer Out { float result[]; };
layout(push_constant) uniform Params { uint n, op, activation; } p;

#include "activation.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (i >= p.n) return;
  float v = a[i];
  if (p.op == 1u) v += b[i];
  else if (p.op == 2u) v *= b[i];
  result[i] = activate(v, p.activation);
}
