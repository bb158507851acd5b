#include "host/io/detections_json.hpp"

#include "host/io/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <stdexcept>

namespace vkm::host::io {
namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not valid JSON (" + e.what() + ")");
  }
}

std::optional<Box> box_from(const nlohmann::json& j, const std::string& path, const char* what) {
  if (j.is_null()) return std::nullopt;
  if (!j.is_array() || j.size() != 4 || !std::all_of(j.begin(), j.end(), [](auto& v) { return v.is_number(); }))
    throw std::runtime_error(path + ": " + what + " must be [x, y, w, h] numbers");
  Box b{j[0].get<double>(), j[1].get<double>(), j[2].get<double>(), j[3].get<double>()};
  if (!(b.w > 0 && b.h > 0)) return std::nullopt;
  return b;
}

void append_points(const nlohmann::json& person, const char* key, std::size_t count, std::vector<Keypoint>& out,
                   const std::string& path) {
  const std::size_t first = out.size();
  out.resize(first + count);
  if (!person.contains(key) || person[key].empty()) return;  // absent: zero confidence
  const auto& a = person[key];
  if (!a.is_array() || a.size() != 3 * count || !std::all_of(a.begin(), a.end(), [](auto& v) { return v.is_number(); }))
    throw std::runtime_error(path + ": '" + key + "' must hold " + std::to_string(3 * count) + " numbers");
  for (std::size_t i = 0; i < count; ++i)
    out[first + i] = {a[3 * i].get<float>(), a[3 * i + 1].get<float>(), a[3 * i + 2].get<float>()};
}

}  // namespace

std::vector<PersonDetection> read_bbox_json(const std::string& path) {
  const nlohmann::json j = read_json(path);
  std::vector<PersonDetection> people;
  if (!j.is_object() || !j.contains("body_bbox_list")) throw std::runtime_error(path + ": no 'body_bbox_list'");
  // nlohmann's size() and operator[] accept any type (a number has size 1, and
  // indexing it throws a type_error), so the lists' types are checked first.
  // null (or no hand list) stands for an empty list, as before.
  static const nlohmann::json kNone = nlohmann::json::array();
  const nlohmann::json& bodies = j["body_bbox_list"].is_null() ? kNone : j["body_bbox_list"];
  if (!bodies.is_array()) throw std::runtime_error(path + ": 'body_bbox_list' must be a list of boxes");
  const nlohmann::json& hands =
      j.contains("hand_bbox_list") && !j["hand_bbox_list"].is_null() ? j["hand_bbox_list"] : kNone;
  if (!hands.is_array()) throw std::runtime_error(path + ": 'hand_bbox_list' must be a list");
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    std::optional<Box> body = box_from(bodies[i], path, "a body box");
    if (!body) continue;
    PersonDetection p;
    p.body = *body;
    if (i < hands.size() && hands[i].is_object()) {
      if (hands[i].contains("left_hand")) p.left_hand = box_from(hands[i]["left_hand"], path, "a hand box");
      if (hands[i].contains("right_hand")) p.right_hand = box_from(hands[i]["right_hand"], path, "a hand box");
    }
    people.push_back(p);
  }
  return people;
}

void write_openpose_json(const std::string& path, const std::vector<PersonDetection>& people) {
  nlohmann::json j;
  j["version"] = 1.3;
  j["people"] = nlohmann::json::array();
  auto flat = [](const std::vector<Keypoint>& k, std::size_t first, std::size_t count) {
    std::vector<float> v;
    for (std::size_t i = first; i < first + count; ++i) {
      const Keypoint p = i < k.size() ? k[i] : Keypoint{};
      v.insert(v.end(), {p.x, p.y, p.confidence});
    }
    return v;
  };
  for (const PersonDetection& p : people) {
    j["people"].push_back({{"person_id", {p.track_id}},
                           {"pose_keypoints_2d", flat(p.keypoints, 0, 25)},
                           {"hand_left_keypoints_2d", flat(p.keypoints, 25, 21)},
                           {"hand_right_keypoints_2d", flat(p.keypoints, 46, 21)},
                           {"face_keypoints_2d", flat(p.keypoints, 67, 70)},
                           {"pose_keypoints_3d", nlohmann::json::array()},
                           {"face_keypoints_3d", nlohmann::json::array()},
                           {"hand_left_keypoints_3d", nlohmann::json::array()},
                           {"hand_right_keypoints_3d", nlohmann::json::array()}});
    // vkmocap's own field (OpenPose readers ignore it): MediaPipe's face mesh.
    if (p.face_mesh.size() == kFaceMeshKeypoints)
      j["people"].back()["face_mesh_keypoints_2d"] = flat(p.face_mesh, 0, kFaceMeshKeypoints);
    if (p.iris.size() == kIrisKeypoints) j["people"].back()["iris_keypoints_2d"] = flat(p.iris, 0, kIrisKeypoints);
  }
  {
    std::ofstream out(partial_path(path));
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";  // names need not be UTF-8
    if (!out.flush()) throw std::runtime_error(path + ": cannot write");
  }
  commit(path);
}

std::vector<PersonDetection> read_openpose_json(const std::string& path) {
  nlohmann::json j = read_json(path);
  if (!j.contains("people") || !j["people"].is_array()) throw std::runtime_error(path + ": no 'people' list");
  std::vector<PersonDetection> people;
  for (const auto& person : j["people"]) {
    PersonDetection p;
    append_points(person, "pose_keypoints_2d", 25, p.keypoints, path);
    append_points(person, "hand_left_keypoints_2d", 21, p.keypoints, path);
    append_points(person, "hand_right_keypoints_2d", 21, p.keypoints, path);
    append_points(person, "face_keypoints_2d", 70, p.keypoints, path);
    std::vector<Keypoint> mesh;
    if (person.contains("face_mesh_keypoints_2d") && !person["face_mesh_keypoints_2d"].empty())
      append_points(person, "face_mesh_keypoints_2d", kFaceMeshKeypoints, mesh, path);
    std::vector<Keypoint> iris;
    if (person.contains("iris_keypoints_2d") && !person["iris_keypoints_2d"].empty())
      append_points(person, "iris_keypoints_2d", kIrisKeypoints, iris, path);
    // The body box spans the body keypoints, grown for the head and feet the skeleton
    // misses; hand boxes span each hand's keypoints.
    std::optional<PersonDetection> detected = detection_from_keypoints(std::move(p.keypoints));
    if (!detected) continue;
    p = std::move(*detected);
    p.face_mesh = std::move(mesh);
    p.iris = std::move(iris);
    people.push_back(p);
  }
  return people;
}

}  // namespace vkm::host::io
