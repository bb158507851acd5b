#include "smplx/default_model.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "models/npz.hpp"

namespace vkm::smplx {

const char* const kDefaultShapeNames[10] = {"height",      "girth",      "leg length", "arm length",  "shoulder width",
                                            "hip width",   "belly",      "head size",  "chest depth", "torso length"};
const char* const kDefaultExpressionNames[10] = {"jaw open",   "smile",      "pucker",    "mouth wide",
                                                 "brows up",   "cheeks puff", "left smirk", "right smirk",
                                                 "eyes close", "nose wrinkle"};

namespace {

using Vec3 = Eigen::Vector3d;
constexpr int kVertices = 10475;
constexpr int kFaces = 20908;
constexpr double kFloor = -0.965;  // soles at zero shape

enum class Part { torso, head, arm, leg, foot, finger };

double smoothstep(double x, double a, double b) {
  double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Fingers of the left hand in SMPL-X order (index, middle, pinky, ring, thumb):
// knuckle position, direction, and the three segment lengths.
struct FingerSpec {
  Vec3 base, direction;
  double lengths[3];
  double radius;
};
std::array<FingerSpec, 5> left_fingers() {
  return {{{{0.775, 0.46, 0.030}, {1, 0, 0.05}, {0.038, 0.024, 0.022}, 0.0095},
           {{0.778, 0.46, 0.010}, {1, 0, 0}, {0.042, 0.027, 0.024}, 0.0098},
           {{0.766, 0.46, -0.028}, {1, 0, -0.12}, {0.030, 0.019, 0.019}, 0.0080},
           {{0.774, 0.46, -0.010}, {1, 0, -0.05}, {0.039, 0.025, 0.023}, 0.0092},
           {{0.715, 0.452, 0.036}, {0.55, -0.25, 0.80}, {0.036, 0.032, 0.027}, 0.0105}}};
}

// ---- Rest skeleton of an adult, T-pose, metres, y up, +z forward, +x = the body's left ----

std::array<Vec3, kJoints> rest_joints() {
  std::array<Vec3, kJoints> J;
  auto both = [&](int left, int right, Vec3 p) {
    J[left] = p;
    J[right] = Vec3(-p.x(), p.y(), p.z());
  };
  J[kPelvis] = {0, 0, 0};
  both(kLeftHip, kRightHip, {0.09, -0.08, 0});
  J[kSpine1] = {0, 0.11, -0.01};
  both(kLeftKnee, kRightKnee, {0.10, -0.48, 0.01});
  J[kSpine2] = {0, 0.24, 0};
  both(kLeftAnkle, kRightAnkle, {0.10, -0.88, -0.03});
  J[kSpine3] = {0, 0.30, 0.01};
  both(kLeftFoot, kRightFoot, {0.105, -0.94, 0.10});
  J[kNeck] = {0, 0.52, -0.01};
  both(kLeftCollar, kRightCollar, {0.07, 0.44, 0});
  J[kHead] = {0, 0.60, 0.01};
  both(kLeftShoulder, kRightShoulder, {0.18, 0.46, -0.01});
  both(kLeftElbow, kRightElbow, {0.44, 0.46, -0.02});
  both(kLeftWrist, kRightWrist, {0.69, 0.46, -0.01});
  J[kJaw] = {0, 0.615, 0.025};
  both(kLeftEye, kRightEye, {0.032, 0.675, 0.06});
  // Finger joints: knuckle, then the two interphalangeal joints along the finger.
  const auto fingers = left_fingers();
  for (int f = 0; f < 5; ++f) {
    const Vec3 d = fingers[f].direction.normalized();
    Vec3 p = fingers[f].base;
    for (int k = 0; k < 3; ++k) {
      both(kLeftHandFirst + 3 * f + k, kRightHandFirst + 3 * f + k, p);
      p += fingers[f].lengths[k] * d;
    }
  }
  return J;
}

// ---- Tubes ----

struct Section {
  double s, ru, rw;  // arc fraction, radius along the reference direction U, radius along W = T x U
};
struct Bone {
  int joint;
  double s0, s1;  // arc fractions the bone spans
};
struct TubeSpec {
  Part part;
  int side;  // +1 left, -1 right, 0 centre
  std::vector<Vec3> axis;
  Vec3 up;
  std::vector<Section> sections;
  int ring_size, rings;
  std::vector<Bone> bones;
  double blend;  // half-width of the weight blend at each joint (arc fraction)
  double cap;    // arc fraction over which the ends round off
  int finger = -1;
};

struct Vertex {
  Vec3 p;
  Part part;
  int side, tube, ring;  // ring -1 / rings = poles
  double s;
  Vec3 center;  // axis point of the vertex's ring
  std::map<int, double> weights;
};

struct Polyline {
  std::vector<Vec3> pts;
  std::vector<double> cum;
  explicit Polyline(const std::vector<Vec3>& p) : pts(p), cum{0} {
    for (std::size_t i = 1; i < p.size(); ++i) cum.push_back(cum.back() + (p[i] - p[i - 1]).norm());
  }
  double length() const { return cum.back(); }
  Vec3 at(double s) const {
    double d = std::clamp(s, 0.0, 1.0) * length();
    std::size_t i = 1;
    while (i + 1 < pts.size() && cum[i] < d) ++i;
    double t = (d - cum[i - 1]) / std::max(cum[i] - cum[i - 1], 1e-12);
    return pts[i - 1] + t * (pts[i] - pts[i - 1]);
  }
  Vec3 tangent(double s) const {
    const double e = 0.04;
    return (at(std::min(s + e, 1.0)) - at(std::max(s - e, 0.0))).normalized();
  }
  // Arc fraction of the polyline's point closest to p.
  double fraction_of(const Vec3& p) const {
    double best = 0, best_d = 1e9;
    for (int i = 0; i <= 2000; ++i) {
      double s = i / 2000.0, d = (at(s) - p).norm();
      if (d < best_d) best_d = d, best = s;
    }
    return best;
  }
};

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

// Weights of the bones at arc fraction s: 1 inside a bone, blended smoothly
// with the neighbour across each joint.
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

struct Mesh {
  std::vector<Vertex> verts;
  std::vector<std::array<int, 3>> faces;
  std::vector<std::pair<int, int>> tube_ranges;  // [first, end) vertex of each tube
  std::vector<std::pair<int, int>> tube_faces;   // [first, end) face of each tube
  std::vector<TubeSpec> tubes;
};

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

// Total vertex count for a choice of torso and head resolution.
int vertex_count(const std::vector<TubeSpec>& tubes) {
  int n = 0;
  for (const auto& t : tubes) n += t.ring_size * t.rings + 2;
  return n;
}

// ---- Stitching the tubes into one surface ----

// Connected sum of a child tube and its parent: remove one triangle of each
// (the child's start cap, inside the parent, and the parent's triangle
// nearest to it, inside the child) and join the two holes with a prism.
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

// ---- Per-vertex fields ----

double gaussian(const Vec3& p, const Vec3& c, double sigma) { return std::exp(-(p - c).squaredNorm() / (2 * sigma * sigma)); }

// Expression direction e at a head vertex (displacement per unit coefficient).
Vec3 expression_displacement(int e, const Vertex& v, double jaw_weight) {
  const Vec3 p = v.p;
  const double front = smoothstep(p.z(), 0.0, 0.05);
  auto bump = [&](Vec3 c, double sigma, Vec3 d, bool mirrored) {
    Vec3 r = gaussian(p, c, sigma) * d;
    if (mirrored) r += gaussian(p, mirror(c), sigma) * Vec3(-d.x(), d.y(), d.z());
    return Vec3(front * r);
  };
  const Vec3 corner(0.024, 0.612, 0.075), brow(0.032, 0.702, 0.075), cheek(0.045, 0.63, 0.065),
      eyelid(0.032, 0.683, 0.075), nose_side(0.012, 0.655, 0.09);
  switch (e) {
    case 0: {  // jaw opens: lower face turns about the jaw's x axis by 0.2 rad per unit
      const Vec3 jaw = rest_joints()[kJaw], r = p - jaw;
      return jaw_weight * 0.2 * Vec3(0, -r.z(), r.y());  // (R - I) r for a small rotation about +x
    }
    case 1: return bump(corner, 0.012, {0.004, 0.006, -0.003}, true);
    case 2: return bump({0, 0.611, 0.085}, 0.014, {0, 0, 0.008}, false) + bump(corner, 0.01, {-0.004, 0, 0}, true);
    case 3: return bump(corner, 0.012, {0.008, 0, -0.002}, true);
    case 4: return bump(brow, 0.014, {0, 0.006, 0}, true);
    case 5: return bump(cheek, 0.016, {0.006, 0, 0.004}, true);
    case 6: return bump(corner, 0.01, {0.003, 0.006, 0}, false);
    case 7: return bump(mirror(corner), 0.01, {-0.003, 0.006, 0}, false);
    case 8: return bump(eyelid, 0.007, {0, -0.004, 0}, true);
    case 9: return bump(nose_side, 0.008, {0, 0.004, 0.001}, true);
  }
  return Vec3::Zero();
}

// Shape direction l at a vertex (displacement per unit beta, about one
// standard deviation of adults).
Vec3 shape_displacement(int l, const Vertex& v) {
  const Vec3 p = v.p, radial = v.p - v.center;
  const bool limb_or_torso = v.part == Part::torso || v.part == Part::arm || v.part == Part::leg;
  const bool arm_side = v.part == Part::arm || v.part == Part::finger;
  const double sx = p.x() >= 0 ? 1 : -1;
  switch (l) {
    case 0: return Vec3(0.01 * p.x(), 0.04 * (p.y() - kFloor), 0.01 * p.z());  // ~7 cm taller
    case 1: return limb_or_torso ? Vec3(0.12 * radial) : Vec3(0.03 * radial);
    case 2: return Vec3(0, 0.035 * smoothstep(p.y(), kFloor, -0.08), 0);  // longer legs lift everything above
    case 3: return arm_side ? Vec3(sx * 0.025 * smoothstep(std::abs(p.x()), 0.18, 0.69), 0, 0) : Vec3::Zero();
    case 4:
      if (arm_side) return Vec3(sx * 0.015, 0, 0);
      if (v.part == Part::torso) return Vec3(p.x() / 0.165 * 0.015 * smoothstep(p.y(), 0.28, 0.44), 0, 0);
      return Vec3::Zero();
    case 5:
      if (v.part == Part::leg || v.part == Part::foot) return Vec3(sx * 0.012, 0, 0);
      if (v.part == Part::torso) return Vec3(p.x() / 0.165 * 0.015 * (1 - smoothstep(p.y(), 0.0, 0.2)), 0, 0);
      return Vec3::Zero();
    case 6:
      return v.part == Part::torso ? Vec3(0, 0, 0.035 * smoothstep(p.z(), 0.0, 0.08) * gaussian(p, {0, 0.1, 0.1}, 0.1))
                                   : Vec3::Zero();
    case 7: return v.part == Part::head ? Vec3(0.05 * (p - Vec3(0, 0.62, 0.01))) : Vec3::Zero();
    case 8:
      return v.part == Part::torso ? Vec3(0, 0, 0.02 * (p.z() > 0 ? 1 : -0.3) * smoothstep(p.y(), 0.15, 0.3) *
                                                    (1 - smoothstep(p.y(), 0.42, 0.5)))
                                   : Vec3::Zero();
    case 9: return Vec3(0, 0.03 * smoothstep(p.y(), -0.05, 0.45), 0);
  }
  return Vec3::Zero();
}

// ---- Closest point on a triangle (barycentric coordinates) ----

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

// The landmark on the head surface nearest to p: (face, barycentric).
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

// Point of the head surface in direction `dir` (unit, horizontal) from the head axis at height y.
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

}  // namespace

Model make_default_model() {
  // Resolution: torso and head ring counts are chosen so that the vertex total is exactly 10,475.
  std::vector<TubeSpec> tubes;
  for (int head_rings = 34; head_rings >= 24 && tubes.empty(); --head_rings)
    for (int n = 56; n >= 40 && tubes.empty(); --n) {
      std::vector<TubeSpec> candidate = body_tubes(1, n, head_rings);
      int rest = kVertices - (vertex_count(candidate) - (n + 2));
      if ((rest - 2) % n == 0 && (rest - 2) / n >= 30) tubes = body_tubes((rest - 2) / n, n, head_rings);
    }
  if (tubes.empty() || vertex_count(tubes) != kVertices) throw std::logic_error("default model: no exact resolution");

  Mesh mesh;
  for (const TubeSpec& t : tubes) add_tube(mesh, t);
  // One surface: every tube joined to its parent (head, arms, legs -> torso; feet -> legs; fingers -> arms).
  int torso = 0, head = 1;
  std::map<int, int> arm_of, leg_of;
  for (int t = 0; t < int(mesh.tubes.size()); ++t) {
    if (mesh.tubes[t].part == Part::arm) arm_of[mesh.tubes[t].side] = t;
    if (mesh.tubes[t].part == Part::leg) leg_of[mesh.tubes[t].side] = t;
  }
  for (int t = 1; t < int(mesh.tubes.size()); ++t) {
    const TubeSpec& spec = mesh.tubes[t];
    int parent = spec.part == Part::foot ? leg_of[spec.side] : spec.part == Part::finger ? arm_of[spec.side] : torso;
    bridge(mesh, t, parent);
  }
  // The mouth: remove the faces nearest the lip line (the official mesh is open there too).
  const int to_remove = int(std::count_if(mesh.faces.begin(), mesh.faces.end(), [](auto& f) { return f[0] >= 0; })) - kFaces;
  {
    auto [hf0, hf1] = mesh.tube_faces[head];
    std::vector<std::pair<double, int>> by_distance;
    for (int f = hf0; f < hf1; ++f) {
      if (mesh.faces[f][0] < 0) continue;
      Vec3 c = (mesh.verts[mesh.faces[f][0]].p + mesh.verts[mesh.faces[f][1]].p + mesh.verts[mesh.faces[f][2]].p) / 3;
      if (c.z() < 0.03) continue;
      double dx = std::max(std::abs(c.x()) - 0.018, 0.0), dy = c.y() - 0.611;
      by_distance.push_back({dx * dx + 4 * dy * dy, f});
    }
    std::sort(by_distance.begin(), by_distance.end());
    // Nearest first, but never the last face of a vertex: every vertex stays on the surface.
    std::vector<int> faces_of(mesh.verts.size(), 0);
    for (const auto& f : mesh.faces)
      if (f[0] >= 0)
        for (int v : f) ++faces_of[v];
    int removed = 0;
    for (std::size_t i = 0; i < by_distance.size() && removed < to_remove; ++i) {
      auto& f = mesh.faces[by_distance[i].second];
      if (faces_of[f[0]] < 2 || faces_of[f[1]] < 2 || faces_of[f[2]] < 2) continue;
      for (int v : f) --faces_of[v];
      f = {-1, -1, -1};
      ++removed;
    }
  }
  // Compact the face list, remembering which faces belong to the head.
  std::vector<std::array<int, 3>> faces;
  std::vector<int> head_faces;
  auto [hf0, hf1] = mesh.tube_faces[head];
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    if (mesh.faces[f][0] < 0) continue;
    if (f >= hf0 && f < hf1) head_faces.push_back(int(faces.size()));
    faces.push_back(mesh.faces[f]);
  }
  mesh.faces = faces;
  if (int(mesh.faces.size()) != kFaces) throw std::logic_error("default model: face count");

