#version 450
#extension GL_GOOGLE_include_directive : require
// Plain [C][columns] -> channel quads C4 = [ceil(C/4)][columns][4], the
// channels past C zero (an RGB image becomes RGB0).
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { vec4 y4[]; };
layout(push_constant) uniform Params { uint C, columns; } p;

void main() {
  const uint id = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  const uint quads = (p.C + 3u) / 4u;
  if (id >= quads * p.columns) return;
  const uint c4 = id / p.columns, column = id % p.columns;
  vec4 v = vec4(0.0);
  for (uint k = 0u; k < 4u; ++k)
    if (4u * c4 + k < p.C) v[k] = x[(4u * c4 + k) * p.columns + column];
  y4[id] = v;
}
