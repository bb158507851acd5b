#include "host/animation/gltf_writer.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "host/animation/joint_names.hpp"
#include "host/io/atomic_file.hpp"

namespace vkm::host::animation {
namespace {

using json = nlohmann::json;

// glTF's numbers for what it stores.
constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// The binary chunk and the JSON that describes it, built side by side.
class GltfBuilder {
 public:
  json doc;
  std::vector<std::uint8_t> bin;

  GltfBuilder() {
    doc["buffers"] = json::array();
    doc["bufferViews"] = json::array();
    doc["accessors"] = json::array();
  }

  // Appends `values` as a buffer view (4-byte aligned) and an accessor over it.
  template <class T>
  int accessor(const std::vector<T>& values, int component, const char* type, std::size_t count, int target = 0,
               const json& min = nullptr, const json& max = nullptr) {
    while (bin.size() % 4) bin.push_back(0);
    json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", values.size() * sizeof(T)}};
    if (target) view["target"] = target;
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(values.data());
    bin.insert(bin.end(), bytes, bytes + values.size() * sizeof(T));
    doc["bufferViews"].push_back(view);
    json a = {{"bufferView", doc["bufferViews"].size() - 1}, {"componentType", component}, {"count", count}, {"type", type}};
    if (!min.is_null()) a["min"] = min, a["max"] = max;
    doc["accessors"].push_back(a);
    return int(doc["accessors"].size() - 1);
  }

