#version 450
// Channel quads C4 = [ceil(C/4)][columns][4] -> plain [C][columns] (the
// padding channels of a last partial quad are dropped).
layout(local_size_x = 64) in;
layout(binding = 0) uniform samplerBuffer x4;
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
layout(push_constant) uniform Params { uint C, columns; } p;

void main() {
  const uint id = gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x + gl_GlobalInvocationID.x;
  if (id >= ((p.C + 3u) / 4u) * p.columns) return;
  const uint c4 = id / p.columns, column = id % p.columns;
  const vec4 v = texelFetch(x4, int(id));
  for (uint k = 0u; k < 4u; ++k)
    if (4u * c4 + k < p.C) y[(4u * c4 + k) * p.columns + column] = v[k];
}
