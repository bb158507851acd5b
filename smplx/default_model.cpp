#include "smplx/default_model.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "models/formats/npz.hpp"
#include "smplx/default_model/blend_shapes.hpp"
#include "smplx/default_model/skeleton.hpp"
#include "smplx/default_model/surface.hpp"

namespace vkm::smplx {

const char* const kDefaultShapeNames[10] = {"height",      "girth",      "leg length", "arm length",  "shoulder width",
                                            "hip width",   "belly",      "head size",  "chest depth", "torso length"};
const char* const kDefaultExpressionNames[10] = {"jaw open",   "smile",      "pucker",    "mouth wide",
                                                 "brows up",   "cheeks puff", "left smirk", "right smirk",
                                                 "eyes close", "nose wrinkle"};

namespace {

using namespace default_model;

}  // namespace

Model make_default_model() {
  // Resolution: torso and head ring counts are chosen so that the vertex total is exactly 10,475.
  std::vector<TubeSpec> tubes;
  for (int head_rings = 34; head_rings >= 24 && tubes.empty(); --head_rings)
    for (int n = 56; n >= 40 && tubes.empty(); --n) {
      std::vector<TubeSpec> candidate = body_tubes(1, n, head_rings);
      int rest = kVertices - (vertex_count(candidate) - (n + 2));
      if ((rest - 2) % n == 0 && (rest - 2) / n >= 30) tubes = body_tubes((rest - 2) / n, n, head_rings);
    }
  if (tubes.empty() || vertex_count(tubes) != kVertices) throw std::logic_error("default model: no exact resolution");

  Mesh mesh;
  for (const TubeSpec& t : tubes) add_tube(mesh, t);
  // One surface: every tube joined to its parent (head, arms, legs -> torso; feet -> legs; fingers -> arms).
  int torso = 0, head = 1;
  std::map<int, int> arm_of, leg_of;
  for (int t = 0; t < int(mesh.tubes.size()); ++t) {
    if (mesh.tubes[t].part == Part::arm) arm_of[mesh.tubes[t].side] = t;
    if (mesh.tubes[t].part == Part::leg) leg_of[mesh.tubes[t].side] = t;
  }
  for (int t = 1; t < int(mesh.tubes.size()); ++t) {
    const TubeSpec& spec = mesh.tubes[t];
    int parent = spec.part == Part::foot ? leg_of[spec.side] : spec.part == Part::finger ? arm_of[spec.side] : torso;
    bridge(mesh, t, parent);
  }
  // The mouth: remove the faces nearest the lip line (the official mesh is open there too).
  const int to_remove = int(std::count_if(mesh.faces.begin(), mesh.faces.end(), [](auto& f) { return f[0] >= 0; })) - kFaces;
  {
    auto [hf0, hf1] = mesh.tube_faces[head];
    std::vector<std::pair<double, int>> by_distance;
    for (int f = hf0; f < hf1; ++f) {
      if (mesh.faces[f][0] < 0) continue;
      Vec3 c = (mesh.verts[mesh.faces[f][0]].p + mesh.verts[mesh.faces[f][1]].p + mesh.verts[mesh.faces[f][2]].p) / 3;
      if (c.z() < 0.03) continue;
      double dx = std::max(std::abs(c.x()) - 0.018, 0.0), dy = c.y() - 0.611;
      by_distance.push_back({dx * dx + 4 * dy * dy, f});
    }
    std::sort(by_distance.begin(), by_distance.end());
    // Nearest first, but never the last face of a vertex: every vertex stays on the surface.
    std::vector<int> faces_of(mesh.verts.size(), 0);
    for (const auto& f : mesh.faces)
      if (f[0] >= 0)
        for (int v : f) ++faces_of[v];
    int removed = 0;
    for (std::size_t i = 0; i < by_distance.size() && removed < to_remove; ++i) {
      auto& f = mesh.faces[by_distance[i].second];
      if (faces_of[f[0]] < 2 || faces_of[f[1]] < 2 || faces_of[f[2]] < 2) continue;
      for (int v : f) --faces_of[v];
      f = {-1, -1, -1};
      ++removed;
    }
  }
  // Compact the face list, remembering which faces belong to the head.
  std::vector<std::array<int, 3>> faces;
  std::vector<int> head_faces;
  auto [hf0, hf1] = mesh.tube_faces[head];
  for (int f = 0; f < int(mesh.faces.size()); ++f) {
    if (mesh.faces[f][0] < 0) continue;
    if (f >= hf0 && f < hf1) head_faces.push_back(int(faces.size()));
    faces.push_back(mesh.faces[f]);
  }
  mesh.faces = faces;
  if (int(mesh.faces.size()) != kFaces) throw std::logic_error("default model: face count");

  const auto J = rest_joints();
  // Face-local weights: the jaw moves the lower front of the head, the eyes their surroundings.
  std::vector<double> jaw_weight(mesh.verts.size(), 0.0);
  for (std::size_t i = 0; i < mesh.verts.size(); ++i) {
    Vertex& v = mesh.verts[i];
    if (v.part == Part::torso) {
      double collar = smoothstep(std::abs(v.p.x()), 0.075, 0.15) * smoothstep(v.p.y(), 0.36, 0.44);
      if (collar > 0) {
        for (auto& [j, w] : v.weights) w *= 1 - collar;
        v.weights[v.p.x() > 0 ? kLeftCollar : kRightCollar] += collar;
      }
    }
    if (v.part != Part::head) continue;
    double jaw = smoothstep(v.p.z(), -0.02, 0.03) * (1 - smoothstep(v.p.y(), 0.600, 0.622));
    double eye = 0.8 * std::max(gaussian(v.p, J[kLeftEye] + Vec3(0, 0, 0.02), 0.01),
                                gaussian(v.p, J[kRightEye] + Vec3(0, 0, 0.02), 0.01));
    jaw_weight[i] = jaw;
    v.weights.clear();
    v.weights[kHead] = 1 - jaw - eye;
    if (jaw > 0) v.weights[kJaw] = jaw;
    if (eye > 1e-4) v.weights[v.p.x() > 0 ? kLeftEye : kRightEye] = eye;
  }

  // Vertex order: the 21 vertices the smplx package reads as joints get their fixed ids.
  std::vector<int> special(21, -1);
  auto nearest_in = [&](auto predicate, auto score) {
    int best = -1;
    double best_s = 1e18;
    for (int i = 0; i < int(mesh.verts.size()); ++i)
      if (predicate(mesh.verts[i]) && score(mesh.verts[i].p) < best_s) best_s = score(mesh.verts[i].p), best = i;
    return best;
  };
  auto is_head = [](const Vertex& v) { return v.part == Part::head; };
  special[0] = nearest_in(is_head, [](Vec3 p) { return -p.z() + 5 * std::abs(p.y() - 0.655) + 5 * std::abs(p.x()); });
  for (int s : {-1, 1}) {
    special[s < 0 ? 1 : 2] = nearest_in(is_head, [&](Vec3 p) {
      return std::hypot(p.x() - s * 0.032, p.y() - 0.675) - 0.2 * p.z();  // eyes: front of the head
    });
    special[s < 0 ? 3 : 4] = nearest_in(is_head, [&](Vec3 p) { return -s * p.x() + 3 * std::abs(p.y() - 0.665); });
    auto foot = [s](const Vertex& v) { return v.part == Part::foot && v.side == s; };
    const int big = s > 0 ? 5 : 8;  // LBigToe.., RBigToe..
    special[big] = nearest_in(foot, [&](Vec3 p) { return -p.z() + 2 * std::abs(s * p.x() - 0.09) + std::abs(p.y() + 0.95); });
    special[big + 1] = nearest_in(foot, [&](Vec3 p) { return -p.z() + 2 * std::abs(s * p.x() - 0.135) + std::abs(p.y() + 0.95); });
    special[big + 2] = nearest_in(foot, [&](Vec3 p) { return p.z() + 2 * std::abs(p.y() + 0.955); });
  }
  // Fingertips (thumb, index, middle, ring, pinky): the tip pole of each finger tube.
  const int tip_order[5] = {4, 0, 1, 3, 2};  // SMPL-X finger order is index, middle, pinky, ring, thumb
  for (int t = 0; t < int(mesh.tubes.size()); ++t) {
    const TubeSpec& spec = mesh.tubes[t];
    if (spec.part != Part::finger) continue;
    int slot = int(std::find(tip_order, tip_order + 5, spec.finger) - tip_order);
    special[(spec.side > 0 ? 11 : 16) + slot] = mesh.tube_ranges[t].second - 1;
  }
  std::vector<int> new_index(mesh.verts.size(), -1);
  std::vector<bool> taken(mesh.verts.size(), false);
  for (int e = 0; e < 21; ++e) new_index[special[e]] = kExtraJointVertices[e], taken[kExtraJointVertices[e]] = true;
  int next = 0;
  for (int i = 0; i < int(mesh.verts.size()); ++i) {
    if (new_index[i] >= 0) continue;
    while (taken[next]) ++next;
    new_index[i] = next++;
  }
  std::vector<Vertex> verts(mesh.verts.size());
  std::vector<double> jaw_w(mesh.verts.size());
  for (int i = 0; i < int(mesh.verts.size()); ++i) verts[new_index[i]] = mesh.verts[i], jaw_w[new_index[i]] = jaw_weight[i];
  for (auto& f : mesh.faces)
    for (int& v : f) v = new_index[v];
  for (auto& r : mesh.tube_ranges) r = {-1, -1};  // ranges are meaningless after the permutation
  mesh.verts = verts;

  // ---- Assemble the model ----
  Model m;
  const int V = kVertices;
  m.num_vertices = V;
  m.v_template.resize(V, 3);
  for (int v = 0; v < V; ++v) m.v_template.row(v) = mesh.verts[v].p.transpose();
  m.faces.resize(kFaces, 3);
  for (int f = 0; f < kFaces; ++f)
    for (int k = 0; k < 3; ++k) m.faces(f, k) = mesh.faces[f][k];
  const std::array<int, kJoints> parents = {-1, 0,  0,  0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  9,  9,  12, 13, 14, 16,
                                            17, 18, 19, 15, 15, 15, 20, 25, 26, 20, 28, 29, 20, 31, 32, 20, 34, 35, 20,
                                            37, 38, 21, 40, 41, 21, 43, 44, 21, 46, 47, 21, 49, 50, 21, 52, 53};
  m.parents = parents;

  Model::Matrix weights = Model::Matrix::Zero(V, kJoints);
  for (int v = 0; v < V; ++v) {
    double total = 0;
    for (auto [j, w] : mesh.verts[v].weights)
      if (w > 1e-6) weights(v, j) = w, total += w;
    weights.row(v) /= total;
  }
  m.weights = weights.sparseView(0.0, 0.0);

  // Joint regressor: each joint is a convex combination of the vertices around it (inverse-distance weights
  // of the nearest 20 vertices of the parts the joint sits in), corrected so that it reproduces the rest joint.
  Model::Matrix regressor = Model::Matrix::Zero(kJoints, V);
  auto joint_parts = [](int j) -> std::vector<Part> {
    if (j == kHead || j == kJaw || j == kLeftEye || j == kRightEye) return {Part::head};
    if (j == kLeftFoot || j == kRightFoot) return {Part::foot};
    if (j >= kLeftHandFirst) return {Part::finger};
    if (j == kLeftWrist || j == kRightWrist || j == kLeftElbow || j == kRightElbow || j == kLeftShoulder ||
        j == kRightShoulder)
      return {Part::arm};
    if (j == kLeftHip || j == kRightHip || j == kLeftKnee || j == kRightKnee || j == kLeftAnkle || j == kRightAnkle)
      return {Part::leg};
    return {Part::torso};
  };
  for (int j = 0; j < kJoints; ++j) {
    std::vector<std::pair<double, int>> near;
    auto parts = joint_parts(j);
    for (int v = 0; v < V; ++v)
      if (std::find(parts.begin(), parts.end(), mesh.verts[v].part) != parts.end())
        near.push_back({(mesh.verts[v].p - J[j]).norm(), v});
    std::partial_sort(near.begin(), near.begin() + 20, near.end());
    // Weights w_i >= 0, sum 1, with sum w_i p_i as close to J_j as the chosen vertices allow: start from
    // inverse distances and take a few projected gradient steps on |sum w p - J|^2.
    Eigen::VectorXd w(20);
    Eigen::Matrix<double, 3, Eigen::Dynamic> P(3, 20);
    for (int i = 0; i < 20; ++i) w[i] = 1 / (near[i].first + 1e-3), P.col(i) = mesh.verts[near[i].second].p;
    w /= w.sum();
    // Centre the points on the joint: the gradient then scales with the spread, not the distance from the origin.
    Eigen::Matrix<double, 3, Eigen::Dynamic> Q = P.colwise() - J[j];
    const double step = 0.5 / std::max(Q.squaredNorm(), 1e-12);
    for (int it = 0; it < 2000; ++it) {
      Eigen::VectorXd g = Q.transpose() * (Q * w);
      w -= step * (g.array() - g.mean()).matrix();
      w = w.cwiseMax(0.0);
      w /= w.sum();
    }
    for (int i = 0; i < 20; ++i) regressor(j, near[i].second) = w[i];
  }
  m.joint_regressor = regressor.sparseView(0.0, 0.0);

  // Shape and expression directions.
  m.shapedirs.resize(3 * V, 10);
  m.exprdirs.resize(3 * V, 10);
  for (int v = 0; v < V; ++v)
    for (int l = 0; l < 10; ++l) {
      m.shapedirs.block<3, 1>(3 * v, l) = shape_displacement(l, mesh.verts[v]);
      m.exprdirs.block<3, 1>(3 * v, l) =
          mesh.verts[v].part == Part::head ? expression_displacement(l, mesh.verts[v], jaw_w[v]) : Vec3::Zero();
    }

  // Pose correctives: where two bones blend, bending (3 - trace R, i.e. 2(1 - cos angle)) bulges the skin
  // outward by up to 4% of the limb radius per unit, keeping the volume at the joint.
  m.posedirs = Model::Matrix::Zero(3 * V, kPoseFeatures);
  for (int v = 0; v < V; ++v) {
    const Vertex& vert = mesh.verts[v];
    Vec3 radial = vert.p - vert.center;
    if (radial.norm() < 1e-6 || vert.part == Part::head) continue;
    for (auto [j, w] : vert.weights) {
      if (j == 0 || w <= 0 || w >= 1) continue;
      const int parent = parents[j];
      if (!vert.weights.count(parent)) continue;
      double bulge = 4 * w * (1 - w) * 0.04;
      for (int d = 0; d < 3; ++d)  // the diagonal entries of (R_j - I)
        m.posedirs.block<3, 1>(3 * v, 9 * (j - 1) + 4 * d) = -bulge * radial;
    }
  }

  // Hand PCA (left; the right hand mirrors it: y and z of each axis-angle negated).
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(45, 45);
  auto set = [&](int row, int finger, int joint, Vec3 aa) { basis.block<1, 3>(row, 9 * finger + 3 * joint) = aa.transpose(); };
  for (int finger = 0; finger < 4; ++finger)
    for (int joint = 0; joint < 3; ++joint) set(0, finger, joint, {0, 0, -1});  // curl all fingers
  for (int joint = 0; joint < 3; ++joint) set(0, 4, joint, {0, -0.5, -0.3});
  const double spread[4] = {1, 0.3, -1, -0.3};  // index, middle, pinky, ring about the palm normal
  for (int finger = 0; finger < 4; ++finger) set(1, finger, 0, {0, spread[finger], 0});
  for (int joint = 0; joint < 3; ++joint) set(2, 4, joint, {0.6, -0.6, -0.2 * joint});  // thumb opposition
  for (int finger = 0; finger < 4; ++finger)
    for (int joint = 0; joint < 3; ++joint) set(3, finger, joint, {0, 0, finger == 0 ? 0.8 : -0.6});  // point
  for (int finger = 0; finger < 4; ++finger)
    for (int joint = 0; joint < 3; ++joint) set(4, finger, joint, {0, 0, finger >= 2 ? -1.0 : 0.5});  // pinky+ring
  for (int finger = 0; finger < 4; ++finger)
    for (int joint = 1; joint < 3; ++joint) set(5, finger, joint, {0, 0, -1});  // distal curl
  // Complete the six meaningful components to an orthonormal basis (Gram-Schmidt over them, then the unit
  // vectors), so that the meaningful ones stay first.
  std::vector<Eigen::RowVectorXd> rows;
  for (int r = 0; r < 6 + 45 && int(rows.size()) < 45; ++r) {
    Eigen::RowVectorXd x = r < 6 ? Eigen::RowVectorXd(basis.row(r)) : Eigen::RowVectorXd::Unit(45, r - 6);
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& q : rows) x -= x.dot(q) * q;
    if (x.norm() > 1e-6) rows.push_back(x.normalized());
  }
  for (int r = 0; r < 45; ++r) basis.row(r) = rows[r];
  Eigen::VectorXd mean(45);
  for (int finger = 0; finger < 5; ++finger)
    for (int joint = 0; joint < 3; ++joint)
      mean.segment<3>(9 * finger + 3 * joint) = finger < 4 ? Vec3(0, 0, -0.15 - 0.05 * joint) : Vec3(0, -0.1, -0.1);
  Eigen::MatrixXd mirror_aa = Eigen::MatrixXd::Identity(45, 45);
  for (int i = 0; i < 45; ++i)
    if (i % 3 != 0) mirror_aa(i, i) = -1;
  m.hands_components_left = basis;
  m.hands_components_right = basis * mirror_aa;
  m.hands_mean_left = mean;
  m.hands_mean_right = mirror_aa * mean;

