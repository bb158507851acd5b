#pragma once
// Triangle meshes as Wavefront OBJ and ASCII PLY, and the writer that saves
// every person's posed mesh of a frame: <dir>/mesh/<name>_person<i>.obj/.ply
// (image coordinates: x, y pixels, z relative depth).
#include <Eigen/Dense>

#include <string>

#include "host/io/frame_writer.hpp"

namespace vkm::host::io {

using MeshVertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MeshFaces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

// `comment` becomes the OBJ's first line ("# comment"). Throws naming the path.
void write_obj(const std::string& path, const MeshVertices& vertices, const MeshFaces& faces, const std::string& comment);
void write_ply(const std::string& path, const MeshVertices& vertices, const MeshFaces& faces);

class MeshWriter final : public FrameWriter {
 public:
  // Creates <out_dir>/mesh.
  MeshWriter(const std::string& out_dir, MeshFaces faces);
  void write(const FrameResult& frame) override;

 private:
  std::string dir_;
  MeshFaces faces_;
};

}  // namespace vkm::host::io
