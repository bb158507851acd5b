#version 450
#extension GL_GOOGLE_include_directive : require
// Element-wise on channel quads, a texel at a time: out = act(a OP b) with
// OP 0 copy of a, 1 add, 2 multiply; the activation a constant of the
// pipeline (4: PReLU with slopes4, a texel of slopes per channel quad, the
// quad of texel i being i / plane).
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint OP = 1;
layout(constant_id = 1) const uint ACTIVATION = 0;
layout(binding = 0) uniform samplerBuffer a4;
layout(binding = 1) uniform samplerBuffer b4;
layout(std430, binding = 2) writeonly buffer Out { vec4 y4[]; };
layout(binding = 3) uniform samplerBuffer slopes4;
layout(push_constant) uniform Params { uint texels, plane; } p;
#include "activation.glsl"
#include "quotient.glsl"

void main() {
  const uint i = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (i >= p.texels) return;
  vec4 v = texelFetch(a4, int(i));
  if (OP == 1u) v += texelFetch(b4, int(i));
  if (OP == 2u) v *= texelFetch(b4, int(i));
  const vec4 slope = ACTIVATION == 4u ? texelFetch(slopes4, int(quotient(i, p.plane))) : vec4(0.0);
  y4[i] = activate4(v, ACTIVATION, slope);
}