  const auto J = rest_joints();
  // Face-local weights: the jaw moves the lower front of the head, the eyes their surroundings.
  std::vector<double> jaw_weight(mesh.verts.size(), 0.0);
  for (std::size_t i = 0; i < mesh.verts.size(); ++i) {
    Vertex& v = mesh.verts[i];
    if (v.part == Part::torso) {
      double collar = smoothstep(std::abs(v.p.x()), 0.075, 0.15) * smoothstep(v.p.y(), 0.36, 0.44);
      if (collar > 0) {
        for (auto& [j, w] : v.weights) w *= 1 - collar;
        v.weights[v.p.x() > 0 ? kLeftCollar : kRightCollar] += collar;
      }
    }
    if (v.part != Part::head) continue;
    double jaw = smoothstep(v.p.z(), -0.02, 0.03) * (1 - smoothstep(v.p.y(), 0.600, 0.622));
    double eye = 0.8 * std::max(gaussian(v.p, J[kLeftEye] + Vec3(0, 0, 0.02), 0.01),
                                gaussian(v.p, J[kRightEye] + Vec3(0, 0, 0.02), 0.01));
    jaw_weight[i] = jaw;
    v.weights.clear();
    v.weights[kHead] = 1 - jaw - eye;
    if (jaw > 0) v.weights[kJaw] = jaw;
    if (eye > 1e-4) v.weights[v.p.x() > 0 ? kLeftEye : kRightEye] = eye;
  }

