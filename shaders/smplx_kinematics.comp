#version 450
// One invocation per body: axis-angle -> rotation matrices (Rodrigues, with
// the reference's |r + 1e-8| angle), pose-corrective features (R - I of
// joints 1..54), world transforms along the kinematic tree, the posed joints,
// the transforms relative to the rest pose for skinning, and the row of the
// face-contour tables chosen by the neck's world rotation.
layout(local_size_x = 1) in;
layout(std430, binding = 0) readonly buffer Poses { float pose[]; };          // B x (55*3)
layout(std430, binding = 1) readonly buffer RestJoints { float rest[]; };     // B x 55 x 3
layout(std430, binding = 2) readonly buffer Parents { int parent[]; };        // 55
layout(std430, binding = 3) writeonly buffer Features { float features[]; };  // 486 x B
layout(std430, binding = 4) buffer Transforms { float xf[]; };                // B x 55 x 12, [R | t] row-major
layout(std430, binding = 5) writeonly buffer Posed { float posed[]; };        // B x 55 x 3
layout(std430, binding = 6) writeonly buffer Contour { int contour_row[]; };  // B
layout(push_constant) uniform Params { uint batch; } p;

const uint J = 55u;

mat3 rodrigues(vec3 r) {
  const float angle = length(r + vec3(1e-8));
  const vec3 k = r / angle;
  // GLSL matrices are column-major: columns of the skew matrix of k.
  const mat3 K = mat3(0.0, k.z, -k.y, -k.z, 0.0, k.x, k.y, -k.x, 0.0);
  return mat3(1.0) + sin(angle) * K + (1.0 - cos(angle)) * (K * K);
}

vec3 rest_joint(uint b, uint j) { return vec3(rest[(b * J + j) * 3u], rest[(b * J + j) * 3u + 1u], rest[(b * J + j) * 3u + 2u]); }

void store_transform(uint b, uint j, mat3 R, vec3 t) {
  const uint o = (b * J + j) * 12u;
  for (uint r = 0u; r < 3u; ++r) {
    for (uint c = 0u; c < 3u; ++c) xf[o + r * 4u + c] = R[c][r];
    xf[o + r * 4u + 3u] = t[r];
  }
}

mat3 load_rotation(uint b, uint j) {
  const uint o = (b * J + j) * 12u;
  mat3 R;
  for (uint r = 0u; r < 3u; ++r)
    for (uint c = 0u; c < 3u; ++c) R[c][r] = xf[o + r * 4u + c];
  return R;
}

vec3 load_translation(uint b, uint j) {
  const uint o = (b * J + j) * 12u;
  return vec3(xf[o + 3u], xf[o + 7u], xf[o + 11u]);
}

void main() {
  const uint b = gl_GlobalInvocationID.x;
  if (b >= p.batch) return;
  mat3 neck = mat3(1.0);
  for (uint j = 0u; j < J; ++j) {
    const uint o = (b * J + j) * 3u;
    const mat3 R = rodrigues(vec3(pose[o], pose[o + 1u], pose[o + 2u]));
    if (j > 0u) {
      const mat3 D = R - mat3(1.0);
      for (uint r = 0u; r < 3u; ++r)
        for (uint c = 0u; c < 3u; ++c) features[(9u * (j - 1u) + 3u * r + c) * p.batch + b] = D[c][r];
    }
    // World transform: parent's world times [R | J_j - J_parent].
    const int q = parent[j];
    const vec3 Jj = rest_joint(b, j);
    mat3 Rw = R;
    vec3 tw = Jj;
    if (q >= 0) {
      const mat3 Rp = load_rotation(b, uint(q));
      Rw = Rp * R;
      tw = Rp * (Jj - rest_joint(b, uint(q))) + load_translation(b, uint(q));
    }
    store_transform(b, j, Rw, tw);
    if (j == 0u || j == 3u || j == 6u || j == 9u || j == 12u) neck = neck * R;
  }
  // Posed joints, then make each transform relative to the rest pose: t - R J.
  for (uint j = 0u; j < J; ++j) {
    const mat3 Rw = load_rotation(b, j);
    const vec3 tw = load_translation(b, j);
    for (uint c = 0u; c < 3u; ++c) posed[(b * J + j) * 3u + c] = tw[c];
    store_transform(b, j, Rw, tw - Rw * rest_joint(b, j));
  }
  // Contour row from the neck's world rotation (rows in GLSL: neck[col][row]).
  float angle = degrees(atan(neck[0][2], sqrt(neck[0][0] * neck[0][0] + neck[0][1] * neck[0][1])));
  const int n = int(roundEven(min(angle, 39.0)));
  contour_row[b] = n >= 0 ? n : (n >= -39 ? 39 - n : 78);
}
