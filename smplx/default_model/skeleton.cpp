#include "smplx/default_model/skeleton.hpp"

#include <cmath>

namespace vkm::smplx::default_model {

std::array<FingerSpec, 5> left_fingers() {
  return {{{{0.775, 0.46, 0.030}, {1, 0, 0.05}, {0.038, 0.024, 0.022}, 0.0095},
           {{0.778, 0.46, 0.010}, {1, 0, 0}, {0.042, 0.027, 0.024}, 0.0098},
           {{0.766, 0.46, -0.028}, {1, 0, -0.12}, {0.030, 0.019, 0.019}, 0.0080},
           {{0.774, 0.46, -0.010}, {1, 0, -0.05}, {0.039, 0.025, 0.023}, 0.0092},
           {{0.715, 0.452, 0.036}, {0.55, -0.25, 0.80}, {0.036, 0.032, 0.027}, 0.0105}}};
}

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

}  // namespace vkm::smplx::default_model