  // Vertex order: the 21 vertices the smplx package reads as joints get their fixed ids.
  std::vector<int> special(21, -1);
  auto nearest_in = [&](auto predicate, auto score) {
    int best = -1;
    double best_s = 1e18;
    for (int i = 0; i < int(mesh.verts.size()); ++i)
      if (predicate(mesh.verts[i]) && score(mesh.verts[i].p) < best_s) best_s = score(mesh.verts[i].p), best = i;
    return best;
  };
  auto is_head = [](const Vertex& v) { return v.part == Part::head; };
  special[0] = nearest_in(is_head, [](Vec3 p) { return -p.z() + 5 * std::abs(p.y() - 0.655) + 5 * std::abs(p.x()); });
  for (int s : {-1, 1}) {
    special[s < 0 ? 1 : 2] = nearest_in(is_head, [&](Vec3 p) {
      return std::hypot(p.x() - s * 0.032, p.y() - 0.675) - 0.2 * p.z();  // eyes: front of the head
    });
    special[s < 0 ? 3 : 4] = nearest_in(is_head, [&](Vec3 p) { return -s * p.x() + 3 * std::abs(p.y() - 0.665); });
    auto foot = [s](const Vertex& v) { return v.part == Part::foot && v.side == s; };
    const int big = s > 0 ? 5 : 8;  // LBigToe.., RBigToe..
    special[big] = nearest_in(foot, [&](Vec3 p) { return -p.z() + 2 * std::abs(s * p.x() - 0.09) + std::abs(p.y() + 0.95); });
    special[big + 1] = nearest_in(foot, [&](Vec3 p) { return -p.z() + 2 * std::abs(s * p.x() - 0.135) + std::abs(p.y() + 0.95); });
    special[big + 2] = nearest_in(foot, [&](Vec3 p) { return p.z() + 2 * std::abs(p.y() + 0.955); });
  }
  // Fingertips (thumb, index, middle, ring, pinky): the tip pole of each finger tube.
  const int tip_order[5] = {4, 0, 1, 3, 2};  // SMPL-X finger order is index, middle, pinky, ring, thumb
  for (int t = 0; t < int(mesh.tubes.size()); ++t) {
    const TubeSpec& spec = mesh.tubes[t];
    if (spec.part != Part::finger) continue;
    int slot = int(std::find(tip_order, tip_order + 5, spec.finger) - tip_order);
    special[(spec.side > 0 ? 11 : 16) + slot] = mesh.tube_ranges[t].second - 1;
  }
  std::vector<int> new_index(mesh.verts.size(), -1);
  std::vector<bool> taken(mesh.verts.size(), false);
  for (int e = 0; e < 21; ++e) new_index[special[e]] = kExtraJointVertices[e], taken[kExtraJointVertices[e]] = true;
  int next = 0;
  for (int i = 0; i < int(mesh.verts.size()); ++i) {
    if (new_index[i] >= 0) continue;
    while (taken[next]) ++next;
    new_index[i] = next++;
  }
  std::vector<Vertex> verts(mesh.verts.size());
  std::vector<double> jaw_w(mesh.verts.size());
  for (int i = 0; i < int(mesh.verts.size()); ++i) verts[new_index[i]] = mesh.verts[i], jaw_w[new_index[i]] = jaw_weight[i];
  for (auto& f : mesh.faces)
    for (int& v : f) v = new_index[v];
  for (auto& r : mesh.tube_ranges) r = {-1, -1};  // ranges are meaningless after the permutation
  mesh.verts = verts;

