#include "host/fit/rig.hpp"

#include <algorithm>

#include "smplx/forward.hpp"
#include "smplx/parts.hpp"

namespace vkm::host::fit {

Rig::Rig(const smplx::Model& m) {
  Rig& r = *this;
  for (int j = 0; j < kJoints; ++j) r.parents[j] = m.parents[j];
  const int nb = std::min(kBetas, m.num_betas());
  const Eigen::MatrixXd J = m.joint_regressor * m.v_template;  // 55 x 3
  const int ne = std::min(kExpressions, m.num_expression());
  r.joint_dirs.setZero();
  r.joint_expression_dirs.setZero();
  for (int j = 0; j < kJoints; ++j)
    for (int c = 0; c < 3; ++c) {
      r.joints0[j * 3 + c] = J(j, c);
      for (int b = 0; b < nb; ++b) {
        double s = 0;
        for (smplx::Model::Sparse::InnerIterator it(m.joint_regressor, j); it; ++it)
          s += it.value() * m.shapedirs(it.col() * 3 + c, b);
        r.joint_dirs(j * 3 + c, b) = s;
      }
      for (int e = 0; e < ne; ++e) {
        double s = 0;
        for (smplx::Model::Sparse::InnerIterator it(m.joint_regressor, j); it; ++it)
          s += it.value() * m.exprdirs(it.col() * 3 + c, e);
        r.joint_expression_dirs(j * 3 + c, e) = s;
      }
    }
  r.hand_mean_left = m.hands_mean_left, r.hand_mean_right = m.hands_mean_right;
  const std::vector<int> rows = smplx::openpose_joint_map(false);
  for (int k = 0; k < kPoints; ++k) {
    const int row = rows[k];
    Rig::Point& p = r.points[k];
    if (row < kJoints) {
      p.joint = row;
    } else if (row < kJoints + int(smplx::kExtraJointVertices.size())) {
      p.vertex = r.add_vertex(m, smplx::kExtraJointVertices[row - kJoints]);
    } else {
      const int l = row - kJoints - int(smplx::kExtraJointVertices.size());
      std::vector<int> corners;
      std::vector<double> bary;
      for (int i = 0; i < 3; ++i) corners.push_back(m.faces(m.landmark_faces[l], i)), bary.push_back(m.landmark_bary(l, i));
      p.vertex = r.add_point(m, corners, bary);
    }
  }
  for (int side = 0; side < 2; ++side) {
    const smplx::HandPart hand = smplx::hand_part(m, side == 0 ? smplx::Side::left : smplx::Side::right);
    for (int i = 0; i < kHandSamples; ++i) r.hand_samples[side][i] = r.add_vertex(m, hand.vertices[i * kHandSampleStep]);
  }
}

int Rig::add_point(const smplx::Model& m, const std::vector<int>& corners, const std::vector<double>& bary) {
  Vertex x;
  const int nb = std::min(kBetas, m.num_betas()), ne = std::min(kExpressions, m.num_expression());
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const int v = corners[i];
    std::vector<std::pair<int, double>> weights;
    for (smplx::Model::Sparse::InnerIterator it(m.weights, v); it; ++it) weights.emplace_back(int(it.col()), it.value());
    std::sort(weights.begin(), weights.end(), [](auto& a, auto& b) { return a.second > b.second; });
    if (weights.size() > 4) weights.resize(4);
    double total = 0;
    for (auto& w : weights) total += w.second;
    Eigen::Matrix<double, 3, kBetas> dirs = Eigen::Matrix<double, 3, kBetas>::Zero();
    for (int c = 0; c < 3; ++c) dirs.row(c).head(nb) = m.shapedirs.row(v * 3 + c).head(nb);
    Eigen::Matrix<double, 3, kExpressions> expression = Eigen::Matrix<double, 3, kExpressions>::Zero();
    for (int c = 0; c < 3; ++c) expression.row(c).head(ne) = m.exprdirs.row(v * 3 + c).head(ne);
    const Vec3 rest = m.v_template.row(v).transpose();
    for (auto [j, w] : weights) {
      const double weight = bary[i] * w / total;
      auto e = std::find_if(x.entries.begin(), x.entries.end(), [&](const Entry& e) { return e.joint == j; });
      if (e == x.entries.end()) {
        x.entries.push_back({j, 0, Vec3::Zero(), Eigen::Matrix<double, 3, kBetas>::Zero(),
                             Eigen::Matrix<double, 3, kExpressions>::Zero()});
        e = x.entries.end() - 1;
      }
      e->w += weight, e->rest += weight * rest, e->dirs += weight * dirs, e->expression_dirs += weight * expression;
    }
  }
  vertices.push_back(std::move(x));
  return int(vertices.size()) - 1;
}

std::array<bool, kJoints> Rig::joints_for(const std::vector<int>& point_ids, const std::vector<int>& vertex_ids) const {
  std::array<bool, kJoints> need{};
  auto mark = [&](int j) {
    for (; j >= 0 && !need[j]; j = parents[j]) need[j] = true;
  };
  for (int k : point_ids) {
    if (points[k].joint >= 0) mark(points[k].joint);
    else for (const Entry& e : vertices[points[k].vertex].entries) mark(e.joint);
  }
  for (int v : vertex_ids)
    for (const Entry& e : vertices[v].entries) mark(e.joint);
  return need;
}

}  // namespace vkm::host::fit
