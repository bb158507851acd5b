#include "smplx/default_model/blend_shapes.hpp"

#include <cmath>

namespace vkm::smplx::default_model {

double gaussian(const Vec3& p, const Vec3& c, double sigma) { return std::exp(-(p - c).squaredNorm() / (2 * sigma * sigma)); }

Vec3 expression_displacement(int e, const Vertex& v, double jaw_weight) {
  const Vec3 p = v.p;
  const double front = smoothstep(p.z(), 0.0, 0.05);
  auto bump = [&](Vec3 c, double sigma, Vec3 d, bool mirrored) {
    Vec3 r = gaussian(p, c, sigma) * d;
    if (mirrored) r += gaussian(p, mirror(c), sigma) * Vec3(-d.x(), d.y(), d.z());
    return Vec3(front * r);
  };
  const Vec3 corner(0.024, 0.612, 0.075), brow(0.032, 0.702, 0.075), cheek(0.045, 0.63, 0.065),
      eyelid(0.033, 0.682, 0.095), nose_side(0.012, 0.643, 0.099);  // on the surface at the landmarks
  // (the face stage needs every direction to move some of the 68 face
  // landmarks by millimetres: tests/host/face/test_face.cpp)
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
    case 8: return bump(eyelid, 0.008, {0, -0.004, 0}, true);
    case 9: return bump(nose_side, 0.008, {0, 0.004, 0.001}, true);
  }
  return Vec3::Zero();
}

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

}  // namespace vkm::smplx::default_model