  // ---- Assemble the model ----
  Model m;
  const int V = kVertices;
  m.num_vertices = V;
  m.v_template.resize(V, 3);
  for (int v = 0; v < V; ++v) m.v_template.row(v) = mesh.verts[v].p.transpose();
  m.faces.resize(kFaces, 3);
  for (int f = 0; f < kFaces; ++f)
    for (int k = 0; k < 3; ++k) m.faces(f, k) = mesh.faces[f][k];
  const std::array<int, kJoints> parents = {-1, 0,  0,  0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  9,  9,  12, 13, 14, 16,
                                            17, 18, 19, 15, 15, 15, 20, 25, 26, 20, 28, 29, 20, 31, 32, 20, 34, 35, 20,
                                            37, 38, 21, 40, 41, 21, 43, 44, 21, 46, 47, 21, 49, 50, 21, 52, 53};
  m.parents = parents;

  Model::Matrix weights = Model::Matrix::Zero(V, kJoints);
  for (int v = 0; v < V; ++v) {
    double total = 0;
    for (auto [j, w] : mesh.verts[v].weights)
      if (w > 1e-6) weights(v, j) = w, total += w;
    weights.row(v) /= total;
  }
  m.weights = weights.sparseView(0.0, 0.0);

  // Joint regressor: each joint is a convex combination of the vertices around it (inverse-distance weights
  // of the nearest 20 vertices of the parts the joint sits in), corrected so that it reproduces the rest joint.
  Model::Matrix regressor = Model::Matrix::Zero(kJoints, V);
  auto joint_parts = [](int j) -> std::vector<Part> {
    if (j == kHead || j == kJaw || j == kLeftEye || j == kRightEye) return {Part::head};
    if (j == kLeftFoot || j == kRightFoot) return {Part::foot};
    if (j >= kLeftHandFirst) return {Part::finger};
    if (j == kLeftWrist || j == kRightWrist || j == kLeftElbow || j == kRightElbow || j == kLeftShoulder ||
        j == kRightShoulder)
      return {Part::arm};
    if (j == kLeftHip || j == kRightHip || j == kLeftKnee || j == kRightKnee || j == kLeftAnkle || j == kRightAnkle)
      return {Part::leg};
    return {Part::torso};
  };
  for (int j = 0; j < kJoints; ++j) {
    std::vector<std::pair<double, int>> near;
    auto parts = joint_parts(j);
    for (int v = 0; v < V; ++v)
      if (std::find(parts.begin(), parts.end(), mesh.verts[v].part) != parts.end())
        near.push_back({(mesh.verts[v].p - J[j]).norm(), v});
    std::partial_sort(near.begin(), near.begin() + 20, near.end());
    // Weights w_i >= 0, sum 1, with sum w_i p_i as close to J_j as the chosen vertices allow: start from
    // inverse distances and take a few projected gradient steps on |sum w p - J|^2.
    Eigen::VectorXd w(20);
    Eigen::Matrix<double, 3, Eigen::Dynamic> P(3, 20);
    for (int i = 0; i < 20; ++i) w[i] = 1 / (near[i].first + 1e-3), P.col(i) = mesh.verts[near[i].second].p;
    w /= w.sum();
    // Centre the points on the joint: the gradient then scales with the spread, not the distance from the origin.
    Eigen::Matrix<double, 3, Eigen::Dynamic> Q = P.colwise() - J[j];
    const double step = 0.5 / std::max(Q.squaredNorm(), 1e-12);
    for (int it = 0; it < 2000; ++it) {
      Eigen::VectorXd g = Q.transpose() * (Q * w);
      w -= step * (g.array() - g.mean()).matrix();
      w = w.cwiseMax(0.0);
      w /= w.sum();
    }
    for (int i = 0; i < 20; ++i) regressor(j, near[i].second) = w[i];
  }
  m.joint_regressor = regressor.sparseView(0.0, 0.0);

