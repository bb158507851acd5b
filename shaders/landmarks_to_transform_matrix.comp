#version 450
// MediaPipe's Landmarks2TransformMatrix (version 2): the affine map from a
// crop's pixels to the landmarks' frame, for a crop that is turned so the line
// from landmark `left` to landmark `right` runs along its x axis (plus a target
// rotation) and that covers the extent of the subset landmarks, times the
// scale. With r = target - angle(right - left) and R(a) a rotation by a:
//   in the turned frame p' = R(r) p, the subset spans [lo, hi];
//   centre c = R(-r) (lo + hi) / 2, scale s = scale * (hi - lo) / output size;
//   M = T(c) R(-r) S(s) T(-output size / 2), written row-major as 4 x 4.
// One invocation: the subset is a few dozen points. Subset indices past the
// landmarks are skipped (the recorder refuses them; the kernel stays in
// bounds whatever it is given), and two rotation landmarks in one place turn
// the crop by the target alone.
layout(local_size_x = 1) in;
layout(std430, binding = 0) readonly buffer Landmarks { float landmarks[]; };  // [N][stride], x and y first
layout(std430, binding = 1) readonly buffer Subset { uint subset[]; };
layout(std430, binding = 2) writeonly buffer Matrix { float m[16]; };
layout(push_constant) uniform Params {
  uint stride;  // floats per landmark (2 or 3)
  uint count;   // landmarks
  uint left, right, subset_count;
  float output_w, output_h, scale_x, scale_y, target_rotation;
} p;

vec2 point(uint i) { return vec2(landmarks[i * p.stride], landmarks[i * p.stride + 1u]); }

void main() {
  const vec2 d = point(p.right) - point(p.left);
  const float r = p.target_rotation - (d == vec2(0.0) ? 0.0 : atan(d.y, d.x));
  const float cr = cos(r), sr = sin(r);
  vec2 lo = vec2(1e30), hi = vec2(-1e30);
  for (uint k = 0u; k < p.subset_count; ++k) {
    if (subset[k] >= p.count) continue;
    const vec2 q = point(subset[k]);
    const vec2 turned = vec2(cr * q.x - sr * q.y, sr * q.x + cr * q.y);
    lo = min(lo, turned);
    hi = max(hi, turned);
  }
  const vec2 mid = 0.5 * (lo + hi);
  // R(-r) takes the turned frame back to the landmarks' frame.
  const vec2 centre = vec2(cr * mid.x + sr * mid.y, -sr * mid.x + cr * mid.y);
  const vec2 s = vec2(p.scale_x, p.scale_y) * (hi - lo) / vec2(p.output_w, p.output_h);
  // The linear part R(-r) S(s); columns are the crop's x and y axes.
  const vec2 ax = vec2(cr, -sr) * s.x, ay = vec2(sr, cr) * s.y;
  const vec2 t = centre - 0.5 * p.output_w * ax - 0.5 * p.output_h * ay;
  m[0] = ax.x, m[1] = ay.x, m[2] = 0.0, m[3] = t.x;
  m[4] = ax.y, m[5] = ay.y, m[6] = 0.0, m[7] = t.y;
  m[8] = 0.0, m[9] = 0.0, m[10] = 1.0, m[11] = 0.0;
  m[12] = 0.0, m[13] = 0.0, m[14] = 0.0, m[15] = 1.0;
}
