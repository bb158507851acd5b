#include "host/io/tracks_writer.hpp"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <numeric>
#include <string_view>
#include <stdexcept>
#include <vector>

#include "host/io/atomic_file.hpp"
#include "models/formats/npz.hpp"

namespace vkm::host::io {
namespace {

// The file's columns, in the spool's order: each row holds a person's values
// of every column, one after the other (float32), and finish() cuts them
// back out by the same table.
struct Column {
  const char* key;
  std::size_t width;   // values per row, per joint for a per-joint column
  bool per_joint;      // shape (J, width) per row
  bool integer;        // written as int64
  std::function<Eigen::VectorXf(const FrameResult&, const PersonResult&)> get;
};

Eigen::VectorXf one(double v) { return Eigen::VectorXf::Constant(1, float(v)); }
Eigen::VectorXf flat(const smplx::RowMatrix<float>& m) { return Eigen::Map<const Eigen::VectorXf>(m.data(), m.size()); }

// The row layout: ids, the SMPL-X parameters (kSmplxParameters), the camera
// and the joints.
std::vector<Column> make_columns() {
  std::vector<Column> c = {
      {"person_id", 1, false, true, [](const FrameResult&, const PersonResult& p) { return one(p.detection.track_id); }},
      {"frame", 1, false, true, [](const FrameResult& f, const PersonResult&) { return one(f.index); }},
  };
  for (int i = 0; i < kSmplxParameterCount; ++i)
    c.push_back({kSmplxParameters[i].key, std::size_t(kSmplxParameters[i].size), false, false,
                 [i](const FrameResult&, const PersonResult& p) {
                   return Eigen::VectorXf(Eigen::Map<const Eigen::VectorXf>(smplx_parameter(p.params, i), kSmplxParameters[i].size));
                 }});
  c.insert(c.end(), {
      {"image_scale", 1, false, false, [](const FrameResult&, const PersonResult& p) { return one(p.image_scale); }},
      {"image_translation", 2, false, false, [](const FrameResult&, const PersonResult& p) { return Eigen::VectorXf(p.image_translation.cast<float>()); }},
      {"transl", 3, false, false, [](const FrameResult&, const PersonResult& p) { return Eigen::VectorXf(p.transl.cast<float>()); }},
      {"joints_3d", 3, true, false, [](const FrameResult&, const PersonResult& p) { return flat(p.joints_3d); }},
      {"joints_2d", 2, true, false, [](const FrameResult&, const PersonResult& p) { return flat(p.joints_2d); }},
  });
  return c;
}
const std::vector<Column> kColumns = make_columns();

std::size_t values(const Column& c, std::size_t joints) { return c.per_joint ? c.width * joints : c.width; }

std::size_t row_width(std::size_t joints) {
  std::size_t w = 0;
  for (const Column& c : kColumns) w += values(c, joints);
  return w;
}

// Where column `key` starts in a row.
std::size_t offset(const char* key, std::size_t joints) {
  std::size_t o = 0;
  for (const Column& c : kColumns) {
    if (std::string_view(c.key) == key) return o;
    o += values(c, joints);
  }
  throw std::logic_error(std::string("tracks file: no column ") + key);
}

template <int N>
Eigen::Matrix<float, N, 1> read(const float* row, std::size_t at) {
  return Eigen::Map<const Eigen::Matrix<float, N, 1>>(row + at);
}

}  // namespace

TracksWriter::TracksWriter(std::string out_dir, std::string stem, double fps, Reposer repose)
    : path_((std::filesystem::path(out_dir) / (stem + "_tracks.npz")).string()),
      spool_path_((std::filesystem::path(out_dir) / (stem + "_tracks.partial.rows")).string()),
      fps_(fps),
      repose_(std::move(repose)) {}

TracksWriter::~TracksWriter() {
  if (spool_) std::fclose(spool_), std::filesystem::remove(spool_path_);
}

void TracksWriter::write(const FrameResult& frame) {
  for (const PersonResult& p : frame.people) {
    if (p.detection.track_id < 0) continue;
    const int J = int(p.joints_3d.rows());
    if (joints_ < 0) joints_ = J;
    if (J != joints_ || p.joints_2d.rows() != J) throw std::runtime_error(path_ + ": joint count changed within the run");
    if (!spool_ && !(spool_ = std::fopen(spool_path_.c_str(), "w+b"))) throw std::runtime_error(spool_path_ + ": cannot write");
    std::vector<float> row;
    row.reserve(row_width(std::size_t(J)));
    for (const Column& c : kColumns) {
      const Eigen::VectorXf v = c.get(frame, p);
      row.insert(row.end(), v.data(), v.data() + v.size());
    }
    if (std::fwrite(row.data(), sizeof(float), row.size(), spool_) != row.size())
      throw std::runtime_error(spool_path_ + ": cannot write");
    ++rows_;
  }
}

void TracksWriter::finish() {
  if (!spool_) return;  // no one tracked: no file
  const std::size_t J = std::size_t(joints_), width = row_width(J), N = std::size_t(rows_);
  std::vector<float> rows(width * N);
  std::rewind(spool_);
  if (std::fread(rows.data(), sizeof(float), rows.size(), spool_) != rows.size())
    throw std::runtime_error(spool_path_ + ": cannot read back");
  std::fclose(spool_);
  spool_ = nullptr;
  std::filesystem::remove(spool_path_);
  // By person, then frame (the spool is by frame, then person).
  std::vector<std::size_t> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return rows[a * width] < rows[b * width] || (rows[a * width] == rows[b * width] && rows[a * width + 1] < rows[b * width + 1]);
  });
  one_shape_per_track(rows, order);
  std::map<std::string, formats::NpzEntry> npz;
  std::size_t column = 0;
  for (const Column& c : kColumns) {
    std::vector<std::size_t> shape{N};
    if (c.per_joint) shape.push_back(J);
    if (c.per_joint || c.width > 1) shape.push_back(c.width);
    const std::size_t count = values(c, J);
    formats::NpzEntry e{shape, {}, !c.integer, c.integer};
    e.values.reserve(N * count);
    for (std::size_t r : order)
      for (std::size_t i = 0; i < count; ++i) e.values.push_back(double(rows[r * width + column + i]));
    npz[c.key] = std::move(e);
    column += count;
  }
  npz["fps"] = formats::NpzEntry{{}, {fps_}};
  formats::write_npz(partial_path(path_), npz);
  commit(path_);
}

