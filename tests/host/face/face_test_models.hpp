#pragma once
// What the face tests share: the two body models they run on (the generated
// default model, and the golden SMPL-X file) and MediaPipe's canonical face
// mesh as setup fetches it.
#include <string>

#include "models/formats/face_geometry.hpp"
#include "smplx/default_model.hpp"
#include "smplx/model.hpp"
#include "tests/golden.hpp"

namespace vkm::host::face::test_models {

inline const smplx::Model& model(bool official) {
  static const smplx::Model d = smplx::make_default_model();
  static const smplx::Model g = smplx::load_model((test::golden_dir() / "smplx" / "SMPLX_NEUTRAL.npz").string());
  return official ? g : d;
}

inline std::string canonical_mesh_path() {
  return std::string(VKMOCAP_SOURCE_DIR "/data/mediapipe/") + formats::kCanonicalFaceMeshFile;
}

inline const formats::CanonicalFaceMesh& canonical_mesh() {
  static const formats::CanonicalFaceMesh m = formats::read_canonical_face_mesh(canonical_mesh_path());
  return m;
}

}  // namespace vkm::host::face::test_models
