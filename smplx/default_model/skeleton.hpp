#pragma once
// The default model's rest skeleton: an adult of about 1.70 m in T-pose
// (metres, y up, +z forward, +x = the body's left), with its fingers.
#include <Eigen/Dense>

#include <algorithm>
#include <array>

#include "smplx/model.hpp"

namespace vkm::smplx::default_model {

using Vec3 = Eigen::Vector3d;

constexpr int kVertices = 10475;

constexpr int kFaces = 20908;

constexpr double kFloor = -0.965;  // soles at zero shape

enum class Part { torso, head, arm, leg, foot, finger };

inline double smoothstep(double x, double a, double b) {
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

std::array<FingerSpec, 5> left_fingers();

// ---- Rest skeleton of an adult, T-pose, metres, y up, +z forward, +x = the body's left ----
std::array<Vec3, kJoints> rest_joints();

}  // namespace vkm::smplx::default_model
