#pragma once
// Body parts of SMPL-X as reusable sub-meshes: the hands of the paper's
// Eq. (2) (778 vertices each, as MANO has, and 21 joints: wrist, 15 finger
// joints, 5 tips) and the face. Without an official vertex-index file the
// vertices are chosen from the skinning weights: those most driven by the
// hand's joints, or by the head, jaw and eyes and in front of the head.
#include <Eigen/Dense>

#include <array>
#include <string>
#include <vector>

#include "smplx/model.hpp"

namespace vkm::smplx {

enum class Side { left, right };

struct SubMesh {
  std::vector<int> vertices;                                     // indices into the body mesh, ascending
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> faces;  // triangles, in local (sub-mesh) indices
};

struct HandPart : SubMesh {
  // Rows of the body's joint output (127/144 rows): wrist, index1..3,
  // middle1..3, pinky1..3, ring1..3, thumb1..3 (MANO's order), then the tips
  // of thumb, index, middle, ring, pinky.
  std::array<int, 21> joint_rows{};
};

constexpr int kHandVertices = 778;

// `vertex_ids`: optional .npz with arrays `left_hand` and `right_hand` (the
// official MANO_SMPLX_vertex_ids, converted); empty = from the skinning weights.
HandPart hand_part(const Model& model, Side side, const std::string& vertex_ids = "");
SubMesh face_part(const Model& model);

// The triangles of `model` whose three corners are all in `vertices`.
SubMesh sub_mesh(const Model& model, std::vector<int> vertices);

}  // namespace vkm::smplx
