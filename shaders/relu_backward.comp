#version 450
// Back-propagation through a ReLU: grad_in[i] = grad_out[i] where the layer's
// output y[i] was positive, else 0 (y = relu(z) > 0 exactly where z > 0).
layout(local_size_x_id = 0) in;

layout(std430, binding = 0) readonly buffer GradOut { float grad_out[]; };
layout(std430, binding = 1) readonly buffer Output { float y[]; };
layout(std430, binding = 2) writeonly buffer GradIn { float grad_in[]; };
layout(push_constant) uniform Params { uint n; } p;

void main() {
  const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  if (i >= p.n) return;
  grad_in[i] = y[i] > 0.0 ? grad_out[i] : 0.0;
}
