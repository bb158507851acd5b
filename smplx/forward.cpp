#include "smplx/forward.hpp"

#include <cmath>
#include <stdexcept>

namespace vkm::smplx {
namespace {

template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Mat4 = Eigen::Matrix<S, 4, 4>;

template <class S>
void require_shape(const RowMatrix<S>& m, int rows, int cols, const char* name) {
  if (m.rows() != rows || m.cols() != cols)
    throw std::invalid_argument(std::string("SMPL-X input '") + name + "' has shape (" + std::to_string(m.rows()) +
                                ", " + std::to_string(m.cols()) + "), expected (" + std::to_string(rows) + ", " +
                                std::to_string(cols) + ")");
}

// Shaped mesh: template + shape and expression blend shapes (item 6).
template <class S>
RowMatrix<S> blend_shapes(const ModelData<S>& m, const RowMatrix<S>& betas, const RowMatrix<S>& expr, int b,
                          bool with_expression) {
  Eigen::Matrix<S, Eigen::Dynamic, 1> offsets = m.shapedirs * betas.row(b).transpose();
  if (with_expression) offsets += m.exprdirs * expr.row(b).transpose();
  RowMatrix<S> v = m.v_template;
  v += Eigen::Map<RowMatrix<S>>(offsets.data(), m.num_vertices, 3);
  return v;
}

// Rigid transforms along the kinematic tree (item 10): world transforms of
// the joints, and the posed joint positions.
template <class S>
std::vector<Mat4<S>> world_transforms(const ModelData<S>& m, const std::vector<Mat3<S>>& R,
                                      const RowMatrix<S>& rest_joints) {
  std::vector<Mat4<S>> world(kJoints);
  for (int j = 0; j < kJoints; ++j) {
    Mat4<S> local = Mat4<S>::Identity();
    local.template topLeftCorner<3, 3>() = R[j];
    Vec3<S> t = rest_joints.row(j).transpose();
    if (m.parents[j] >= 0) t -= rest_joints.row(m.parents[j]).transpose();
    local.template topRightCorner<3, 1>() = t;
    world[j] = m.parents[j] >= 0 ? Mat4<S>(world[m.parents[j]] * local) : local;
  }
  return world;
}

template <class S>
Vec3<S> barycentric(const ModelData<S>& m, const RowMatrix<S>& verts, int face, const S* bary) {
  Vec3<S> p = Vec3<S>::Zero();
  for (int k = 0; k < 3; ++k) p += bary[k] * verts.row(m.faces(face, k)).transpose();
  return p;
}

}  // namespace

template <class S>
Params<S> Params<S>::zeros(int batch, int num_betas, int num_expression, int hand_dims) {
  Params p;
  p.betas = RowMatrix<S>::Zero(batch, num_betas);
  p.expression = RowMatrix<S>::Zero(batch, num_expression);
  p.global_orient = RowMatrix<S>::Zero(batch, 3);
  p.body_pose = RowMatrix<S>::Zero(batch, 63);
  p.left_hand_pose = RowMatrix<S>::Zero(batch, hand_dims);
  p.right_hand_pose = RowMatrix<S>::Zero(batch, hand_dims);
  p.jaw_pose = p.leye_pose = p.reye_pose = p.transl = RowMatrix<S>::Zero(batch, 3);
  return p;
}

template <class S>
Mat3<S> rodrigues(const Vec3<S>& r) {
  // Upstream's detail (item 8): the angle is |r + 1e-8| and the axis r / angle.
  const S angle = (r + Vec3<S>::Constant(S(1e-8))).norm();
  const Vec3<S> axis = r / angle;
  Mat3<S> K;
  K << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
  return Mat3<S>::Identity() + std::sin(angle) * K + (S(1) - std::cos(angle)) * K * K;
}

template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> full_pose(const ModelData<S>& m, const Params<S>& p, int b,
                                              const ForwardOptions& o) {
  auto hand = [&](const RowMatrix<S>& input, const RowMatrix<S>& components,
                  const Eigen::Matrix<S, Eigen::Dynamic, 1>& mean) {
    Eigen::Matrix<S, Eigen::Dynamic, 1> h =
        o.use_pca ? Eigen::Matrix<S, Eigen::Dynamic, 1>(components.topRows(o.num_pca_comps).transpose() *
                                                        input.row(b).transpose())
                  : Eigen::Matrix<S, Eigen::Dynamic, 1>(input.row(b).transpose());
    if (!o.flat_hand_mean) h += mean;  // added with or without PCA (item 5)
    return h;
  };
  Eigen::Matrix<S, Eigen::Dynamic, 1> pose(kJoints * 3);
  pose << p.global_orient.row(b).transpose(), p.body_pose.row(b).transpose(), p.jaw_pose.row(b).transpose(),
      p.leye_pose.row(b).transpose(), p.reye_pose.row(b).transpose(),
      hand(p.left_hand_pose, m.hands_components_left, m.hands_mean_left),
      hand(p.right_hand_pose, m.hands_components_right, m.hands_mean_right);
  return pose;
}

template <class S>
int contour_row(const std::vector<Mat3<S>>& R) {
  // Neck's world rotation through root, spine1..3, neck (item 13).
  Mat3<S> M = R[kPelvis] * R[kSpine1] * R[kSpine2] * R[kSpine3] * R[kNeck];
  double angle = std::atan2(double(M(2, 0)), std::sqrt(double(M(0, 0) * M(0, 0) + M(1, 0) * M(1, 0)))) * 180.0 / M_PI;
  angle = std::min(angle, 39.0);
  int n = int(std::nearbyint(angle));  // ties to even, as numpy/torch round
  if (n >= 0) return n;
  if (n >= -39) return 39 - n;
  return 78;
}

template <class S>
Output<S> forward(const ModelData<S>& m, const Params<S>& p, const ForwardOptions& o) {
  const int B = p.batch();
  const int hand_dims = o.use_pca ? o.num_pca_comps : 45;
  if (o.use_pca && (o.num_pca_comps < 1 || o.num_pca_comps > 45))
    throw std::invalid_argument("num_pca_comps must be in 1..45");
  if (o.use_face_contour && !m.has_contour())
    throw std::invalid_argument("use_face_contour needs the dynamic landmark tables in the model file");
  require_shape(p.betas, B, m.num_betas(), "betas");
  require_shape(p.expression, B, m.num_expression(), "expression");
  require_shape(p.body_pose, B, 63, "body_pose");
  require_shape(p.left_hand_pose, B, hand_dims, "left_hand_pose");
  require_shape(p.right_hand_pose, B, hand_dims, "right_hand_pose");
  for (auto [x, name] : {std::pair{&p.jaw_pose, "jaw_pose"}, {&p.leye_pose, "leye_pose"},
                         {&p.reye_pose, "reye_pose"}, {&p.transl, "transl"}})
    require_shape(*x, B, 3, name);

  const int V = m.num_vertices;
  Output<S> out;
  out.full_pose.resize(B, kJoints * 3);
  for (int b = 0; b < B; ++b) {
    const Eigen::Matrix<S, Eigen::Dynamic, 1> pose = full_pose(m, p, b, o);
    out.full_pose.row(b) = pose.transpose();

    // 1. Blend shapes, 2. rest joints from the shaped mesh (item 7).
    RowMatrix<S> shaped = blend_shapes(m, p.betas, p.expression, b, true);
    RowMatrix<S> rest_joints = m.joint_regressor * shaped;
    out.v_shaped.push_back(blend_shapes(m, p.betas, p.expression, b, false));

    // 3. Rotations and pose correctives from (R - I) of joints 1..54 (item 9).
    std::vector<Mat3<S>> R(kJoints);
    Eigen::Matrix<S, kPoseFeatures, 1> features;
    for (int j = 0; j < kJoints; ++j) {
      R[j] = rodrigues<S>(pose.template segment<3>(3 * j));
      if (j == 0) continue;
      Mat3<S> d = R[j] - Mat3<S>::Identity();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) features(9 * (j - 1) + 3 * r + c) = d(r, c);
    }
    Eigen::Matrix<S, Eigen::Dynamic, 1> corrective = m.posedirs * features;
    RowMatrix<S> posed_rest = shaped + Eigen::Map<RowMatrix<S>>(corrective.data(), V, 3);

    // 4. Rigid transforms; relative to the rest pose for skinning (item 10).
    std::vector<Mat4<S>> world = world_transforms(m, R, rest_joints);
    RowMatrix<S> relative(kJoints, 12);  // rows: [R | t - R J] flattened row-major
    for (int j = 0; j < kJoints; ++j) {
      Mat4<S> A = world[j];
      A.template topRightCorner<3, 1>() -= A.template topLeftCorner<3, 3>() * rest_joints.row(j).transpose();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) relative(j, 4 * r + c) = A(r, c);
    }

