#include "host/io/mesh_writer.hpp"

#include "host/io/atomic_file.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace vkm::host::io {

namespace {

// Writes through `body` into the partial file, then renames it (atomic_file.hpp).
template <class Body>
void write_whole(const std::string& path, Body body) {
  {
    std::ofstream out(partial_path(path));
    if (!out) throw std::runtime_error(path + ": cannot write");
    body(out);
    if (!out.flush()) throw std::runtime_error(path + ": cannot write");
  }
  commit(path);
}

}  // namespace

void write_obj(const std::string& path, const MeshVertices& v, const MeshFaces& faces, const std::string& comment) {
  write_whole(path, [&](std::ostream& obj) {
    obj << "# " << comment << "\n";
    for (Eigen::Index k = 0; k < v.rows(); ++k) obj << "v " << v(k, 0) << " " << v(k, 1) << " " << v(k, 2) << "\n";
    for (Eigen::Index f = 0; f < faces.rows(); ++f)
      obj << "f " << faces(f, 0) + 1 << " " << faces(f, 1) + 1 << " " << faces(f, 2) + 1 << "\n";
  });
}

void write_ply(const std::string& path, const MeshVertices& v, const MeshFaces& faces) {
  write_whole(path, [&](std::ostream& ply) {
    ply << "ply\nformat ascii 1.0\nelement vertex " << v.rows() << "\nproperty float x\nproperty float y\nproperty float z\n"
        << "element face " << faces.rows() << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (Eigen::Index k = 0; k < v.rows(); ++k) ply << v(k, 0) << " " << v(k, 1) << " " << v(k, 2) << "\n";
    for (Eigen::Index f = 0; f < faces.rows(); ++f)
      ply << "3 " << faces(f, 0) << " " << faces(f, 1) << " " << faces(f, 2) << "\n";
  });
}

MeshWriter::MeshWriter(const std::string& out_dir, MeshFaces faces)
    : dir_((std::filesystem::path(out_dir) / "mesh").string()), faces_(std::move(faces)) {
  std::filesystem::create_directories(dir_);
}

void MeshWriter::write(const FrameResult& frame) {
  for (std::size_t i = 0; i < frame.people.size(); ++i) {
    const PersonResult& p = frame.people[i];
    // Metres, y up, the camera at the origin looking down -z: E (v + transl), E = diag(1, -1, -1),
    // the frame the animation exports use (host/animation/animated_body.hpp).
    MeshVertices v = p.vertices_model.cast<double>();
    v.rowwise() += p.transl.transpose();
    v.col(1) *= -1;
    v.col(2) *= -1;
    // Tracked people by their id, others by their place in the frame.
    const std::string who = "_person" + std::to_string(p.detection.track_id >= 0 ? std::size_t(p.detection.track_id) : i);
    const std::string base = (std::filesystem::path(dir_) / (frame.name + who)).string();
    write_obj(base + ".obj", v, faces_,
              "SMPL-X mesh from vkmocap: metres, y up, camera at the origin looking down -z ((x, -y, -z) of the camera frame)");
    write_ply(base + ".ply", v, faces_);
  }
}

}  // namespace vkm::host::io