  // Shape and expression directions.
  m.shapedirs.resize(3 * V, 10);
  m.exprdirs.resize(3 * V, 10);
  for (int v = 0; v < V; ++v)
    for (int l = 0; l < 10; ++l) {
      m.shapedirs.block<3, 1>(3 * v, l) = shape_displacement(l, mesh.verts[v]);
      m.exprdirs.block<3, 1>(3 * v, l) =
          mesh.verts[v].part == Part::head ? expression_displacement(l, mesh.verts[v], jaw_w[v]) : Vec3::Zero();
    }

  // Pose correctives: where two bones blend, bending (3 - trace R, i.e. 2(1 - cos angle)) bulges the skin
  // outward by up to 4% of the limb radius per unit, keeping the volume at the joint.
  m.posedirs = Model::Matrix::Zero(3 * V, kPoseFeatures);
  for (int v = 0; v < V; ++v) {
    const Vertex& vert = mesh.verts[v];
    Vec3 radial = vert.p - vert.center;
    if (radial.norm() < 1e-6 || vert.part == Part::head) continue;
    for (auto [j, w] : vert.weights) {
      if (j == 0 || w <= 0 || w >= 1) continue;
      const int parent = parents[j];
      if (!vert.weights.count(parent)) continue;
      double bulge = 4 * w * (1 - w) * 0.04;
      for (int d = 0; d < 3; ++d)  // the diagonal entries of (R_j - I)
        m.posedirs.block<3, 1>(3 * v, 9 * (j - 1) + 4 * d) = -bulge * radial;
    }
  }

