#version 450
// Linear blend skinning, one invocation per (vertex, body): the pose-corrected
// rest vertex (shaped + corrective, the latter stored for non-zero rows only) is moved by the weight-blended relative
// joint transforms (sparse weights in CSR form), then translated.
layout(local_size_x_id = 0) in;
// BODY_MAJOR = 1: a workgroup is one vertex for WG bodies (lanes = bodies: the
// vertex's weights are read at one address by all lanes); 0: lanes = vertices.
layout(constant_id = 1) const uint BODY_MAJOR = 0;
layout(std430, binding = 0) readonly buffer Shaped { float shaped[]; };          // (3V) x B
layout(std430, binding = 1) readonly buffer Corrective { float corrective[]; };  // rows x B
layout(std430, binding = 2) readonly buffer CorrectiveRow { uint corrective_row[]; };  // 3V; ~0u: none
layout(std430, binding = 3) readonly buffer RowPtr { uint row_ptr[]; };          // V + 1
layout(std430, binding = 4) readonly buffer Cols { uint cols[]; };
layout(std430, binding = 5) readonly buffer Vals { float vals[]; };
layout(std430, binding = 6) readonly buffer Transforms { vec4 xf[]; };           // B x 55 x 3 rows
layout(std430, binding = 7) readonly buffer Transl { float transl[]; };          // B x 3
layout(std430, binding = 8) writeonly buffer Vertices { float verts[]; };        // B x V x 3
layout(push_constant) uniform Params { uint batch, num_vertices; } p;

void main() {
  uint v, b;
  if (BODY_MAJOR == 1u) {
    v = gl_WorkGroupID.x;
    b = gl_WorkGroupID.y * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
    if (b >= p.batch) return;
  } else {
    const uint id = gl_GlobalInvocationID.x;
    if (id >= p.batch * p.num_vertices) return;
    v = id % p.num_vertices;
    b = id / p.num_vertices;
  }
  const uint id = b * p.num_vertices + v;
  vec3 x;
  for (uint c = 0u; c < 3u; ++c) {
    const uint row = corrective_row[v * 3u + c];
    x[c] = shaped[(v * 3u + c) * p.batch + b] + (row != ~0u ? corrective[row * p.batch + b] : 0.0);
  }
  vec4 rows[3] = vec4[3](vec4(0.0), vec4(0.0), vec4(0.0));
  for (uint e = row_ptr[v]; e < row_ptr[v + 1u]; ++e) {
    const uint o = (b * 55u + cols[e]) * 3u;
    const float w = vals[e];
    for (uint r = 0u; r < 3u; ++r) rows[r] += w * xf[o + r];
  }
  for (uint r = 0u; r < 3u; ++r) verts[id * 3u + r] = dot(rows[r], vec4(x, 1.0)) + transl[b * 3u + r];
}