    // 5. Linear blend skinning (item 11): blend the matrices, then apply.
    RowMatrix<S> blended = m.weights * relative;  // V x 12
    RowMatrix<S> verts(V, 3);
    for (int v = 0; v < V; ++v) {
      Eigen::Map<const Eigen::Matrix<S, 3, 4, Eigen::RowMajor>> T(blended.row(v).data());
      verts.row(v) = (T.template leftCols<3>() * posed_rest.row(v).transpose() + T.col(3)).transpose();
    }

    // 6. Joint rows (item 12): skeleton, vertex joints, landmarks, contour.
    const int rows = kJoints + 21 + kStaticLandmarks + (o.use_face_contour ? kContourLandmarks : 0);
    RowMatrix<S> joints(rows, 3);
    for (int j = 0; j < kJoints; ++j) joints.row(j) = world[j].template topRightCorner<3, 1>().transpose();
    for (int e = 0; e < 21; ++e) joints.row(kJoints + e) = verts.row(kExtraJointVertices[e]);
    for (int l = 0; l < kStaticLandmarks; ++l)
      joints.row(kJoints + 21 + l) =
          barycentric(m, verts, m.landmark_faces[l], m.landmark_bary.row(l).data()).transpose();
    if (o.use_face_contour) {
      const int row = contour_row(R);
      for (int l = 0; l < kContourLandmarks; ++l) {
        const int idx = row * kContourLandmarks + l;
        joints.row(kJoints + 21 + kStaticLandmarks + l) =
            barycentric(m, verts, m.contour_faces[idx], m.contour_bary.row(idx).data()).transpose();
      }
    }

