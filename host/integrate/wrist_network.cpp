#include "host/integrate/wrist_network.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "models/formats/npz.hpp"
#include "models/rotations.hpp"

namespace vkm::host::integrate {
namespace {

const Eigen::Matrix3f& upright() {  // R_c: the global orientation of an upright body facing the camera
  static const Eigen::Matrix3f r = Eigen::Vector3f(1, -1, -1).asDiagonal();
  return r;
}

// A turn by pi about the camera's vertical (y) axis: image x negated under weak perspective.
const Eigen::Matrix3f& turn() {
  static const Eigen::Matrix3f r = Eigen::Vector3f(-1, 1, -1).asDiagonal();
  return r;
}

// The network's view of an arm: facing the camera, a right arm, its shoulder relative to R_c.
ArmPose to_view(const ArmPose& arm, const ArmView& v) {
  ArmPose a = v.side == smplx::Side::left ? mirror(arm) : arm;
  Eigen::Matrix3f shoulder = models::axis_angle_to_matrix(a.shoulder_global);
  if (v.facing_away) shoulder = turn() * shoulder;
  a.shoulder_global = models::matrix_to_axis_angle(upright().transpose() * shoulder);
  return a;
}

ArmPose from_view(const ArmPose& view, const ArmView& v) {
  ArmPose a = view;
  Eigen::Matrix3f shoulder = upright() * models::axis_angle_to_matrix(view.shoulder_global);
  if (v.facing_away) shoulder = turn() * shoulder;  // its own inverse
  a.shoulder_global = models::matrix_to_axis_angle(shoulder);
  return v.side == smplx::Side::left ? mirror(a) : a;
}

// The axis-angle of rotation r nearest to `near` among its equivalents (the
// angle shifted by whole turns): a change between two arms near half a turn
// from the view's reference stays small instead of jumping across the wrap.
Eigen::Vector3f nearest_equivalent(const Eigen::Vector3f& r, const Eigen::Vector3f& near) {
  const float angle = r.norm();
  if (angle < 1e-6f) return r;
  const Eigen::Vector3f turn = r * (float(2 * M_PI) / angle);
  Eigen::Vector3f best = r;
  for (int k : {-1, 1}) {
    const Eigen::Vector3f c = r + float(k) * turn;
    if ((c - near).squaredNorm() < (best - near).squaredNorm()) best = c;
  }
  return best;
}

models::MlpWeights checked(models::MlpWeights w, const std::string& where) {
  if (w.inputs() != 8 || w.outputs() != 6)
    throw std::runtime_error(where + ": not a wrist network (it takes " + std::to_string(w.inputs()) + " inputs and gives " +
                             std::to_string(w.outputs()) + " outputs; the wrist network is 8 -> 6)");
  return w;
}

models::MlpWeights load_weights(const std::string& path) {
  if (path.empty() || !std::filesystem::is_regular_file(path))
    throw std::runtime_error((path.empty() ? std::string("(none given)") : path) +
                             ": no wrist network weights; `vkmocap wrist train --smplx MODEL --out FILE` makes them "
                             "(setup makes data/wrist_default.npz for the default model)");
  return checked(models::MlpWeights::load(path), path);
}

}  // namespace

ArmView arm_view(const BodyParams& body, smplx::Side side) {
  // The body's forward axis (model +z) in the camera frame (z away from the camera).
  const Eigen::Vector3f forward = models::axis_angle_to_matrix(body.global_orient) * Eigen::Vector3f::UnitZ();
  return {side, forward.z() > 0};
}

WristInput encode_arm(const ArmPose& arm, const Eigen::Vector2d& d, const ArmView& v) {
  const ArmPose a = to_view(arm, v);
  // Mirroring and turning each negate image x.
  const bool flip_x = (v.side == smplx::Side::left) != v.facing_away;
  WristInput x;
  x << a.shoulder_global, a.elbow_local, float(flip_x ? -d.x() : d.x()), float(d.y());
  return x;
}

ArmPose decode_arm(const ArmPose& input_arm, const WristOutput& output, const ArmView& v) {
  ArmPose view = to_view(input_arm, v);
  view.shoulder_global += output.head<3>();
  view.elbow_local += output.tail<3>();
  return from_view(view, v);
}

WristOutput arm_change(const ArmPose& from, const ArmPose& to, const ArmView& v) {
  const ArmPose a = to_view(from, v), b = to_view(to, v);
  WristOutput y;
  const Eigen::Vector3f shoulder = nearest_equivalent(b.shoulder_global, a.shoulder_global) - a.shoulder_global;
  const Eigen::Vector3f elbow = nearest_equivalent(b.elbow_local, a.elbow_local) - a.elbow_local;
  y.head<3>() = shoulder;
  y.tail<3>() = elbow;
  return y;
}

WristNetwork::WristNetwork(Context& ctx, const smplx::Model& model, const std::string& path)
    : WristNetwork(ctx, model, load_weights(path)) {}

WristNetwork::WristNetwork(Context& ctx, const smplx::Model& model, const models::MlpWeights& weights)
    : arms_(model), mlp_(ctx, checked(weights, "wrist network")) {}

Eigen::Vector2d WristNetwork::direction(const WristQuery& q) const {
  const double length = q.camera[0] * arms_.arm_length(q.params, q.side);
  return (q.target - arms_.wrist(q.params, q.camera, q.side)) / std::max(length, 1e-9);
}

std::vector<BodyParams> WristNetwork::apply(const std::vector<WristQuery>& queries) {
  models::MatrixRF x(Eigen::Index(queries.size()), 8);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const WristQuery& q = queries[i];
    x.row(Eigen::Index(i)) = encode_arm(arm_of(q.params, q.side), direction(q), arm_view(q.params, q.side)).transpose();
  }
  const models::MatrixRF y = mlp_.run(x);
  std::vector<BodyParams> out;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const WristQuery& q = queries[i];
    const ArmPose arm = decode_arm(arm_of(q.params, q.side), y.row(Eigen::Index(i)).transpose(), arm_view(q.params, q.side));
    out.push_back(with_arm(q.params, q.side, arm, hand_global(q.params, q.side)));
  }
  return out;
}

}  // namespace vkm::host::integrate
