#pragma once
// Where MediaPipe's 468 face-mesh points lie on an SMPL-X model's head: made
// once per body model (when the face stage is built; 12-19 ms on the
// default model and the SMPL-X topology, bench_face, so it is kept in memory
// rather than cached on disk), from MediaPipe's canonical face mesh:
//   1. anchors: the canonical mesh's vertices behind the 68 iBUG points
//      (detect/face_mesh_ibug.hpp) and the model's 51 static and 17 frontal
//      contour landmarks at rest;
//   2. a similarity (Umeyama) from the canonical mesh onto the anchors, then
//      a smooth warp (3D thin-plate spline over the anchors' residuals,
//      regularised) so that the mesh follows this model's face;
//   3. each warped point embedded in the nearest triangle of the model's
//      head surface (the largest connected piece of the faces skinned mostly
//      to the head and jaw: the official model's eyeballs are separate
//      pieces and are left out) as a face index and barycentric weights,
//      exactly like the model file's own landmarks.
// The face fitter then treats each mesh point as one more landmark.
#include <Eigen/Dense>

#include <vector>

#include "models/formats/face_geometry.hpp"
#include "smplx/model.hpp"

namespace vkm::host::face {

struct MeshPointOnModel {
  int face = 0;                 // model triangle
  Eigen::Vector3d bary = Eigen::Vector3d::Constant(1.0 / 3);  // barycentric weights in it
  double distance_m = 0;        // from the warped point to the surface
};

struct FaceMeshCorrespondence {
  std::vector<MeshPointOnModel> points;  // formats::kFaceMeshPoints, in the mesh's order
  double scale = 0;                // canonical centimetres -> model metres (the similarity's)
  double anchor_rms_m = 0;         // anchors' distance after the similarity alone
  double embedded_anchor_rms_m = 0;  // the embedded anchor points' distance to the model's landmarks
  int head_faces = 0;              // triangles the points could land on
};

// Throws std::invalid_argument when the model has no face landmarks or no
// head faces, or when a point finds no triangle (non-finite geometry).
FaceMeshCorrespondence register_face_mesh(const smplx::Model& model, const formats::CanonicalFaceMesh& mesh);

// A mesh point's position on the model's rest template (for tests and diagnostics).
Eigen::Vector3d rest_position(const smplx::Model& model, const MeshPointOnModel& point);

}  // namespace vkm::host::face