void TracksWriter::one_shape_per_track(std::vector<float>& rows, const std::vector<std::size_t>& order) const {
  const std::size_t J = std::size_t(joints_), width = row_width(J);
  const std::size_t betas = offset("betas", J), joints_3d = offset("joints_3d", J), joints_2d = offset("joints_2d", J);
  const std::size_t transl = offset("transl", J), scale = offset("image_scale", J), translation = offset("image_translation", J);
  for (std::size_t first = 0; first < order.size();) {
    // One person's rows: order[first, last).
    std::size_t last = first;
    while (last < order.size() && rows[order[last] * width] == rows[order[first] * width]) ++last;
    Eigen::Matrix<double, 10, 1> mean = Eigen::Matrix<double, 10, 1>::Zero();
    for (std::size_t k = first; k < last; ++k) mean += read<10>(&rows[order[k] * width], betas).cast<double>();
    mean /= double(last - first);
    std::vector<BodyParams> params;
    for (std::size_t k = first; k < last; ++k) {
      float* row = &rows[order[k] * width];
      Eigen::Map<Eigen::Matrix<float, 10, 1>>(row + betas) = mean.cast<float>();
      if (!repose_) continue;
      BodyParams p;  // skinning reads only the SMPL-X fields
      for (int i = 0; i < kSmplxParameterCount; ++i)
        std::copy_n(row + offset(kSmplxParameters[i].key, J), kSmplxParameters[i].size, smplx_parameter(p, i));
      params.push_back(p);  // betas: the mean, written into the row above
    }
    if (repose_) {
      const std::vector<smplx::RowMatrix<float>> joints = repose_(params);
      for (std::size_t k = first; k < last; ++k) {
        float* row = &rows[order[k] * width];
        const smplx::RowMatrix<float>& j = joints[k - first];
        if (std::size_t(j.rows()) != J) throw std::runtime_error(path_ + ": re-posing gave another joint count");
        const float S = row[scale], Tx = row[translation], Ty = row[translation + 1];
        // transl puts the mid-hip (OpenPose 8) at the depth the camera saw: keep it there.
        row[transl + 2] += row[joints_3d + 8 * 3 + 2] - j(8, 2);
        for (std::size_t i = 0; i < J; ++i) {
          for (int c = 0; c < 3; ++c) row[joints_3d + i * 3 + std::size_t(c)] = j(Eigen::Index(i), c);
          row[joints_2d + i * 2] = S * j(Eigen::Index(i), 0) + Tx;
          row[joints_2d + i * 2 + 1] = S * j(Eigen::Index(i), 1) + Ty;
        }
      }
    }
    first = last;
  }
}

}  // namespace vkm::host::io