  // Face landmarks: the 51 inner points of the 68-point layout, on the head surface.
  const double lmk2d[51][2] = {
      {-0.050, 0.700}, {-0.041, 0.705}, {-0.032, 0.707}, {-0.022, 0.706}, {-0.012, 0.703},  // right brow
      {0.012, 0.703},  {0.022, 0.706},  {0.032, 0.707},  {0.041, 0.705},  {0.050, 0.700},   // left brow
      {0, 0.690},      {0, 0.678},      {0, 0.666},      {0, 0.655},                        // nose bridge
      {-0.016, 0.643}, {-0.008, 0.640}, {0, 0.639},      {0.008, 0.640},  {0.016, 0.643},   // nostrils
      {-0.046, 0.676}, {-0.038, 0.681}, {-0.026, 0.681}, {-0.018, 0.676}, {-0.026, 0.672}, {-0.038, 0.672},
      {0.018, 0.676},  {0.026, 0.681},  {0.038, 0.681},  {0.046, 0.676},  {0.038, 0.672},  {0.026, 0.672},
      {-0.024, 0.612}, {-0.016, 0.618}, {-0.006, 0.620}, {0, 0.619},      {0.006, 0.620},  {0.016, 0.618},
      {0.024, 0.612},  {0.016, 0.605},  {0.006, 0.602},  {0, 0.601},      {-0.006, 0.602}, {-0.016, 0.605},
      {-0.020, 0.612}, {-0.008, 0.614}, {0, 0.614},      {0.008, 0.614},  {0.020, 0.612},  {0.008, 0.609},
      {0, 0.609},      {-0.008, 0.609}};
  m.landmark_bary.resize(kStaticLandmarks, 3);
  for (int l = 0; l < kStaticLandmarks; ++l) {
    const double x = lmk2d[l][0], y = lmk2d[l][1];
    const double angle = std::asin(std::clamp(x / 0.08, -1.0, 1.0));
    Vec3 target = head_surface(mesh, y, Vec3(std::sin(angle), 0, std::cos(angle)));
    target.x() = x;
    auto [face, bary] = surface_point(mesh, head_faces, target);
    m.landmark_faces.push_back(face);
    m.landmark_bary.row(l) = bary.transpose();
  }
  // Contour: for each of the 79 head yaw rows, 17 points from the right ear over the chin to the left ear,
  // shifted around the head with the yaw (row r: r degrees for r < 40, 39 - r for r >= 40).
  m.contour_bary.resize(kContourRows * kContourLandmarks, 3);
  for (int r = 0; r < kContourRows; ++r) {
    const double yaw = r < 40 ? r : 39 - r;
    for (int k = 0; k < kContourLandmarks; ++k) {
      const double theta_k = -80 + 160.0 * k / 16;
      const double theta = (theta_k * (1 - std::abs(yaw) / 150) + 0.5 * yaw) * M_PI / 180;
      const double y = 0.592 + 0.07 * std::pow(std::abs(theta_k) / 80, 1.6);
      Vec3 target = head_surface(mesh, y, Vec3(std::sin(theta), 0, std::cos(theta)));
      auto [face, bary] = surface_point(mesh, head_faces, target);
      m.contour_faces.push_back(face);
      m.contour_bary.row(r * kContourLandmarks + k) = bary.transpose();
    }
  }
  return m;
}

