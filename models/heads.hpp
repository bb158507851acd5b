#pragma once
// The regression heads of FrankMocap's body (HMR/SPIN) and hand modules,
// CPU reference (Eigen, float), weights bound by their PyTorch names.
// Inputs are the backbone's 2048-d features.
#include <Eigen/Dense>

#include <vector>

#include "models/formats/checkpoint.hpp"

namespace vkm::models {

using RowMatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr int kHandParams = 61;  // cam 3, global rotation 3, fingers 45, betas 10
constexpr int kBodyPose6d = 24 * 6;

// A fully connected layer: y = W x + b, W (out, in) as PyTorch stores it.
struct Linear {
  RowMatrixF weight;
  Eigen::VectorXf bias;
  static Linear from(const formats::StateDict& sd, const std::string& name, int in, int out);
  RowMatrixF operator()(const RowMatrixF& x) const;  // rows are batch elements
};

struct HandHeadOutput {
  RowMatrixF feature_1024;               // after fc1+ReLU and feat_encoder+ReLU
  std::vector<RowMatrixF> iter_params;   // estimate after each of the 3 iterations
  RowMatrixF output;                     // (B, 61)
};

struct HandHead {
  Linear fc1, feat, regressor;
  static HandHead from(const formats::StateDict& sd);
  HandHeadOutput operator()(const RowMatrixF& feature_2048, const RowMatrixF& mean_params) const;
};

// Mean hand parameters (B rows): s = 5, t = 0, rotation 0, fingers = mean_pose[3:48], betas 0.
RowMatrixF hand_mean_params(const std::vector<float>& mean_pose48, int batch);
// mean_pose from FrankMocap's mean_mano_params.pkl (a pickled dict holding the array `mean_pose`).
std::vector<float> read_hand_mean_pose(const std::string& path);

struct BodyHeadOutput {
  std::vector<RowMatrixF> iter_pose6d, iter_shape, iter_cam;
  RowMatrixF pose6d;                          // (B, 144)
  std::vector<Eigen::Matrix3f> rotmat;        // B*24, row-major by body then joint
  RowMatrixF betas, camera;                   // (B, 10), (B, 3)
  RowMatrixF axis_angle_72;                   // (B, 72)
  RowMatrixF smplx_global_orient, smplx_body_pose;  // (B, 3), (B, 63)
};

struct BodyHead {
  Linear fc1, fc2, decpose, decshape, deccam;
  Eigen::RowVectorXf init_pose, init_shape, init_cam;
  static BodyHead from(const formats::StateDict& sd);
  BodyHeadOutput operator()(const RowMatrixF& feature_2048) const;
};

}  // namespace vkm::models
