#version 450
// One Adam step (Kingma & Ba) on a parameter tensor, in place:
//   m = b1 m + (1 - b1) g,  v = b2 v + (1 - b2) g^2,
//   w -= lr_t m / (sqrt(v) + eps_t),
// with the bias corrections folded into lr_t = lr sqrt(1 - b2^t) / (1 - b1^t)
// and eps_t = eps sqrt(1 - b2^t), which the host writes into `schedule` before
// each step (so that one recorded sequence serves every step).
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) buffer Weights { float w[]; };
layout(std430, binding = 1) readonly buffer Grad { float g[]; };
layout(std430, binding = 2) buffer FirstMoment { float m[]; };
layout(std430, binding = 3) buffer SecondMoment { float v[]; };
layout(std430, binding = 4) readonly buffer Schedule { float lr_t, eps_t; } schedule;
layout(push_constant) uniform Params { uint n; float b1, b2; } p;

void main() {
  const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (i >= p.n) return;
  const float gi = g[i];
  const float mi = p.b1 * m[i] + (1.0 - p.b1) * gi;
  const float vi = p.b2 * v[i] + (1.0 - p.b2) * gi * gi;
  m[i] = mi;
  v[i] = vi;
  w[i] -= schedule.lr_t * mi / (sqrt(vi) + schedule.eps_t);
}
