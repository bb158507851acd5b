#pragma once
// The CPU reference forward pass of SMPL-X, with exactly the semantics of the
// reference Python implementation (the `smplx` package): full pose =
// global, body 21, jaw, eyes, hands 15+15; hand PCA or 45-d axis-angle plus
// the mean hand pose; shape + expression blend shapes -> joints regressed
// from the shaped mesh -> pose correctives from (R - I) -> rigid transforms
// along the kinematic tree -> linear blend skinning -> extra vertex joints
// and face landmarks -> translation. Batched; double or float.
#include <Eigen/Dense>

#include <vector>

#include "smplx/model.hpp"

namespace vkm::smplx {

struct ForwardOptions {
  bool use_pca = true;
  int num_pca_comps = 6;
  bool flat_hand_mean = false;
  bool use_face_contour = false;
};

template <class S>
using RowMatrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Inputs for B bodies, one row per body, under the smplx package's names.
template <class S>
struct Params {
  RowMatrix<S> betas, expression;            // B x num_betas, B x num_expression
  RowMatrix<S> global_orient, body_pose;     // B x 3, B x 63
  RowMatrix<S> left_hand_pose, right_hand_pose;  // B x num_pca_comps (PCA) or B x 45
  RowMatrix<S> jaw_pose, leye_pose, reye_pose, transl;  // B x 3 each

  static Params zeros(int batch, int num_betas, int num_expression, int hand_dims);
  int batch() const { return int(global_orient.rows()); }

  template <class T>
  Params<T> cast() const {
    Params<T> p;
    p.betas = betas.template cast<T>(), p.expression = expression.template cast<T>();
    p.global_orient = global_orient.template cast<T>(), p.body_pose = body_pose.template cast<T>();
    p.left_hand_pose = left_hand_pose.template cast<T>(), p.right_hand_pose = right_hand_pose.template cast<T>();
    p.jaw_pose = jaw_pose.template cast<T>(), p.leye_pose = leye_pose.template cast<T>();
    p.reye_pose = reye_pose.template cast<T>(), p.transl = transl.template cast<T>();
    return p;
  }
};

template <class S>
struct Output {
  std::vector<RowMatrix<S>> vertices;  // B x (V x 3)
  std::vector<RowMatrix<S>> joints;    // B x (127 or 144) x 3
  RowMatrix<S> full_pose;              // B x 165, what was skinned
  std::vector<RowMatrix<S>> v_shaped;  // B x (V x 3): template + betas only
};

template <class S>
Output<S> forward(const ModelData<S>& model, const Params<S>& params, const ForwardOptions& options);

// Building blocks, exposed for the Vulkan path's tests and for integration.
template <class S>
Eigen::Matrix<S, 3, 3> rodrigues(const Eigen::Matrix<S, 3, 1>& axis_angle);

// Full 165-d pose (55 joints x axis-angle) of one body, hands expanded.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> full_pose(const ModelData<S>& model, const Params<S>& params, int b,
                                              const ForwardOptions& options);

// Row of the contour landmark tables for the neck's world rotation.
template <class S>
int contour_row(const std::vector<Eigen::Matrix<S, 3, 3>>& rotations);

// OpenPose order (BODY_25, left hand 21, right hand 21, face 51 [+17 contour])
// as indices into the 127/144 joint rows: 118 or 135 points.
std::vector<int> openpose_joint_map(bool with_contour);

}  // namespace vkm::smplx