  // Hand PCA (left; the right hand mirrors it: y and z of each axis-angle negated).
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(45, 45);
  auto set = [&](int row, int finger, int joint, Vec3 aa) { basis.block<1, 3>(row, 9 * finger + 3 * joint) = aa.transpose(); };
  for (int finger = 0; finger < 4; ++finger)
    for (int joint = 0; joint < 3; ++joint) set(0, finger, joint, {0, 0, -1});  // curl all fingers
  for (int joint = 0; joint < 3; ++joint) set(0, 4, joint, {0, -0.5, -0.3});
  const double spread[4] = {1, 0.3, -1, -0.3};  // index, middle, pinky, ring about the palm normal
  for (int finger = 0; finger < 4; ++finger) set(1, finger, 0, {0, spread[finger], 0});
  for (int joint = 0; joint < 3; ++joint) set(2, 4, joint, {0.6, -0.6, -0.2 * joint});  // thumb opposition
  for (int finger = 0; finger < 4; ++finger)
    for (int joint = 0; joint < 3; ++joint) set(3, finger, joint, {0, 0, finger == 0 ? 0.8 : -0.6});  // point
  for (int finger = 0; finger < 4; ++finger)
    for (int joint = 0; joint < 3; ++joint) set(4, finger, joint, {0, 0, finger >= 2 ? -1.0 : 0.5});  // pinky+ring
  for (int finger = 0; finger < 4; ++finger)
    for (int joint = 1; joint < 3; ++joint) set(5, finger, joint, {0, 0, -1});  // distal curl
  // Complete the six meaningful components to an orthonormal basis (Gram-Schmidt over them, then the unit
  // vectors), so that the meaningful ones stay first.
  std::vector<Eigen::RowVectorXd> rows;
  for (int r = 0; r < 6 + 45 && int(rows.size()) < 45; ++r) {
    Eigen::RowVectorXd x = r < 6 ? Eigen::RowVectorXd(basis.row(r)) : Eigen::RowVectorXd::Unit(45, r - 6);
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& q : rows) x -= x.dot(q) * q;
    if (x.norm() > 1e-6) rows.push_back(x.normalized());
  }
  for (int r = 0; r < 45; ++r) basis.row(r) = rows[r];
  Eigen::VectorXd mean(45);
  for (int finger = 0; finger < 5; ++finger)
    for (int joint = 0; joint < 3; ++joint)
      mean.segment<3>(9 * finger + 3 * joint) = finger < 4 ? Vec3(0, 0, -0.15 - 0.05 * joint) : Vec3(0, -0.1, -0.1);
  Eigen::MatrixXd mirror_aa = Eigen::MatrixXd::Identity(45, 45);
  for (int i = 0; i < 45; ++i)
    if (i % 3 != 0) mirror_aa(i, i) = -1;
  m.hands_components_left = basis;
  m.hands_components_right = basis * mirror_aa;
  m.hands_mean_left = mean;
  m.hands_mean_right = mirror_aa * mean;