void save_model(const Model& m, const std::string& path) {
  auto dense = [](const Model::Sparse& s) { return Model::Matrix(s); };
  auto entry = [](std::vector<std::size_t> shape, const double* data, std::size_t n, bool f32 = true) {
    return formats::NpzEntry{std::move(shape), std::vector<double>(data, data + n), f32, false};
  };
  auto ints = [](std::vector<std::size_t> shape, std::vector<double> values) {
    return formats::NpzEntry{std::move(shape), std::move(values), false, true};
  };
  const std::size_t V = std::size_t(m.num_vertices);
  std::map<std::string, formats::NpzEntry> a;
  a["v_template"] = entry({V, 3}, m.v_template.data(), V * 3);
  a["f"] = ints({std::size_t(m.faces.rows()), 3}, std::vector<double>(m.faces.data(), m.faces.data() + m.faces.size()));
  Model::Matrix jr = dense(m.joint_regressor), w = dense(m.weights);
  a["J_regressor"] = entry({kJoints, V}, jr.data(), jr.size());
  a["weights"] = entry({V, kJoints}, w.data(), w.size());
  std::vector<double> kin(2 * kJoints);
  for (int j = 0; j < kJoints; ++j) kin[j] = j == 0 ? 4294967295.0 : m.parents[j], kin[kJoints + j] = j;
  a["kintree_table"] = ints({2, kJoints}, kin);
  const int nb = m.num_betas(), ne = m.num_expression();
  Model::Matrix sd(3 * V, 20);
  sd.setZero();
  sd.leftCols(nb) = m.shapedirs;
  sd.middleCols(10, ne) = m.exprdirs;
  a["shapedirs"] = entry({V, 3, 20}, sd.data(), sd.size());
  a["posedirs"] = entry({V, 3, kPoseFeatures}, m.posedirs.data(), m.posedirs.size());
  a["hands_componentsl"] = entry({45, 45}, m.hands_components_left.data(), 45 * 45, false);
  a["hands_componentsr"] = entry({45, 45}, m.hands_components_right.data(), 45 * 45, false);
  a["hands_meanl"] = entry({45}, m.hands_mean_left.data(), 45, false);
  a["hands_meanr"] = entry({45}, m.hands_mean_right.data(), 45, false);
  a["lmk_faces_idx"] = ints({kStaticLandmarks}, std::vector<double>(m.landmark_faces.begin(), m.landmark_faces.end()));
  a["lmk_bary_coords"] = entry({kStaticLandmarks, 3}, m.landmark_bary.data(), kStaticLandmarks * 3, false);
  a["dynamic_lmk_faces_idx"] =
      ints({kContourRows, kContourLandmarks}, std::vector<double>(m.contour_faces.begin(), m.contour_faces.end()));
  a["dynamic_lmk_bary_coords"] =
      entry({kContourRows, kContourLandmarks, 3}, m.contour_bary.data(), m.contour_bary.size(), false);
  formats::write_npz(path, a);
}

}  // namespace vkm::smplx
