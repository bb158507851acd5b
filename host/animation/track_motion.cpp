#include "host/animation/track_motion.hpp"

#include <cmath>
#include <stdexcept>

#include "models/formats/npz.hpp"

namespace vkm::host::animation {
namespace {

struct Reader {
  const std::string& path;
  const formats::NpzFile& npz;
  std::size_t rows = 0;

  [[noreturn]] void fail(const std::string& what) const { throw formats::FormatError(path + ": " + what); }

  // Key `key` with `rows` rows of `width` values each (width 1: a column).
  const formats::NpyArray& column(const char* key, std::size_t width) const {
    auto it = npz.find(key);
    if (it == npz.end()) fail(std::string("no '") + key + "' array (is this a vkmocap <stem>_tracks.npz?)");
    const formats::NpyArray& a = it->second;
    if (a.values.size() != rows * width || a.dim(0) != rows)
      fail(std::string("'") + key + "' should hold " + std::to_string(rows) + " rows of " + std::to_string(width) +
           " values");
    for (double v : a.values)
      if (!std::isfinite(v)) fail(std::string("'") + key + "' holds a value that is not finite");
    return a;
  }

  template <int N>
  Eigen::Matrix<float, N, 1> row(const formats::NpyArray& a, std::size_t r) const {
    Eigen::Matrix<float, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = float(a.values[r * N + std::size_t(i)]);
    return v;
  }
};

}  // namespace

TracksFile read_tracks(const std::string& path) {
  const formats::NpzFile npz = formats::read_npz(path);
  Reader in{path, npz};
  auto id_it = npz.find("person_id");
  if (id_it == npz.end()) in.fail("no 'person_id' array (is this a vkmocap <stem>_tracks.npz?)");
  in.rows = id_it->second.values.size();
  TracksFile file;
  auto fps_it = npz.find("fps");
  if (fps_it == npz.end() || fps_it->second.values.size() != 1 || !(fps_it->second.values[0] > 0) ||
      !std::isfinite(fps_it->second.values[0]))
    in.fail("no positive 'fps' (files from before vkmocap wrote it: run the video again)");
  file.fps = fps_it->second.values[0];
  const auto& ids = in.column("person_id", 1);
  const auto& frames = in.column("frame", 1);
  // Every parameter of the table; the eye poses, which files written before
  // the face stage fitted eyes lack, are optional (the eyes at rest).
  std::vector<const formats::NpyArray*> parameters;
  for (const SmplxParameter& k : kSmplxParameters) {
    const bool optional = std::string(k.key) == "leye_pose" || std::string(k.key) == "reye_pose";
    parameters.push_back(optional && !npz.count(k.key) ? nullptr : &in.column(k.key, std::size_t(k.size)));
  }
  const auto& transl = in.column("transl", 3);
  auto joints_it = npz.find("joints_3d");
  if (joints_it == npz.end() || joints_it->second.shape.size() != 3 || joints_it->second.dim(2) != 3)
    in.fail("no 'joints_3d' array of shape (rows, joints, 3)");
  const std::size_t J = joints_it->second.dim(1);
  const auto& joints = in.column("joints_3d", J * 3);
  for (std::size_t r = 0; r < in.rows; ++r) {
    const double id = ids.values[r], f = frames.values[r];
    if (id < 0 || f < 0 || id != std::floor(id) || f != std::floor(f) || id > 2e9 || f > 2e9)
      in.fail("row " + std::to_string(r) + ": person_id and frame must be whole numbers >= 0");
    if (file.tracks.empty() || file.tracks.back().person_id != int(id)) {
      if (!file.tracks.empty() && file.tracks.back().person_id > int(id))
        in.fail("rows are not sorted by person_id");
      file.tracks.push_back({int(id), {}});
    }
    TrackMotion& t = file.tracks.back();
    if (!t.frames.empty() && t.frames.back().frame >= int(f))
      in.fail("person " + std::to_string(int(id)) + ": frames out of order or repeated at frame " +
              std::to_string(int(f)));
    TrackFrame tf;
    tf.frame = int(f);
    for (int i = 0; i < kSmplxParameterCount; ++i) {
      const std::size_t n = std::size_t(kSmplxParameters[i].size);
      float* v = smplx_parameter(tf.params, i);
      const formats::NpyArray* a = parameters[std::size_t(i)];
      for (std::size_t k = 0; k < n; ++k) v[k] = a ? float(a->values[r * n + k]) : 0.f;
    }
    tf.transl = in.row<3>(transl, r).cast<double>();
    tf.joints_3d.resize(Eigen::Index(J), 3);
    for (std::size_t j = 0; j < J; ++j)
      for (int c = 0; c < 3; ++c) tf.joints_3d(Eigen::Index(j), c) = joints.values[(r * J + j) * 3 + std::size_t(c)];
    t.frames.push_back(std::move(tf));
  }
  return file;
}

}  // namespace vkm::host::animation