  // Face landmarks: the 51 inner points of the 68-point layout, on the head surface.
  const double lmk2d[51][2] = {
      {-0.050, 0.700}, {-0.041, 0.705}, {-0.032, 0.707}, {-0.022, 0.706}, {-0.012, 0.703},  // right brow
      {0.012, 0.703},  {0.022, 0.706},  {0.032, 0.707},  {0.041, 0.705},  {0.050, 0.700},   // left brow
      {0, 0.690},      {0, 0.678},      {0, 0.666},      {0, 0.655},                        // nose bridge
      {-0.016, 0.643}, {-0.008, 0.640}, {0, 0.639},      {0.008, 0.640},  {0.016, 0.643},   // nostrils
      {-0.046, 0.676}, {-0.038, 0.681}, {-0.026, 0.681}, {-0.018, 0.676}, {-0.026, 0.672}, {-0.038, 0.672},
      {0.018, 0.676},  {0.026, 0.681},  {0.038, 0.681},  {0.046, 0.676},  {0.038, 0.672},  {0.026, 0.672},
      {-0.024, 0.612}, {-0.016, 0.618}, {-0.006, 0.620}, {0, 0.619},      {0.006, 0.620},  {0.016, 0.618},
      {0.024, 0.612},  {0.016, 0.605},  {0.006, 0.602},  {0, 0.601},      {-0.006, 0.602}, {-0.016, 0.605},
      {-0.020, 0.612}, {-0.008, 0.614}, {0, 0.614},      {0.008, 0.614},  {0.020, 0.612},  {0.008, 0.609},
      {0, 0.609},      {-0.008, 0.609}};
  m.landmark_bary.resize(kStaticLandmarks, 3);
  for (int l = 0; l < kStaticLandmarks; ++l) {
    const double x = lmk2d[l][0], y = lmk2d[l][1];
    const double angle = std::asin(std::clamp(x / 0.08, -1.0, 1.0));
    Vec3 target = head_surface(mesh, y, Vec3(std::sin(angle), 0, std::cos(angle)));
    target.x() = x;
    auto [face, bary] = surface_point(mesh, head_faces, target);
    m.landmark_faces.push_back(face);
    m.landmark_bary.row(l) = bary.transpose();
  }
  // Contour: for each of the 79 head yaw rows, 17 points from the right ear over the chin to the left ear,
  // shifted around the head with the yaw (row r: r degrees for r < 40, 39 - r for r >= 40).
  m.contour_bary.resize(kContourRows * kContourLandmarks, 3);
  for (int r = 0; r < kContourRows; ++r) {
    const double yaw = r < 40 ? r : 39 - r;
    for (int k = 0; k < kContourLandmarks; ++k) {
      const double theta_k = -80 + 160.0 * k / 16;
      const double theta = (theta_k * (1 - std::abs(yaw) / 150) + 0.5 * yaw) * M_PI / 180;
      const double y = 0.592 + 0.07 * std::pow(std::abs(theta_k) / 80, 1.6);
      Vec3 target = head_surface(mesh, y, Vec3(std::sin(theta), 0, std::cos(theta)));
      auto [face, bary] = surface_point(mesh, head_faces, target);
      m.contour_faces.push_back(face);
      m.contour_bary.row(r * kContourLandmarks + k) = bary.transpose();
    }
  }
  return m;
}

