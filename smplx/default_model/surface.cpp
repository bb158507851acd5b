#include "smplx/default_model/surface.hpp"

#include <cmath>

namespace vkm::smplx::default_model {

std::pair<double, double> radii(const TubeSpec& t, double s) {
  const auto& sec = t.sections;
  auto hi = std::find_if(sec.begin(), sec.end(), [&](const Section& x) { return x.s >= s; });
  double ru, rw;
  if (hi == sec.begin()) ru = hi->ru, rw = hi->rw;
  else if (hi == sec.end()) ru = sec.back().ru, rw = sec.back().rw;
  else {
    auto lo = hi - 1;
    double u = smoothstep(s, lo->s, hi->s);
    ru = lo->ru + u * (hi->ru - lo->ru), rw = lo->rw + u * (hi->rw - lo->rw);
  }
  double end = std::min(s, 1 - s);  // round the ends off like a capsule
  if (end < t.cap) {
    double q = 1 - end / t.cap;
    double f = std::sqrt(std::max(1 - q * q, 0.0));
    ru *= f, rw *= f;
  }
  return {ru, rw};
}

std::map<int, double> bone_weights(const TubeSpec& t, double s) {
  std::map<int, double> w;
  const auto& b = t.bones;
  std::size_t i = 0;
  while (i + 1 < b.size() && s > b[i].s1) ++i;
  double own = 1;
  if (i + 1 < b.size() && s > b[i].s1 - t.blend) {
    // Rises to one half at the joint, where the next bone's own weight takes over.
    double other = 0.5 * smoothstep(s, b[i].s1 - t.blend, b[i].s1);
    w[b[i + 1].joint] += other;
    own -= other;
  }
  if (i > 0 && s < b[i].s0 + t.blend) {
    double other = 0.5 * (1 - smoothstep(s, b[i].s0, b[i].s0 + t.blend));
    w[b[i - 1].joint] += other;
    own -= other;
  }
  w[b[i].joint] += own;
  return w;
}

void add_tube(Mesh& mesh, const TubeSpec& t) {
  Polyline line(t.axis);
  const int first = int(mesh.verts.size()), first_face = int(mesh.faces.size()), tube = int(mesh.tubes.size());
  auto frame = [&](double s, Vec3& U, Vec3& W) {
    Vec3 T = line.tangent(s);
    U = (t.up - t.up.dot(T) * T).normalized();
    W = T.cross(U);
  };
  auto push = [&](Vec3 p, double s, int ring, Vec3 center) {
    Vertex v{p, t.part, t.side, tube, ring, s, center, bone_weights(t, s)};
    mesh.verts.push_back(v);
  };
  push(line.at(0), 0, -1, line.at(0));
  for (int r = 0; r < t.rings; ++r) {
    double s = (r + 1.0) / (t.rings + 1.0);
    Vec3 U, W, C = line.at(s);
    frame(s, U, W);
    auto [ru, rw] = radii(t, s);
    for (int k = 0; k < t.ring_size; ++k) {
      double phi = 2 * M_PI * k / t.ring_size;
      push(C + ru * std::cos(phi) * U + rw * std::sin(phi) * W, s, r, C);
    }
  }
  push(line.at(1), 1, t.rings, line.at(1));
  const int n = t.ring_size, last_pole = int(mesh.verts.size()) - 1;
  auto ring_vertex = [&](int r, int k) { return first + 1 + r * n + (k % n); };
  for (int k = 0; k < n; ++k) mesh.faces.push_back({first, ring_vertex(0, k + 1), ring_vertex(0, k)});
  for (int r = 0; r + 1 < t.rings; ++r)
    for (int k = 0; k < n; ++k) {
      int a = ring_vertex(r, k), b = ring_vertex(r, k + 1), c = ring_vertex(r + 1, k + 1), d = ring_vertex(r + 1, k);
      mesh.faces.push_back({a, b, c});
      mesh.faces.push_back({a, c, d});
    }
  for (int k = 0; k < n; ++k)
    mesh.faces.push_back({last_pole, ring_vertex(t.rings - 1, k), ring_vertex(t.rings - 1, k + 1)});
  // Orient every face outwards (away from the axis point of its vertices).
  for (std::size_t f = first_face; f < mesh.faces.size(); ++f) {
    auto& tri = mesh.faces[f];
    Vec3 a = mesh.verts[tri[0]].p, b = mesh.verts[tri[1]].p, c = mesh.verts[tri[2]].p;
    Vec3 centroid = (a + b + c) / 3;
    Vec3 centre = (mesh.verts[tri[0]].center + mesh.verts[tri[1]].center + mesh.verts[tri[2]].center) / 3;
    if ((b - a).cross(c - a).dot(centroid - centre) < 0) std::swap(tri[1], tri[2]);
  }
  mesh.tube_ranges.push_back({first, int(mesh.verts.size())});
  mesh.tube_faces.push_back({first_face, int(mesh.faces.size())});
  mesh.tubes.push_back(t);
}

Vec3 mirror(Vec3 p) { return {-p.x(), p.y(), p.z()}; }

std::vector<TubeSpec> body_tubes(int torso_rings, int torso_ring_size, int head_rings) {
  const auto J = rest_joints();
  std::vector<TubeSpec> tubes;
  // Torso: crotch to the top of the neck; cross-section x (width) by z (depth).
  {
    TubeSpec t{Part::torso, 0, {{0, -0.13, 0.0}, {0, 0.11, -0.01}, {0, 0.30, 0.0}, {0, 0.60, -0.01}}, {0, 0, 1}};
    const double y0 = -0.13, len = 0.73;
    auto f = [&](double y) { return (y - y0) / len; };
    t.sections = {{f(-0.13), 0.07, 0.09},  {f(-0.06), 0.105, 0.165}, {f(0.04), 0.10, 0.155},
                  {f(0.15), 0.092, 0.135}, {f(0.28), 0.105, 0.150},  {f(0.38), 0.10, 0.165},
                  {f(0.45), 0.08, 0.150},  {f(0.50), 0.055, 0.070},  {f(0.60), 0.050, 0.052}};
    t.ring_size = torso_ring_size, t.rings = torso_rings;
    t.bones = {{kPelvis, 0, f(0.11)}, {kSpine1, f(0.11), f(0.24)}, {kSpine2, f(0.24), f(0.30)},
               {kSpine3, f(0.30), f(0.52)}, {kNeck, f(0.52), 1}};
    t.blend = 0.08, t.cap = 0.05;
    tubes.push_back(t);
  }
  // Head: from inside the neck to the crown; x = width, z = depth (face at +z).
  {
    TubeSpec t{Part::head, 0, {{0, 0.545, 0.01}, {0, 0.78, 0.01}}, {0, 0, 1}};
    const double y0 = 0.545, len = 0.235;
    auto f = [&](double y) { return (y - y0) / len; };
    t.sections = {{f(0.545), 0.050, 0.045}, {f(0.585), 0.070, 0.058}, {f(0.62), 0.088, 0.070},
                  {f(0.665), 0.096, 0.078}, {f(0.715), 0.090, 0.074}, {f(0.78), 0.07, 0.06}};
    t.ring_size = 40, t.rings = head_rings;
    t.bones = {{kHead, 0, 1}};
    t.blend = 0.0, t.cap = 0.22;
    tubes.push_back(t);
  }
  for (int side : {+1, -1}) {
    auto S = [&](Vec3 p) { return side > 0 ? p : mirror(p); };
    auto L = [&](int left, int right) { return side > 0 ? left : right; };
    // Arm from inside the torso to the knuckles; the end is the flat palm.
    {
      TubeSpec t{Part::arm, side, {S({0.10, 0.455, -0.01}), J[L(kLeftShoulder, kRightShoulder)],
                                   J[L(kLeftElbow, kRightElbow)], J[L(kLeftWrist, kRightWrist)],
                                   S({0.782, 0.46, 0.0})},
                 {0, 1, 0}};
      Polyline line(t.axis);
      auto f = [&](int joint) { return line.fraction_of(J[joint]); };
      double fs = f(L(kLeftShoulder, kRightShoulder)), fe = f(L(kLeftElbow, kRightElbow)),
             fw = f(L(kLeftWrist, kRightWrist));
      t.sections = {{0, 0.058, 0.060},         {fs, 0.052, 0.055},       {(fs + fe) / 2, 0.044, 0.046},
                    {fe, 0.034, 0.037},        {(fe + fw) / 2, 0.032, 0.036}, {fw, 0.020, 0.027},
                    {fw + 0.04, 0.016, 0.040}, {1, 0.014, 0.043}};
      t.ring_size = 32, t.rings = 30;
      t.bones = {{L(kLeftCollar, kRightCollar), 0, fs}, {L(kLeftShoulder, kRightShoulder), fs, fe},
                 {L(kLeftElbow, kRightElbow), fe, fw}, {L(kLeftWrist, kRightWrist), fw, 1}};
      t.blend = 0.05, t.cap = 0.02;
      tubes.push_back(t);
    }
    // Leg from inside the torso to below the ankle.
    {
      TubeSpec t{Part::leg, side, {S({0.09, 0.02, 0.0}), J[L(kLeftHip, kRightHip)], J[L(kLeftKnee, kRightKnee)],
                                   J[L(kLeftAnkle, kRightAnkle)], S({0.10, -0.925, -0.03})},
                 {0, 0, 1}};
      Polyline line(t.axis);
      double fh = line.fraction_of(J[L(kLeftHip, kRightHip)]), fk = line.fraction_of(J[L(kLeftKnee, kRightKnee)]),
             fa = line.fraction_of(J[L(kLeftAnkle, kRightAnkle)]);
      t.sections = {{0, 0.085, 0.085},  {fh, 0.082, 0.082},      {fh + 0.1, 0.075, 0.077}, {fk - 0.06, 0.055, 0.057},
                    {fk, 0.049, 0.050}, {fk + 0.1, 0.054, 0.052}, {fa - 0.05, 0.036, 0.036}, {1, 0.032, 0.034}};
      t.ring_size = 32, t.rings = 31;
      t.bones = {{kPelvis, 0, fh}, {L(kLeftHip, kRightHip), fh, fk}, {L(kLeftKnee, kRightKnee), fk, fa},
                 {L(kLeftAnkle, kRightAnkle), fa, 1}};
      t.blend = 0.04, t.cap = 0.03;
      tubes.push_back(t);
    }
    // Foot from the heel to the toes; x = width, y = height.
    {
      TubeSpec t{Part::foot, side, {S({0.10, -0.935, -0.085}), S({0.105, -0.942, 0.10}), S({0.11, -0.948, 0.175})},
                 {0, 1, 0}};
      Polyline line(t.axis);
      double fb = line.fraction_of(J[L(kLeftFoot, kRightFoot)]);
      t.sections = {{0, 0.030, 0.030}, {0.25, 0.038, 0.038}, {fb, 0.024, 0.047}, {1, 0.016, 0.045}};
      t.ring_size = 24, t.rings = 16;
      t.bones = {{L(kLeftAnkle, kRightAnkle), 0, fb}, {L(kLeftFoot, kRightFoot), fb, 1}};
      t.blend = 0.06, t.cap = 0.12;
      tubes.push_back(t);
    }
    // Fingers: from inside the palm through the three joints to the tip.
    const auto fingers = left_fingers();
    for (int finger = 0; finger < 5; ++finger) {
      const FingerSpec& fs = fingers[finger];
      Vec3 d = fs.direction.normalized();
      if (side < 0) d.x() = -d.x();
      Vec3 base = S(fs.base), start = base - 0.012 * d;
      Vec3 j2 = base + fs.lengths[0] * d, j3 = j2 + fs.lengths[1] * d, tip = j3 + fs.lengths[2] * d;
      TubeSpec t{Part::finger, side, {start, base, j2, j3, tip}, finger == 4 ? Vec3(0, 0.3, -1) : Vec3(0, 1, 0)};
      Polyline line(t.axis);
      double f1 = line.fraction_of(base), f2 = line.fraction_of(j2), f3 = line.fraction_of(j3);
      const double r = fs.radius;
      t.sections = {{0, r * 1.05, r * 1.1}, {f1, r, r * 1.05}, {f2, 0.9 * r, 0.95 * r}, {f3, 0.8 * r, 0.85 * r},
                    {1, 0.7 * r, 0.75 * r}};
      t.ring_size = 10, t.rings = 12;
      const int first = (side > 0 ? kLeftHandFirst : kRightHandFirst) + 3 * finger;
      t.bones = {{L(kLeftWrist, kRightWrist), 0, f1}, {first, f1, f2}, {first + 1, f2, f3}, {first + 2, f3, 1}};
      t.blend = 0.07, t.cap = 0.1, t.finger = finger;
      tubes.push_back(t);
    }
  }
  return tubes;
}

int vertex_count(const std::vector<TubeSpec>& tubes) {
  int n = 0;
  for (const auto& t : tubes) n += t.ring_size * t.rings + 2;
  return n;
}

void bridge(Mesh& mesh, int child, int parent) {
  auto [cf0, cf1] = mesh.tube_faces[child];
  auto [pf0, pf1] = mesh.tube_faces[parent];
  const int n = mesh.tubes[child].ring_size;
  auto centroid = [&](int f) {
    const auto& t = mesh.faces[f];
    return Vec3((mesh.verts[t[0]].p + mesh.verts[t[1]].p + mesh.verts[t[2]].p) / 3);
  };
  const Vec3 pole = mesh.verts[mesh.tube_ranges[child].first].p;
  int best_p = -1;
  double best_d = 1e9;
  for (int f = pf0; f < pf1; ++f) {
    if (mesh.faces[f][0] < 0) continue;  // already bridged
    double d = (centroid(f) - pole).norm();
    if (d < best_d) best_d = d, best_p = f;
  }
  int best_c = -1;
  best_d = 1e9;
  for (int f = cf0; f < cf0 + n; ++f) {  // the start-cap fan
    if (mesh.faces[f][0] < 0) continue;
    double d = (centroid(f) - centroid(best_p)).norm();
    if (d < best_d) best_d = d, best_c = f;
  }
  std::array<int, 3> a = mesh.faces[best_c], b = mesh.faces[best_p];
  mesh.faces[best_c] = {-1, -1, -1};
  mesh.faces[best_p] = {-1, -1, -1};
  // Pair the corners in the rotation (b reversed against a) that keeps the prism shortest.
  int best_shift = 0;
  double best_len = 1e9;
  for (int shift = 0; shift < 3; ++shift) {
    double len = 0;
    for (int i = 0; i < 3; ++i) len += (mesh.verts[a[i]].p - mesh.verts[b[(3 + shift - i) % 3]].p).norm();
    if (len < best_len) best_len = len, best_shift = shift;
  }
  for (int i = 0; i < 3; ++i) {
    int a0 = a[i], a1 = a[(i + 1) % 3];
    int b0 = b[(3 + best_shift - i) % 3], b1 = b[(3 + best_shift - i - 1 + 3) % 3];
    mesh.faces.push_back({a1, a0, b0});
    mesh.faces.push_back({a1, b0, b1});
  }
}

Vec3 closest_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Minimise over the triangle by projecting and clamping to edges.
  Vec3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  Vec3 bp = p - b;
  double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  Vec3 cp = p - c;
  double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  double denom = 1 / (va + vb + vc);
  double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

std::pair<int, Vec3> surface_point(const Mesh& mesh, const std::vector<int>& head_faces, const Vec3& p) {
  int best = -1;
  Vec3 best_bary;
  double best_d = 1e9;
  for (int f : head_faces) {
    const auto& t = mesh.faces[f];
    Vec3 a = mesh.verts[t[0]].p, b = mesh.verts[t[1]].p, c = mesh.verts[t[2]].p;
    Vec3 bary = closest_barycentric(p, a, b, c);
    double d = (bary[0] * a + bary[1] * b + bary[2] * c - p).squaredNorm();
    if (d < best_d) best_d = d, best = f, best_bary = bary;
  }
  return {best, best_bary};
}

Vec3 head_surface(const Mesh& mesh, double y, const Vec3& dir) {
  double best_r = 0;
  for (const Vertex& vert : mesh.verts) {
    if (vert.part != Part::head) continue;
    const Vec3& p = vert.p;
    Vec3 h(p.x(), 0, p.z() - 0.01);
    if (std::abs(p.y() - y) < 0.008 && h.norm() > 1e-6 && h.normalized().dot(dir) > 0.995)
      best_r = std::max(best_r, h.norm());
  }
  return Vec3(0, y, 0.01) + best_r * dir;
}

}  // namespace vkm::smplx::default_model