  // Float vectors of `width` with their bounds (required for positions and animation times).
  int bounded(const std::vector<float>& values, int width, const char* type, int target = 0) {
    json lo = json::array(), hi = json::array();
    const std::size_t count = values.size() / std::size_t(width);
    for (int c = 0; c < width; ++c) {
      float a = values[std::size_t(c)], b = a;
      for (std::size_t i = 0; i < count; ++i) a = std::min(a, values[i * width + c]), b = std::max(b, values[i * width + c]);
      lo.push_back(a), hi.push_back(b);
    }
    return accessor(values, kFloat, type, count, target, lo, hi);
  }
};

std::vector<float> flatten(const Eigen::MatrixXf& m) {
  std::vector<float> v;
  v.reserve(std::size_t(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) v.push_back(m(r, c));
  return v;
}

// Area-weighted vertex normals of the rest mesh (unit length; +y for a vertex on no face).
std::vector<float> vertex_normals(const RestBody& rest) {
  Eigen::MatrixXf n = Eigen::MatrixXf::Zero(rest.vertices.rows(), 3);
  for (Eigen::Index f = 0; f < rest.faces.rows(); ++f) {
    const Eigen::Vector3f a = rest.vertices.row(rest.faces(f, 0)), b = rest.vertices.row(rest.faces(f, 1)),
                          c = rest.vertices.row(rest.faces(f, 2));
    const Eigen::Vector3f cross = (b - a).cross(c - a);  // twice the area, along the normal
    for (int k = 0; k < 3; ++k) n.row(rest.faces(f, k)) += cross.transpose();
  }
  for (Eigen::Index v = 0; v < n.rows(); ++v) {
    const float length = n.row(v).norm();
    if (length > 0) n.row(v) /= length;
    else n.row(v) << 0, 1, 0;
  }
  return flatten(n);
}

json vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

void write_glb(const std::string& path, const AnimatedBody& body) {
  const RestBody& rest = body.rest;
  if (body.keys.empty()) throw std::runtime_error(path + ": no frames to animate");
  const int J = smplx::kJoints, V = int(rest.vertices.rows());
  const int mesh_node = J;
  GltfBuilder g;
  json& doc = g.doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", "vkmocap"}};
  doc["extras"] = {{"person_id", body.person_id},
                   {"fps", body.fps},
                   {"first_frame", body.keys.front().frame},
                   {"frame_of_reference", "metres, y up, camera at the origin looking down -z: (x, -y, -z) of "
                                          "vkmocap's camera frame (joints_3d + transl)"}};

  // The skeleton: one node per joint at its rest offset from its parent.
  json nodes = json::array();
  std::vector<std::vector<int>> children(static_cast<std::size_t>(J));
  for (int j = 1; j < J; ++j) children[std::size_t(rest.parents[std::size_t(j)])].push_back(j);
  for (int j = 0; j < J; ++j) {
    const int p = rest.parents[std::size_t(j)];
    const Eigen::Vector3d offset = p < 0 ? Eigen::Vector3d(rest.joints.row(j)) : Eigen::Vector3d(rest.joints.row(j) - rest.joints.row(p));
    json n = {{"name", std::string(kJointNames[std::size_t(j)])}, {"translation", vec3(offset)}};
    if (!children[std::size_t(j)].empty()) n["children"] = children[std::size_t(j)];
    nodes.push_back(n);
  }

  // The mesh: rest vertices, triangles, up to 8 influences per vertex.
  std::vector<float> positions = flatten(rest.vertices);
  std::vector<std::uint32_t> indices;
  for (Eigen::Index f = 0; f < rest.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) indices.push_back(std::uint32_t(rest.faces(f, c)));
  json attributes = {{"POSITION", g.bounded(positions, 3, "VEC3", kArrayBuffer)},
                     {"NORMAL", g.accessor(vertex_normals(rest), kFloat, "VEC3", std::size_t(V), kArrayBuffer)}};
  for (int set = 0; set * 4 < rest.influences; ++set) {
    std::vector<std::uint8_t> joints;
    std::vector<float> weights;
    for (int v = 0; v < V; ++v)
      for (int k = set * 4; k < set * 4 + 4; ++k) {
        const bool used = rest.skin_weights(v, k) > 0;
        joints.push_back(std::uint8_t(used ? rest.skin_joints(v, k) : 0));
        weights.push_back(used ? rest.skin_weights(v, k) : 0.0f);
      }
    attributes["JOINTS_" + std::to_string(set)] = g.accessor(joints, kUnsignedByte, "VEC4", std::size_t(V), kArrayBuffer);
    attributes["WEIGHTS_" + std::to_string(set)] = g.accessor(weights, kFloat, "VEC4", std::size_t(V), kArrayBuffer);
  }
  json primitive = {{"attributes", attributes},
                    {"indices", g.accessor(indices, kUnsignedInt, "SCALAR", indices.size(), kElementArrayBuffer)},
                    {"mode", 4}};
  json mesh = {{"name", "smplx_body"}};
  const std::size_t K = body.animates_expression ? rest.expression_offsets.size() : 0;
  if (K) {
    json targets = json::array(), names = json::array();
    for (std::size_t k = 0; k < K; ++k) {
      targets.push_back({{"POSITION", g.bounded(flatten(rest.expression_offsets[k]), 3, "VEC3", kArrayBuffer)}});
      names.push_back("expression" + std::to_string(k));
    }
    primitive["targets"] = targets;
    mesh["weights"] = std::vector<double>(K, 0.0);
    mesh["extras"] = {{"targetNames", names}};
  }
  mesh["primitives"] = json::array({primitive});
  doc["meshes"] = json::array({mesh});
  nodes.push_back({{"name", "person" + std::to_string(body.person_id) + "_body"}, {"mesh", 0}, {"skin", 0}});
  doc["nodes"] = nodes;

  // Inverse bind matrices: the rest pose has no rotation, so each is a translation by -J (column-major).
  std::vector<float> inverse_bind;
  for (int j = 0; j < J; ++j) {
    const float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -float(rest.joints(j, 0)), -float(rest.joints(j, 1)),
                         -float(rest.joints(j, 2)), 1};
    inverse_bind.insert(inverse_bind.end(), m, m + 16);
  }
  std::vector<int> joint_nodes(static_cast<std::size_t>(J));
  for (int j = 0; j < J; ++j) joint_nodes[std::size_t(j)] = j;
  doc["skins"] = json::array({{{"name", "smplx_skeleton"},
                               {"joints", joint_nodes},
                               {"skeleton", 0},
                               {"inverseBindMatrices", g.accessor(inverse_bind, kFloat, "MAT4", std::size_t(J))}}});
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"name", "vkmocap"}, {"nodes", {0, mesh_node}}}});

  // The animation: every joint's rotation, the root's translation, the expression weights.
  std::vector<float> times;
  for (const PoseKey& k : body.keys) times.push_back(float(k.frame / body.fps));
  const int time_accessor = g.bounded(times, 1, "SCALAR");
  json samplers = json::array(), channels = json::array();
  auto add = [&](int node, const char* property, int output) {
    samplers.push_back({{"input", time_accessor}, {"output", output}, {"interpolation", "LINEAR"}});
    channels.push_back({{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", property}}}});
  };
  for (int j = 0; j < J; ++j) {
    std::vector<float> q;
    for (const PoseKey& k : body.keys) {
      Eigen::Quaterniond r = k.local[std::size_t(j)];
      if (!q.empty()) {  // the shorter way from the previous key, so interpolation does not spin
        const Eigen::Quaterniond prev(q[q.size() - 1], q[q.size() - 4], q[q.size() - 3], q[q.size() - 2]);
        if (prev.dot(r) < 0) r.coeffs() = -r.coeffs();
      }
      q.insert(q.end(), {float(r.x()), float(r.y()), float(r.z()), float(r.w())});
    }
    add(j, "rotation", g.accessor(q, kFloat, "VEC4", body.keys.size()));
  }
  std::vector<float> root;
  for (const PoseKey& k : body.keys) root.insert(root.end(), {float(k.root_position.x()), float(k.root_position.y()), float(k.root_position.z())});
  add(0, "translation", g.accessor(root, kFloat, "VEC3", body.keys.size()));
  if (K) {
    std::vector<float> w;
    for (const PoseKey& k : body.keys)
      for (std::size_t e = 0; e < K; ++e) w.push_back(float(k.expression[Eigen::Index(e)]));
    add(mesh_node, "weights", g.accessor(w, kFloat, "SCALAR", w.size()));
  }
  doc["animations"] = json::array({{{"name", "vkmocap_person" + std::to_string(body.person_id)},
                                    {"samplers", samplers},
                                    {"channels", channels}}});
  while (g.bin.size() % 4) g.bin.push_back(0);
  doc["buffers"].push_back({{"byteLength", g.bin.size()}});

  // GLB: a 12-byte header, the JSON chunk (space-padded), the binary chunk.
  std::string text = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  while (text.size() % 4) text.push_back(' ');
  auto u32 = [](std::ofstream& out, std::uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
  {
    std::ofstream out(io::partial_path(path), std::ios::binary);
    if (!out) throw std::runtime_error(path + ": cannot write");
    u32(out, 0x46546C67u);  // "glTF"
    u32(out, 2);
    u32(out, std::uint32_t(12 + 8 + text.size() + 8 + g.bin.size()));
    u32(out, std::uint32_t(text.size()));
    u32(out, 0x4E4F534Au);  // "JSON"
    out.write(text.data(), std::streamsize(text.size()));
    u32(out, std::uint32_t(g.bin.size()));
    u32(out, 0x004E4942u);  // "BIN\0"
    out.write(reinterpret_cast<const char*>(g.bin.data()), std::streamsize(g.bin.size()));
    if (!out.flush()) throw std::runtime_error(path + ": cannot write");
  }
  io::commit(path);
}

}  // namespace vkm::host::animation
