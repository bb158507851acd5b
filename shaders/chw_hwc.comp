#version 450
#extension GL_GOOGLE_include_directive : require
// Between the engine's [C][H][W] and TFLite's row-major [H][W][C], for
// RESHAPE and FULLY_CONNECTED, whose meaning depends on the NHWC order.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
#include "layout_params.glsl"

void main() {
  const uint id = linear_id();
  if (id >= p.C * p.H * p.W) return;
  if (p.to_hwc == 1u) {  // id walks the output [H][W][C]
    const uint c = id % p.C, pixel = id / p.C;
    y[id] = x[c * p.H * p.W + pixel];
  } else {  // id walks the output [C][H][W]
    const uint pixel = id % (p.H * p.W), c = id / (p.H * p.W);
    y[id] = x[pixel * p.C + c];
  }
}
