#include "host/io/tracks_writer.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "host/io/atomic_file.hpp"
#include "models/formats/npz.hpp"

namespace vkm::host::io {
namespace {

// One spooled row: person id, frame index, kParams parameters, then the joints.
void put(std::vector<float>& row, const auto& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) row.push_back(float(v.data()[i]));
}

}  // namespace

TracksWriter::TracksWriter(std::string out_dir, std::string stem)
    : path_((std::filesystem::path(out_dir) / (stem + "_tracks.npz")).string()),
      spool_path_((std::filesystem::path(out_dir) / (stem + "_tracks.partial.rows")).string()) {}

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
    row.reserve(std::size_t(2 + kParams + 5 * J));
    row.push_back(float(p.detection.track_id)), row.push_back(float(frame.index));
    const BodyParams& c = p.params;
    put(row, c.global_orient), put(row, c.body_pose), put(row, c.left_hand_pose), put(row, c.right_hand_pose);
    put(row, c.jaw_pose), put(row, c.betas), put(row, c.expression);
    row.push_back(float(p.image_scale)), put(row, p.image_translation), put(row, p.transl);
    put(row, p.joints_3d), put(row, p.joints_2d);  // row-major: per joint (x, y, z), (x, y)
    if (std::fwrite(row.data(), sizeof(float), row.size(), spool_) != row.size())
      throw std::runtime_error(spool_path_ + ": cannot write");
    ++rows_;
  }
}

void TracksWriter::finish() {
  if (!spool_) return;  // no one tracked: no file
  const std::size_t width = std::size_t(2 + kParams + 5 * joints_), N = std::size_t(rows_);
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
  std::map<std::string, formats::NpzEntry> npz;
  std::size_t column = 0;
  auto take = [&](const std::string& key, std::vector<std::size_t> shape, std::size_t count, bool integer = false) {
    shape.insert(shape.begin(), N);
    formats::NpzEntry e{shape, {}, !integer, integer};
    e.values.reserve(N * count);
    for (std::size_t r : order)
      for (std::size_t i = 0; i < count; ++i) e.values.push_back(double(rows[r * width + column + i]));
    npz[key] = std::move(e);
    column += count;
  };
  const std::size_t J = std::size_t(joints_);
  take("person_id", {}, 1, true), take("frame", {}, 1, true);
  take("global_orient", {3}, 3), take("body_pose", {63}, 63), take("left_hand_pose", {45}, 45);
  take("right_hand_pose", {45}, 45), take("jaw_pose", {3}, 3), take("betas", {10}, 10), take("expression", {10}, 10);
  take("image_scale", {}, 1), take("image_translation", {2}, 2), take("transl", {3}, 3);
  take("joints_3d", {J, 3}, 3 * J), take("joints_2d", {J, 2}, 2 * J);
  formats::write_npz(partial_path(path_), npz);
  commit(path_);
}

}  // namespace vkm::host::io