void save_model(const Model& m, const std::string& path) {
  auto dense = [](const Model::Sparse& s) { return Model::Matrix(s); };
  auto entry = [](std::vector<std::size_t> shape, const double* data, std::size_t n, bool f32 = true) {
    return io::NpzEntry{std::move(shape), std::vector<double>(data, data + n), f32, false};
  };
  auto ints = [](std::vector<std::size_t> shape, std::vector<double> values) {
    return io::NpzEntry{std::move(shape), std::move(values), false, true};
  };
  const std::size_t V = std::size_t(m.num_vertices);
  std::map<std::string, io::NpzEntry> a;
  a["v_template"] = entry({V, 3}, m.v_template.data(), V * 3);
  a["f"] = ints({std::size_t(m.faces.rows()), 3}, std::vector<double>(m.faces.data(), m.faces.data() + m.faces.size()));
  Model::Matrix jr = dense(m.joint_regressor), w = dense(m.weights);
  a["J_regressor"] = entry({kJoints, V}, jr.data(), jr.size());
  a["weights"] = entry({V, kJoints}, w.data(), w.size());
  std::vector<double> kin(2 * kJoints);
  for (int j = 0; j < kJoints; ++j) kin[j] = j == 0 ? 4294967295.0 : m.parents[j], kin[kJoints + j] = j;
  a["kintree_table"] = ints({2, kJoints}, kin);
  const int nb = m.num_betas(), ne = m.num_expression();
  Model::Matrix sd(3 * V, 20);
  sd.setZero();
  sd.leftCols(nb) = m.shapedirs;
  sd.middleCols(10, ne) = m.exprdirs;
  a["shapedirs"] = entry({V, 3, 20}, sd.data(), sd.size());
  a["posedirs"] = entry({V, 3, kPoseFeatures}, m.posedirs.data(), m.posedirs.size());
  a["hands_componentsl"] = entry({45, 45}, m.hands_components_left.data(), 45 * 45, false);
  a["hands_componentsr"] = entry({45, 45}, m.hands_components_right.data(), 45 * 45, false);
  a["hands_meanl"] = entry({45}, m.hands_mean_left.data(), 45, false);
  a["hands_meanr"] = entry({45}, m.hands_mean_right.data(), 45, false);
  a["lmk_faces_idx"] = ints({kStaticLandmarks}, std::vector<double>(m.landmark_faces.begin(), m.landmark_faces.end()));
  a["lmk_bary_coords"] = entry({kStaticLandmarks, 3}, m.landmark_bary.data(), kStaticLandmarks * 3, false);
  a["dynamic_lmk_faces_idx"] =
      ints({kContourRows, kContourLandmarks}, std::vector<double>(m.contour_faces.begin(), m.contour_faces.end()));
  a["dynamic_lmk_bary_coords"] =
      entry({kContourRows, kContourLandmarks, 3}, m.contour_bary.data(), m.contour_bary.size(), false);
  io::write_npz(path, a);
}

}  // namespace vkm::smplx
