#pragma once
// MediaPipe's canonical face mesh: the 468-vertex 3D face that the face
// landmark model's points index (vertex i is landmark i), from the face
// geometry module's `geometry_pipeline_metadata_landmarks.binarypb` (a
// protobuf GeometryPipelineMetadata; its canonical_mesh, field 1, is a
// Mesh3d: vertex_type 1, primitive_type 2, vertex_buffer 3 (x, y, z, u, v
// per vertex), index_buffer 4). The wire format is read by hand, packed or
// not, every length checked against the bytes left; nothing else of the
// message is needed. Coordinates as MediaPipe keeps them: centimetres, x
// toward the face's left, y up, z out of the face (toward a camera it faces).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace vkm::formats {

constexpr int kFaceMeshPoints = 468;

struct CanonicalFaceMesh {
  std::vector<Eigen::Vector3d> vertices;   // kFaceMeshPoints, centimetres
  std::vector<Eigen::Vector2d> uv;         // texture coordinates
  std::vector<std::array<int, 3>> triangles;
};

// From the bytes of the file; `where` names it in errors (FormatError).
CanonicalFaceMesh parse_canonical_face_mesh(const std::string& bytes, const std::string& where);
CanonicalFaceMesh read_canonical_face_mesh(const std::string& path);

// Where setup puts it, beside the MediaPipe models.
inline constexpr const char* kCanonicalFaceMeshFile = "geometry_pipeline_metadata_landmarks.binarypb";

}  // namespace vkm::formats
