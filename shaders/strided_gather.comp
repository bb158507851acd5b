#version 450
#extension GL_GOOGLE_include_directive : require
// y[id] = x[base + sum_a i_a * stride_a], where (i_0, i_1, i_2, i_3) is id
// decomposed over the output's physical dimensions (outermost first). With
// strides that may be negative this is TFLite's STRIDED_SLICE on any layout.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
layout(push_constant) uniform Params {
  uint size[4];
  int stride[4];
  int base;
  uint total;
} p;

void main() {
  const uint id = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (id >= p.total) return;
  uint rest = id;
  int offset = p.base;
  for (int a = 3; a >= 0; --a) {
    const uint i = rest % p.size[a];
    rest /= p.size[a];
    offset += int(i) * p.stride[a];
  }
  y[id] = x[uint(offset)];
}
