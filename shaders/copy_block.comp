#version 450
#extension GL_GOOGLE_include_directive : require
// Concatenation along one axis: the input, viewed as [outer][axis_in][inner],
// is copied into the output [outer][axis_out][inner] at axis_offset.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) buffer Out { float y[]; };
#include "layout_params.glsl"

void main() {
  const uint id = linear_id();
  const uint block = p.axis_in * p.inner;
  if (id >= p.outer * block) return;
  const uint o = id / block, rest = id % block;
  y[o * p.axis_out * p.inner + p.axis_offset * p.inner + rest] = x[id];
}
