#include "host/animation/animated_body.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "smplx/forward.hpp"

namespace vkm::host::animation {
namespace {

// One body's SMPL-X inputs from the pipeline's parameters.
smplx::Params<double> smplx_params(const smplx::Model& model, const BodyParams& p) {
  smplx::Params<double> s = smplx::Params<double>::zeros(1, model.num_betas(), model.num_expression(), 45);
  set_smplx_row(s, 0, p);
  return s;
}

RestBody rest_body(const smplx::Model& model, const BodyParams& shape) {
  RestBody rest;
  rest.parents = model.parents;
  rest.faces = model.faces;
  // Every rotation the identity (flat hands): the joints where the shape puts them.
  smplx::Params<double> p = smplx::Params<double>::zeros(1, model.num_betas(), model.num_expression(), 45);
  p.betas.row(0) = smplx_params(model, shape).betas.row(0);
  smplx::ForwardOptions o = smplx_forward_options(false);
  o.flat_hand_mean = true;
  const smplx::Output<double> out = smplx::forward(model, p, o);
  rest.joints = out.joints[0].topRows(smplx::kJoints);
  rest.vertices = out.v_shaped[0].cast<float>();

  const int V = model.num_vertices;
  rest.skin_joints.setZero(V, RestBody::kInfluences);
  rest.skin_weights.setZero(V, RestBody::kInfluences);
  int most = 0;
  std::vector<std::pair<double, int>> influence;
  for (int v = 0; v < V; ++v) {
    influence.clear();
    for (smplx::Model::Sparse::InnerIterator it(model.weights, v); it; ++it)
      if (it.value() > 0) influence.emplace_back(it.value(), int(it.col()));
    if (influence.empty()) throw std::runtime_error("the body model has a vertex (" + std::to_string(v) + ") with no skinning weight");
    std::sort(influence.begin(), influence.end(), [](auto& a, auto& b) { return a.first > b.first; });
    const int n = std::min<int>(int(influence.size()), RestBody::kInfluences);
    most = std::max(most, n);
    double sum = 0;
    for (int k = 0; k < n; ++k) sum += influence[std::size_t(k)].first;
    float total = 0;
    for (int k = 1; k < n; ++k) {
      rest.skin_joints(v, k) = influence[std::size_t(k)].second;
      rest.skin_weights(v, k) = float(influence[std::size_t(k)].first / sum);
      total += rest.skin_weights(v, k);
    }
    // The largest takes the rounding, so each vertex's weights sum to 1 in float.
    rest.skin_joints(v, 0) = influence[0].second;
    rest.skin_weights(v, 0) = 1.0f - total;
  }
  rest.influences = most <= 4 ? 4 : RestBody::kInfluences;

  for (int k = 0; k < std::min(model.num_expression(), 10); ++k) {
    Eigen::MatrixXf offsets(V, 3);
    for (int v = 0; v < V; ++v)
      for (int c = 0; c < 3; ++c) offsets(v, c) = float(model.exprdirs(v * 3 + c, k));
    rest.expression_offsets.push_back(std::move(offsets));
  }
  return rest;
}

// The track's first frame posed by `model` must give the joints the run wrote.
void check_model(const smplx::Model& model, const TrackMotion& track) {
  const TrackFrame& f = track.frames.front();
  const bool contour = f.joints_3d.rows() == 135;
  if (f.joints_3d.rows() != 118 && !contour)
    throw std::runtime_error("person " + std::to_string(track.person_id) + ": joints_3d has " +
                             std::to_string(f.joints_3d.rows()) + " joints (118 or 135 expected)");
  const smplx::Output<double> out = smplx::forward(model, smplx_params(model, f.params), smplx_forward_options(contour));
  const std::vector<int> map = smplx::openpose_joint_map(contour);
  double worst = 0;
  for (std::size_t k = 0; k < map.size(); ++k)
    worst = std::max(worst, (out.joints[0].row(map[k]) - f.joints_3d.row(Eigen::Index(k))).norm());
  if (worst > 1e-3)
    throw std::runtime_error("person " + std::to_string(track.person_id) + ": the body model does not give the " +
                             "run's joints (" + std::to_string(worst * 1000) +
                             " mm apart): give the --smplx model the run used");
}

}  // namespace

Eigen::Matrix3d camera_to_export() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

AnimatedBody animate_track(const smplx::Model& model, const TrackMotion& track, double fps) {
  if (track.frames.empty()) throw std::runtime_error("person " + std::to_string(track.person_id) + ": no frames");
  check_model(model, track);
  AnimatedBody body;
  body.person_id = track.person_id;
  body.fps = fps;
  BodyParams shape = track.frames.front().params;
  shape.betas.setZero();
  for (const TrackFrame& f : track.frames) shape.betas += f.params.betas / float(track.frames.size());
  body.rest = rest_body(model, shape);

  const Eigen::Matrix3d E = camera_to_export();
  for (const TrackFrame& f : track.frames) {
    PoseKey key;
    key.frame = f.frame;
    const Eigen::VectorXd pose = smplx::full_pose(model, smplx_params(model, f.params), 0, smplx_forward_options(false));
    for (int j = 0; j < smplx::kJoints; ++j) {
      Eigen::Matrix3d R = smplx::rodrigues<double>(pose.segment<3>(3 * j));
      if (j == smplx::kPelvis) R = E * R;
      key.local[std::size_t(j)] = Eigen::Quaterniond(R).normalized();
    }
    key.root_position = E * (body.rest.joints.row(smplx::kPelvis).transpose() + f.transl);
    key.expression = f.params.expression.head(Eigen::Index(body.rest.expression_offsets.size())).cast<double>();
    if (key.expression.size() && key.expression.cwiseAbs().maxCoeff() > 1e-6) body.animates_expression = true;
    body.keys.push_back(std::move(key));
  }
  return body;
}

Eigen::Matrix<double, smplx::kJoints, 3> posed_joints(const RestBody& rest, const PoseKey& key) {
  Eigen::Matrix<double, smplx::kJoints, 3> world;
  std::array<Eigen::Quaterniond, smplx::kJoints> global;
  for (int j = 0; j < smplx::kJoints; ++j) {  // parents come before children in SMPL-X's order
    const int p = rest.parents[std::size_t(j)];
    if (p < 0) {
      global[std::size_t(j)] = key.local[std::size_t(j)];
      world.row(j) = key.root_position.transpose();
    } else {
      global[std::size_t(j)] = global[std::size_t(p)] * key.local[std::size_t(j)];
      world.row(j) = world.row(p) + (global[std::size_t(p)] * (rest.joints.row(j) - rest.joints.row(p)).transpose()).transpose();
    }
  }
  return world;
}

}  // namespace vkm::host::animation
