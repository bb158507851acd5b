#pragma once
// The SMPL-X body model's data, loaded from the official .npz layout
// (v1.0: 20 shapedirs columns, v1.1/2020: 400 = 300 shape + 100 expression).
// Held in double or float; the loader validates every key it uses.
#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <array>
#include <string>
#include <vector>

namespace vkm::smplx {

constexpr int kJoints = 55;         // pelvis .. right_thumb3
constexpr int kBodyJoints = 21;     // body_pose joints 1..21
constexpr int kHandJoints = 15;     // per hand
constexpr int kPoseFeatures = (kJoints - 1) * 9;  // 486 pose-corrective inputs
constexpr int kStaticLandmarks = 51;
constexpr int kContourLandmarks = 17;
constexpr int kContourRows = 79;

// Joint indices used by integration and the contour choice.
enum Joint : int {
  kPelvis = 0, kLeftHip = 1, kRightHip = 2, kSpine1 = 3, kLeftKnee = 4, kRightKnee = 5, kSpine2 = 6,
  kLeftAnkle = 7, kRightAnkle = 8, kSpine3 = 9, kLeftFoot = 10, kRightFoot = 11, kNeck = 12,
  kLeftCollar = 13, kRightCollar = 14, kHead = 15, kLeftShoulder = 16, kRightShoulder = 17,
  kLeftElbow = 18, kRightElbow = 19, kLeftWrist = 20, kRightWrist = 21, kJaw = 22, kLeftEye = 23,
  kRightEye = 24, kLeftHandFirst = 25, kRightHandFirst = 40,
};

// The 21 mesh vertices appended as joints 55..75 (nose, eyes, ears, toes,
// heels, fingertips), the smplx package's defaults for SMPL-X.
extern const std::array<int, 21> kExtraJointVertices;

struct ModelOptions {
  int num_betas = 10;
  int num_expression = 10;
};

template <class S>
struct ModelData {
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Sparse = Eigen::SparseMatrix<S, Eigen::RowMajor>;

  int num_vertices = 0;
  Matrix v_template;                                           // V x 3
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces;  // F x 3
  Sparse joint_regressor;                                       // 55 x V
  Sparse weights;                                               // V x 55 skinning weights
  std::array<int, kJoints> parents{};                           // parent of each joint; -1 for the root
  Matrix shapedirs;                                             // 3V x num_betas (row v*3+c)
  Matrix exprdirs;                                              // 3V x num_expression
  Matrix posedirs;                                              // 3V x 486
  Matrix hands_components_left, hands_components_right;         // 45 x 45, one component per row
  Eigen::Matrix<S, Eigen::Dynamic, 1> hands_mean_left, hands_mean_right;  // 45
  std::vector<int> landmark_faces;                              // 51
  Matrix landmark_bary;                                         // 51 x 3
  std::vector<int> contour_faces;                               // 79 x 17, row-major
  Matrix contour_bary;                                          // (79*17) x 3

  int num_betas() const { return int(shapedirs.cols()); }
  int num_expression() const { return int(exprdirs.cols()); }
  bool has_contour() const { return !contour_faces.empty(); }

  template <class T>
  ModelData<T> cast() const;
};

using Model = ModelData<double>;

// Loads an SMPL-X .npz. Throws formats::FormatError naming the file, key and problem.
Model load_model(const std::string& path, const ModelOptions& options = {});

template <class S>
template <class T>
ModelData<T> ModelData<S>::cast() const {
  ModelData<T> m;
  m.num_vertices = num_vertices;
  m.v_template = v_template.template cast<T>();
  m.faces = faces;
  m.joint_regressor = joint_regressor.template cast<T>();
  m.weights = weights.template cast<T>();
  m.parents = parents;
  m.shapedirs = shapedirs.template cast<T>();
  m.exprdirs = exprdirs.template cast<T>();
  m.posedirs = posedirs.template cast<T>();
  m.hands_components_left = hands_components_left.template cast<T>();
  m.hands_components_right = hands_components_right.template cast<T>();
  m.hands_mean_left = hands_mean_left.template cast<T>();
  m.hands_mean_right = hands_mean_right.template cast<T>();
  m.landmark_faces = landmark_faces;
  m.landmark_bary = landmark_bary.template cast<T>();
  m.contour_faces = contour_faces;
  m.contour_bary = contour_bary.template cast<T>();
  return m;
}

}  // namespace vkm::smplx