    // 7. Translation last, on everything (item 14).
    verts.rowwise() += p.transl.row(b);
    joints.rowwise() += p.transl.row(b);
    out.vertices.push_back(std::move(verts));
    out.joints.push_back(std::move(joints));
  }
  return out;
}

std::vector<int> openpose_joint_map(bool with_contour) {
  std::vector<int> map = {55, 12, 17, 19, 21, 16, 18, 20, 0,  2,  5,  8,  1,
                          4,  7,  56, 57, 58, 59, 60, 61, 62, 63, 64, 65};  // BODY_25
  const int left_hand[] = {20, 37, 38, 39, 66, 25, 26, 27, 67, 28, 29, 30, 68, 34, 35, 36, 69, 31, 32, 33, 70};
  const int right_hand[] = {21, 52, 53, 54, 71, 40, 41, 42, 72, 43, 44, 45, 73, 49, 50, 51, 74, 46, 47, 48, 75};
  map.insert(map.end(), std::begin(left_hand), std::end(left_hand));
  map.insert(map.end(), std::begin(right_hand), std::end(right_hand));
  const int face_end = kJoints + 21 + kStaticLandmarks + (with_contour ? kContourLandmarks : 0);
  for (int j = kJoints + 21; j < face_end; ++j) map.push_back(j);
  return map;
}

#define VKM_INSTANTIATE(S)                                                                                     \
  template struct Params<S>;                                                                                   \
  template Output<S> forward<S>(const ModelData<S>&, const Params<S>&, const ForwardOptions&);                 \
  template Mat3<S> rodrigues<S>(const Vec3<S>&);                                                               \
  template Eigen::Matrix<S, Eigen::Dynamic, 1> full_pose<S>(const ModelData<S>&, const Params<S>&, int,        \
                                                            const ForwardOptions&);                            \
  template int contour_row<S>(const std::vector<Mat3<S>>&);
VKM_INSTANTIATE(double)
VKM_INSTANTIATE(float)
#undef VKM_INSTANTIATE

}  // namespace vkm::smplx
