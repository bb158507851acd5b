#version 450
#extension GL_GOOGLE_include_directive : require
// Channel quads C4 = [ceil(C/4)][H*W][4] -> row-major [H*W][C] (TFLite's
// NHWC order, what RESHAPE and the graph's outputs read): one texel fetch and
// up to four stores per invocation (the padding channels are dropped).
layout(local_size_x = 64) in;
layout(binding = 0) uniform samplerBuffer x4;
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
layout(push_constant) uniform Params { uint C, columns; } p;
#include "quotient.glsl"

void main() {
  const uint id = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (id >= ((p.C + 3u) / 4u) * p.columns) return;
  const uint q = quotient(id, p.columns), column = id - q * p.columns;
  const vec4 v = texelFetch(x4, int(id));
  for (uint k = 0u; k < 4u; ++k)
    if (4u * q + k < p.C) y[column * p.C + 4u * q + k] = v[k];
}
