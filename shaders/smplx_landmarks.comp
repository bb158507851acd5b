#version 450
// The joint rows of SMPL-X, one invocation per (row, body): 55 posed skeleton
// joints, 21 mesh vertices, 51 static face landmarks and (optionally) the 17
// contour landmarks of the row chosen per body — landmarks are barycentric
// combinations of posed triangle corners. Vertices are already translated.
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Vertices { float verts[]; };      // B x V x 3
layout(std430, binding = 1) readonly buffer Posed { float posed[]; };         // B x 55 x 3
layout(std430, binding = 2) readonly buffer Transl { float transl[]; };       // B x 3
layout(std430, binding = 3) readonly buffer Faces { uint faces[]; };          // F x 3
layout(std430, binding = 4) readonly buffer ExtraVerts { uint extra[]; };     // 21
layout(std430, binding = 5) readonly buffer LmkFaces { uint lmk_faces[]; };   // 51, then 79 x 17 contour
layout(std430, binding = 6) readonly buffer LmkBary { float lmk_bary[]; };    // same rows x 3
layout(std430, binding = 7) readonly buffer Contour { int contour_row[]; };   // B
layout(std430, binding = 8) writeonly buffer Joints { float joints[]; };      // B x rows x 3
layout(push_constant) uniform Params { uint batch, num_vertices, rows; } p;

vec3 vertex(uint b, uint v) {
  const uint o = (b * p.num_vertices + v) * 3u;
  return vec3(verts[o], verts[o + 1u], verts[o + 2u]);
}

void main() {
  const uint id = gl_GlobalInvocationID.x;
  if (id >= p.batch * p.rows) return;
  const uint r = id % p.rows, b = id / p.rows;
  vec3 x;
  if (r < 55u) {
    const uint o = (b * 55u + r) * 3u;
    x = vec3(posed[o], posed[o + 1u], posed[o + 2u]) + vec3(transl[b * 3u], transl[b * 3u + 1u], transl[b * 3u + 2u]);
  } else if (r < 76u) {
    x = vertex(b, extra[r - 55u]);
  } else {
    // Static landmark l, or contour landmark of the body's table row.
    uint l = r - 76u;
    if (l >= 51u) l = 51u + uint(contour_row[b]) * 17u + (l - 51u);
    const uint f = lmk_faces[l];
    x = vec3(0.0);
    for (uint k = 0u; k < 3u; ++k) x += lmk_bary[l * 3u + k] * vertex(b, faces[f * 3u + k]);
  }
  for (uint c = 0u; c < 3u; ++c) joints[id * 3u + c] = x[c];
}
