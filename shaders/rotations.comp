#version 450
// Rotation conversions of the regression heads, one invocation per (joint j,
// body n), on the [value][body] layout of the networks' outputs: input value
// k of item (j, n) at in[(j*IN + k)*N + n], output likewise with OUT values.
// MODE 0: 6-D (IN 6) -> matrix (OUT 9, row-major): a1 = (v0, v2, v4),
//         a2 = (v1, v3, v5), Gram-Schmidt, b3 = b1 x b2.
// MODE 1: matrix (9) -> axis-angle (3), the torchgeometry quaternion route.
// MODE 2: axis-angle (3) -> matrix (9), FrankMocap's Rodrigues.
layout(local_size_x = 64) in;
layout(constant_id = 0) const uint MODE = 0;
layout(std430, binding = 0) readonly buffer In { float src[]; };
layout(std430, binding = 1) writeonly buffer Out { float dst[]; };
layout(push_constant) uniform Params { uint joints, batch; } p;

const uint IN = MODE == 0u ? 6u : MODE == 1u ? 9u : 3u;
const uint OUT = MODE == 1u ? 3u : 9u;

float get(uint j, uint n, uint k) { return src[(j * IN + k) * p.batch + n]; }
void put(uint j, uint n, uint k, float v) { dst[(j * OUT + k) * p.batch + n] = v; }

void main() {
  const uint id = gl_GlobalInvocationID.x;
  if (id >= p.joints * p.batch) return;
  const uint j = id / p.batch, n = id % p.batch;
  if (MODE == 0u) {
    const vec3 a1 = vec3(get(j, n, 0u), get(j, n, 2u), get(j, n, 4u));
    const vec3 a2 = vec3(get(j, n, 1u), get(j, n, 3u), get(j, n, 5u));
    const vec3 b1 = a1 / max(length(a1), 1e-12);
    const vec3 u = a2 - dot(b1, a2) * b1;
    const vec3 b2 = u / max(length(u), 1e-12);
    const vec3 b3 = cross(b1, b2);
    for (uint r = 0u; r < 3u; ++r) {
      put(j, n, 3u * r + 0u, b1[r]);
      put(j, n, 3u * r + 1u, b2[r]);
      put(j, n, 3u * r + 2u, b3[r]);
    }
  } else if (MODE == 1u) {
    float R[9];
    for (uint k = 0u; k < 9u; ++k) R[k] = get(j, n, k);
    // R[3*i + c] = R_ic
    vec4 q;
    float t;
    if (R[8] < 1e-6) {
      if (R[0] > R[4]) {
        t = 1.0 + R[0] - R[4] - R[8];
        q = vec4(R[7] - R[5], t, R[3] + R[1], R[2] + R[6]);
      } else {
        t = 1.0 - R[0] + R[4] - R[8];
        q = vec4(R[2] - R[6], R[3] + R[1], t, R[7] + R[5]);
      }
    } else {
      if (R[0] < -R[4]) {
        t = 1.0 - R[0] - R[4] + R[8];
        q = vec4(R[3] - R[1], R[2] + R[6], R[7] + R[5], t);
      } else {
        t = 1.0 + R[0] + R[4] + R[8];
        q = vec4(t, R[7] - R[5], R[2] - R[6], R[3] - R[1]);
      }
    }
    q *= 0.5 / sqrt(t);
    const vec3 xyz = q.yzw;
    const float s = length(xyz);
    vec3 aa = xyz * 2.0;
    if (s > 0.0) aa = xyz * ((q.x >= 0.0 ? 2.0 * atan(s, q.x) : 2.0 * atan(-s, -q.x)) / s);
    for (uint k = 0u; k < 3u; ++k) put(j, n, k, aa[k]);
  } else {
    const vec3 r = vec3(get(j, n, 0u), get(j, n, 1u), get(j, n, 2u));
    const float theta2 = dot(r, r);
    float M[9];
    if (theta2 > 1e-6) {
      const float theta = sqrt(theta2);
      const vec3 w = r / (theta + 1e-6);
      const float c = cos(theta), s = sin(theta), k = 1.0 - c;
      M = float[9](c + w.x * w.x * k, w.x * w.y * k - w.z * s, w.y * s + w.x * w.z * k,
                   w.z * s + w.x * w.y * k, c + w.y * w.y * k, -w.x * s + w.y * w.z * k,
                   -w.y * s + w.x * w.z * k, w.x * s + w.y * w.z * k, c + w.z * w.z * k);
    } else {
      M = float[9](1.0, -r.z, r.y, r.z, 1.0, -r.x, -r.y, r.x, 1.0);
    }
    for (uint k = 0u; k < 9u; ++k) put(j, n, k, M[k]);
  }
}
