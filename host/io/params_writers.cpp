#include "host/io/params_writers.hpp"

#include "host/io/atomic_file.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "models/formats/npz.hpp"

namespace vkm::host::io {
namespace {

template <class V>
nlohmann::json list(const V& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

nlohmann::json rows(const smplx::RowMatrix<float>& m) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    a.push_back(row);
  }
  return a;
}

nlohmann::json box(const std::optional<Box>& b) {
  if (!b) return nullptr;
  return {b->x, b->y, b->w, b->h};
}

}  // namespace

void ParamsJsonWriter::write(const FrameResult& frame) {
  const std::string path = (std::filesystem::path(dir_) / (frame.name + ".json")).string();
  const std::vector<PersonResult>& people = frame.people;
  nlohmann::json j;
  j["frame"] = frame.name;
  j["image_size"] = {frame.image.cols, frame.image.rows};
  j["joint_order"] = "OpenPose BODY_25, left hand 21, right hand 21, face 51 (SMPL-X landmarks)";
  j["people"] = nlohmann::json::array();
  for (const PersonResult& p : people) {
    nlohmann::json person;
    const BodyParams& c = p.params;
    person["person_id"] = p.detection.track_id;
    for (int i = 0; i < kSmplxParameterCount; ++i) {
      const float* v = smplx_parameter(c, i);
      person["smplx"][kSmplxParameters[i].key] = std::vector<float>(v, v + kSmplxParameters[i].size);
    }
    person["face"] = {{"status", p.face.status}, {"points", p.face.points}, {"source", p.face.source},
                      {"error_px", p.face.error_px}, {"eyes", p.face.eyes}, {"eye_error_px", p.face.eye_error_px}};
    person["body_box"] = box(p.detection.body);
    person["left_hand_box"] = box(p.detection.left_hand);
    person["right_hand_box"] = box(p.detection.right_hand);
    person["camera"] = {{"crop", list(p.body_camera)},
                        {"bbox_scale_ratio", p.body_crop.scale_ratio},
                        {"bbox_top_left", {p.body_crop.top_left.x, p.body_crop.top_left.y}},
                        {"image_scale", p.image_scale},
                        {"image_translation", {p.image_translation.x(), p.image_translation.y()}},
                        {"focal_px", p.focal_px},
                        {"principal_point", {0.5 * frame.image.cols, 0.5 * frame.image.rows}}};
    person["transl"] = {p.transl.x(), p.transl.y(), p.transl.z()};
    person["joints_3d"] = rows(p.joints_3d);
    person["joints_2d"] = rows(p.joints_2d);
    if (!p.detection.keypoints.empty()) {
      nlohmann::json k = nlohmann::json::array();
      for (const Keypoint& q : p.detection.keypoints) k.push_back({q.x, q.y, q.confidence});
      person["keypoints_2d"] = k;
    }
    j["people"].push_back(person);
  }
  {
    std::ofstream out(partial_path(path));
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";  // names need not be UTF-8
    if (!out.flush()) throw std::runtime_error(path + ": cannot write");
  }
  commit(path);
}

void ParamsNpzWriter::write(const FrameResult& frame) {
  const std::string path = (std::filesystem::path(dir_) / (frame.name + ".npz")).string();
  const std::vector<PersonResult>& people = frame.people;
  const std::size_t P = people.size();
  std::map<std::string, formats::NpzEntry> a;
  auto add = [&](const std::string& key, std::vector<std::size_t> shape, auto get) {
    formats::NpzEntry e{shape, {}, true};
    for (const PersonResult& p : people) {
      auto v = get(p);
      for (Eigen::Index i = 0; i < v.size(); ++i) e.values.push_back(double(v.data()[i]));
    }
    a[key] = std::move(e);
  };
  add("person_id", {P}, [](const PersonResult& p) { return Eigen::VectorXf(Eigen::VectorXf::Constant(1, float(p.detection.track_id))); });
  for (int i = 0; i < kSmplxParameterCount; ++i)
    add(kSmplxParameters[i].key, {P, std::size_t(kSmplxParameters[i].size)}, [i](const PersonResult& p) {
      return Eigen::VectorXf(Eigen::Map<const Eigen::VectorXf>(smplx_parameter(p.params, i), kSmplxParameters[i].size));
    });
  add("camera_crop", {P, 3}, [](const PersonResult& p) { return Eigen::VectorXf(p.body_camera); });
  add("face_error_px", {P}, [](const PersonResult& p) { return Eigen::VectorXf(Eigen::VectorXf::Constant(1, float(p.face.error_px))); });
  add("face_points", {P}, [](const PersonResult& p) { return Eigen::VectorXf(Eigen::VectorXf::Constant(1, float(p.face.points))); });
  // What the JSON has beside the parameters: boxes (x, y, w, h; NaN for a
  // hand that has none), the camera's crop geometry and image form, the image size.
  auto box = [](const std::optional<Box>& b) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    return b ? Eigen::VectorXf(Eigen::Vector4f(float(b->x), float(b->y), float(b->w), float(b->h)))
             : Eigen::VectorXf(Eigen::Vector4f::Constant(nan));
  };
  add("body_box", {P, 4}, [&](const PersonResult& p) { return box(p.detection.body); });
  add("left_hand_box", {P, 4}, [&](const PersonResult& p) { return box(p.detection.left_hand); });
  add("right_hand_box", {P, 4}, [&](const PersonResult& p) { return box(p.detection.right_hand); });
  add("bbox_scale_ratio", {P}, [](const PersonResult& p) { return Eigen::VectorXf(Eigen::VectorXf::Constant(1, float(p.body_crop.scale_ratio))); });
  add("bbox_top_left", {P, 2}, [](const PersonResult& p) {
    return Eigen::VectorXf(Eigen::Vector2f(float(p.body_crop.top_left.x), float(p.body_crop.top_left.y)));
  });
  add("image_scale", {P}, [](const PersonResult& p) { return Eigen::VectorXf(Eigen::VectorXf::Constant(1, float(p.image_scale))); });
  add("transl", {P, 3}, [](const PersonResult& p) { return Eigen::VectorXf(p.transl.cast<float>()); });
  add("focal_px", {P}, [](const PersonResult& p) { return Eigen::VectorXf(Eigen::VectorXf::Constant(1, float(p.focal_px))); });
  add("image_translation", {P, 2}, [](const PersonResult& p) { return Eigen::VectorXf(p.image_translation.cast<float>()); });
  a["image_size"] = formats::NpzEntry{{2}, {double(frame.image.cols), double(frame.image.rows)}, false, true};
  a["person_id"].as_float32 = false, a["person_id"].as_int64 = true;  // -1: not tracked
  const std::size_t J = P ? std::size_t(people[0].joints_3d.rows()) : 118;
  add("joints_3d", {P, J, 3}, [](const PersonResult& p) { return p.joints_3d; });
  add("joints_2d", {P, J, 2}, [](const PersonResult& p) { return p.joints_2d; });
  formats::write_npz(partial_path(path), a);
  commit(path);
}

}  // namespace vkm::host::io
