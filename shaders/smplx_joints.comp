#version 450
// Rest joints of SMPL-X from the shaped mesh: J[b][j][c] = sum_v R[j][v] * shaped[v*3+c][b],
// with the sparse joint regressor R in CSR form (about 20 vertices per joint).
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer RowPtr { uint row_ptr[]; };
layout(std430, binding = 1) readonly buffer Cols { uint cols[]; };
layout(std430, binding = 2) readonly buffer Vals { float vals[]; };
layout(std430, binding = 3) readonly buffer Shaped { float shaped[]; };  // (3V) x B
layout(std430, binding = 4) writeonly buffer Joints { float joints[]; };  // B x J x 3
layout(push_constant) uniform Params { uint batch, num_joints; } p;

void main() {
  const uint id = gl_GlobalInvocationID.x;
  if (id >= p.batch * p.num_joints * 3u) return;
  const uint c = id % 3u, j = (id / 3u) % p.num_joints, b = id / (3u * p.num_joints);
  float sum = 0.0;
  for (uint e = row_ptr[j]; e < row_ptr[j + 1u]; ++e) sum += vals[e] * shaped[(cols[e] * 3u + c) * p.batch + b];
  joints[id] = sum;
}
