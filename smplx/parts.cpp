#include "smplx/parts.hpp"

#include <algorithm>
#include <numeric>

#include "models/formats/npz.hpp"

namespace vkm::smplx {
namespace {

// Total skinning weight of each vertex on a set of joints.
std::vector<double> weight_on(const Model& m, const std::vector<int>& joints) {
  std::vector<double> score(m.num_vertices, 0.0);
  Model::Matrix w = Model::Matrix(m.weights);
  for (int v = 0; v < m.num_vertices; ++v)
    for (int j : joints) score[v] += w(v, j);
  return score;
}

}  // namespace

SubMesh sub_mesh(const Model& m, std::vector<int> vertices) {
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  std::vector<int> local(m.num_vertices, -1);
  for (int i = 0; i < int(vertices.size()); ++i) local[vertices[i]] = i;
  std::vector<std::array<int, 3>> faces;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    std::array<int, 3> t{local[m.faces(f, 0)], local[m.faces(f, 1)], local[m.faces(f, 2)]};
    if (t[0] >= 0 && t[1] >= 0 && t[2] >= 0) faces.push_back(t);
  }
  SubMesh s;
  s.vertices = std::move(vertices);
  s.faces.resize(Eigen::Index(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) s.faces(Eigen::Index(f), k) = faces[f][k];
  return s;
}

HandPart hand_part(const Model& m, Side side, const std::string& vertex_ids) {
  const bool left = side == Side::left;
  const int wrist = left ? kLeftWrist : kRightWrist, first = left ? kLeftHandFirst : kRightHandFirst;
  std::vector<int> ids;
  if (!vertex_ids.empty()) {
    formats::NpzFile file = formats::read_npz(vertex_ids);
    const std::string key = left ? "left_hand" : "right_hand";
    auto it = file.find(key);
    if (it == file.end()) throw formats::FormatError(vertex_ids + ": missing key '" + key + "'");
    for (double v : it->second.values) {
      if (v < 0 || v >= m.num_vertices || v != double(int(v)))
        throw formats::FormatError(vertex_ids + ": key '" + key + "': vertex index out of range");
      ids.push_back(int(v));
    }
  } else {
    // The 778 vertices most driven by the wrist and finger joints (ties: nearer the wrist first).
    std::vector<int> joints = {wrist};
    for (int j = 0; j < 15; ++j) joints.push_back(first + j);
    std::vector<double> score = weight_on(m, joints);
    const Eigen::RowVector3d w = (m.joint_regressor * m.v_template).row(wrist);
    std::vector<double> distance(m.num_vertices);
    for (int v = 0; v < m.num_vertices; ++v) distance[v] = (m.v_template.row(v) - w).norm();
    std::vector<int> order(m.num_vertices);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return score[a] != score[b] ? score[a] > score[b] : distance[a] < distance[b];
    });
    ids.assign(order.begin(), order.begin() + std::min(kHandVertices, m.num_vertices));
  }
  HandPart hand;
  static_cast<SubMesh&>(hand) = sub_mesh(m, ids);
  hand.joint_rows[0] = wrist;
  for (int j = 0; j < 15; ++j) hand.joint_rows[1 + j] = first + j;
  const int tips = left ? 66 : 71;  // thumb, index, middle, ring, pinky tip vertices in the joint output
  for (int t = 0; t < 5; ++t) hand.joint_rows[16 + t] = tips + t;
  return hand;
}

SubMesh face_part(const Model& m) {
  // Vertices driven mostly by the head, jaw and eyes, in front of the head joint in the rest pose.
  std::vector<double> score = weight_on(m, {kHead, kJaw, kLeftEye, kRightEye});
  Model::Matrix rest_joints = m.joint_regressor * m.v_template;
  const Eigen::RowVector3d head = rest_joints.row(kHead), neck = rest_joints.row(kNeck);
  std::vector<int> ids;
  for (int v = 0; v < m.num_vertices; ++v) {
    Eigen::RowVector3d p = m.v_template.row(v);
    if (score[v] > 0.5 && p.z() > head.z() + 0.02 && p.y() > neck.y()) ids.push_back(v);
  }
  return sub_mesh(m, ids);
}

}  // namespace vkm::smplx
