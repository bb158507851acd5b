#version 450
// The gradient of the mean squared error L = sum_i (y_i - t_i)^2 / n_mean with
// respect to y: grad[i] = scale (y_i - t_i), scale = 2 / n_mean.
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer Prediction { float y[]; };
layout(std430, binding = 1) readonly buffer Target { float t[]; };
layout(std430, binding = 2) writeonly buffer Grad { float grad[]; };
layout(push_constant) uniform Params { uint n; float scale; } p;

void main() {
  const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (i >= p.n) return;
  grad[i] = p.scale * (y[i] - t[i]);
}
