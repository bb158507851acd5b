#pragma once
// The one SMPL-X parameter set every stage after regression passes on, under
// the `smplx` package's names (hand poses are 45-d, relative to the mean hand:
// use_pca=False, flat_hand_mean=False).
#include <Eigen/Dense>

#include <algorithm>
#include <iterator>

#include "smplx/forward.hpp"

namespace vkm::host {

// Every field starts at SMPL-X's rest (zero poses, mean shape and hands,
// identity wrists), so a reader that fills only the SMPL-X fields (a
// per-track file) has a complete set.
struct BodyParams {
  Eigen::Matrix<float, 72, 1> body_pose_72 = Eigen::Matrix<float, 72, 1>::Zero();  // SMPL's 24 rotations as axis-angle (0 = global), wrists as integrated
  Eigen::Vector3f global_orient = Eigen::Vector3f::Zero();                          // SMPL-X global_orient
  Eigen::Matrix<float, 63, 1> body_pose = Eigen::Matrix<float, 63, 1>::Zero();     // SMPL-X body_pose: joints 1..21
  Eigen::Matrix<float, 45, 1> right_hand_pose = Eigen::Matrix<float, 45, 1>::Zero(),
                              left_hand_pose = Eigen::Matrix<float, 45, 1>::Zero();  // zeros for a missing hand (SMPL-X's mean)
  Eigen::Matrix<float, 10, 1> betas = Eigen::Matrix<float, 10, 1>::Zero();
  Eigen::Vector3f jaw_pose = Eigen::Vector3f::Zero();  // copy-paste leaves the jaw closed; the optimiser fits it
  Eigen::Matrix<float, 10, 1> expression = Eigen::Matrix<float, 10, 1>::Zero();
  Eigen::Vector3f leye_pose = Eigen::Vector3f::Zero(), reye_pose = Eigen::Vector3f::Zero();  // the face stage fits them from the irises
  Eigen::Matrix3f right_wrist_local = Eigen::Matrix3f::Identity(),
                  left_wrist_local = Eigen::Matrix3f::Identity();  // the wrists' local rotations (copy-paste's Eq. 8)
};

// The SMPL-X parameters of BodyParams under the `smplx` package's names, in
// the order files list them: the one table every writer and reader of
// parameters goes through (JSON, NPZ, the per-track file and its reader).
struct SmplxParameter {
  const char* key;
  int size;
};
inline constexpr SmplxParameter kSmplxParameters[] = {
    {"global_orient", 3}, {"body_pose", 63}, {"left_hand_pose", 45}, {"right_hand_pose", 45},
    {"jaw_pose", 3},      {"betas", 10},     {"expression", 10},    {"leye_pose", 3},      {"reye_pose", 3}};
inline constexpr int kSmplxParameterCount = int(std::size(kSmplxParameters));
// The values of kSmplxParameters[i] in `p` (size kSmplxParameters[i].size).
float* smplx_parameter(BodyParams& p, int i);
inline const float* smplx_parameter(const BodyParams& p, int i) {
  return smplx_parameter(const_cast<BodyParams&>(p), i);
}

// Every axis-angle of `p` as the same rotation with its angle in [0, pi]
// (integration can leave angles of many turns; readers expect the short form).
void wrap_axis_angle(float* axis_angle);
void wrap_axis_angles(BodyParams& p);

// The convention of these parameters as the SMPL-X forward pass's options
// (45-d hand poses relative to the mean hand), with or without the face contour.
inline smplx::ForwardOptions smplx_forward_options(bool face_contour = false) {
  smplx::ForwardOptions o;
  o.use_pca = false;
  o.flat_hand_mean = false;
  o.use_face_contour = face_contour;
  return o;
}

// Row b of the SMPL-X inputs `s` (made by Params::zeros with 45-d hands) from
// `p`: the poses, the jaw, and as many of the 10 betas and expression
// coefficients as the model has; the hands only `with_hands` (else the mean hand).
template <class T>
void set_smplx_row(smplx::Params<T>& s, int b, const BodyParams& p, bool with_hands = true) {
  const int betas = std::min<int>(10, int(s.betas.cols())), expression = std::min<int>(10, int(s.expression.cols()));
  s.betas.row(b).head(betas) = p.betas.head(betas).template cast<T>().transpose();
  s.expression.row(b).head(expression) = p.expression.head(expression).template cast<T>().transpose();
  s.global_orient.row(b) = p.global_orient.template cast<T>().transpose();
  s.body_pose.row(b) = p.body_pose.template cast<T>().transpose();
  s.jaw_pose.row(b) = p.jaw_pose.template cast<T>().transpose();
  s.leye_pose.row(b) = p.leye_pose.template cast<T>().transpose();
  s.reye_pose.row(b) = p.reye_pose.template cast<T>().transpose();
  if (with_hands) {
    s.left_hand_pose.row(b) = p.left_hand_pose.template cast<T>().transpose();
    s.right_hand_pose.row(b) = p.right_hand_pose.template cast<T>().transpose();
  }
}

}  // namespace vkm::host
