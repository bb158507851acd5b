#pragma once
// What a rendered mesh looks like, shared by the Vulkan pipeline (mesh.vert,
// mesh.frag) and the CPU rasterizer: lit from the camera, a vertex's shade is
// 0.35 + 0.65 |n.z| / |n| with n the sum of its faces' normals, and the colour
// is kMeshColor * shade + kMeshAmbient (RGB, 0..1).
#include <Eigen/Dense>

namespace vkm::host::render {

using MeshVertices = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MeshFaces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

inline const Eigen::Vector3f kMeshColor{0.47f, 0.67f, 0.78f};
inline const Eigen::Vector3f kMeshAmbient{0.08f, 0.12f, 0.12f};

// Per-vertex normals: the sum of the (area-weighted) normals of the faces around it.
MeshVertices vertex_normals(const MeshVertices& v, const MeshFaces& faces);

inline float shade_of(const Eigen::Vector3f& normal) {
  return 0.35f + 0.65f * std::abs(normal.z()) / std::max(normal.norm(), 1e-12f);
}

}  // namespace vkm::host::render
