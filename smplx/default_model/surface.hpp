#pragma once
// The default model's surface: generalized cylinders ("tubes") along the
// bones, their skinning weights along the arc, and the stitching of the tubes
// into one closed surface; closest points on it for the face landmarks.
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <map>
#include <utility>
#include <vector>

#include "smplx/default_model/skeleton.hpp"

namespace vkm::smplx::default_model {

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

struct Mesh {
  std::vector<Vertex> verts;
  std::vector<std::array<int, 3>> faces;
  std::vector<std::pair<int, int>> tube_ranges;  // [first, end) vertex of each tube
  std::vector<std::pair<int, int>> tube_faces;   // [first, end) face of each tube
  std::vector<TubeSpec> tubes;
};

std::pair<double, double> radii(const TubeSpec& t, double s);

// Weights of the bones at arc fraction s: 1 inside a bone, blended smoothly
// with the neighbour across each joint.
std::map<int, double> bone_weights(const TubeSpec& t, double s);

void add_tube(Mesh& mesh, const TubeSpec& t);

Vec3 mirror(Vec3 p);

std::vector<TubeSpec> body_tubes(int torso_rings, int torso_ring_size, int head_rings);

// Total vertex count for a choice of torso and head resolution.
int vertex_count(const std::vector<TubeSpec>& tubes);

// ---- Stitching the tubes into one surface ----
// Connected sum of a child tube and its parent: remove one triangle of each
// (the child's start cap, inside the parent, and the parent's triangle
// nearest to it, inside the child) and join the two holes with a prism.
void bridge(Mesh& mesh, int child, int parent);

// ---- Closest point on a triangle (barycentric coordinates) ----
Vec3 closest_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// The landmark on the head surface nearest to p: (face, barycentric).
std::pair<int, Vec3> surface_point(const Mesh& mesh, const std::vector<int>& head_faces, const Vec3& p);

// Point of the head surface in direction `dir` (unit, horizontal) from the head axis at height y.
Vec3 head_surface(const Mesh& mesh, double y, const Vec3& dir);

}  // namespace vkm::smplx::default_model
