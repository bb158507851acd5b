// MediaPipe's canonical face mesh on a body model (face/mesh_correspondence.hpp),
// for the generated default model and the golden SMPL-X file: the reader
// takes setup's file and rejects damaged ones with the file's name; the 468
// points land on the head surface near where the warp put them; the 68
// anchor points land near the model's own landmarks; the mesh keeps its
// shape (its edges are not stretched or collapsed) and its symmetry.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "host/detect/face_mesh_ibug.hpp"
#include "host/face/mesh_correspondence.hpp"
#include "models/formats/npz.hpp"
#include "smplx/default_model.hpp"
#include "tests/golden.hpp"
#include "tests/host/face/face_test_models.hpp"

namespace vkm::host::face {
namespace {

const std::string kMeshPath = test_models::canonical_mesh_path();
const formats::CanonicalFaceMesh& canonical() { return test_models::canonical_mesh(); }

using test_models::model;

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(CanonicalFaceMesh, ReadsMediaPipesMesh) {
  const formats::CanonicalFaceMesh& m = canonical();
  ASSERT_EQ(m.vertices.size(), 468u);
  EXPECT_EQ(m.triangles.size(), 898u);
  // Centimetres, y up, z out of the face: the nose tip (4) in front, the chin (152) low, x toward the face's left.
  EXPECT_GT(m.vertices[4].z(), 7.0);
  EXPECT_LT(m.vertices[152].y(), -9.0);
  EXPECT_LT(m.vertices[33].x(), 0);  // the right eye's outer corner
  EXPECT_NEAR(m.vertices[33].x(), -m.vertices[263].x(), 1e-5);
}

TEST(CanonicalFaceMesh, DamagedFilesAreNamedErrors) {
  const std::string good = bytes_of(kMeshPath);
  ASSERT_FALSE(good.empty());
  auto fails_with = [](const std::string& bytes, const std::string& words) {
    try {
      formats::parse_canonical_face_mesh(bytes, "bad.binarypb");
      ADD_FAILURE() << "no error for: " << words;
    } catch (const formats::FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.binarypb"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  fails_with(good.substr(0, good.size() / 2), "past the end");
  fails_with("", "no canonical mesh");
  fails_with(std::string("\x08\x01", 2), "no canonical mesh");   // only field 1 as a varint
  fails_with(std::string("\x0a\x02\x18\x00", 4), "vertex values");  // a mesh of one vertex value
  // A packed mesh written here: 468 vertices, one triangle naming vertex `last`.
  auto varint = [](uint64_t v) {
    std::string out;
    for (; v >= 0x80; v >>= 7) out += char(0x80 | (v & 0x7f));
    return out + char(v);
  };
  auto mesh_with_triangle = [&](uint64_t last) {
    const std::string floats(4 * 5 * 468, '\0');  // zeros are finite floats
    const std::string indices = varint(0) + varint(1) + varint(last);
    const std::string mesh = "\x1a" + varint(floats.size()) + floats + "\x22" + varint(indices.size()) + indices;
    return "\x0a" + varint(mesh.size()) + mesh;
  };
  EXPECT_EQ(formats::parse_canonical_face_mesh(mesh_with_triangle(2), "ok.binarypb").triangles.size(), 1u);
  fails_with(mesh_with_triangle(500), "names vertex 500");
}

TEST(FaceMeshOnModel, PointsLieOnTheHeadNearTheirAnchors) {
  for (bool official : {false, true}) {
    const smplx::Model& m = model(official);
    const FaceMeshCorrespondence c = register_face_mesh(m, canonical());
    ASSERT_EQ(c.points.size(), 468u);
    double worst = 0, mean = 0;
    for (const MeshPointOnModel& p : c.points) {
      ASSERT_GE(p.face, 0);
      ASSERT_LT(p.face, m.faces.rows());
      EXPECT_NEAR(p.bary.sum(), 1.0, 1e-9);
      EXPECT_GE(p.bary.minCoeff(), -1e-9);
      worst = std::max(worst, p.distance_m), mean += p.distance_m / 468;
    }
    const char* name = official ? "golden SMPL-X" : "default model";
    std::cout << name << ": scale " << c.scale << " m/cm, anchors after the similarity " << 1000 * c.anchor_rms_m
              << " mm rms, embedded anchors " << 1000 * c.embedded_anchor_rms_m << " mm rms; points off the surface "
              << 1000 * mean << " mm mean, " << 1000 * worst << " mm worst; " << c.head_faces << " head faces\n";
    // A real face is 14-20 cm tall: the canonical mesh's 17.7 cm scaled to it.
    // The golden file's geometry is random (its landmarks are not a face), so
    // only the default model's registration can be held to a face's numbers.
    if (official) continue;
    EXPECT_GT(c.scale * 17.7, 0.10) << name;
    EXPECT_LT(c.scale * 17.7, 0.25) << name;
    EXPECT_LT(c.embedded_anchor_rms_m, 0.004) << name;
    EXPECT_LT(mean, 0.003) << name;
    EXPECT_LT(worst, 0.015) << name;
  }
}

TEST(FaceMeshOnModel, TheMeshKeepsItsShapeAndSymmetry) {
  const smplx::Model& m = model(false);  // the default model's face is symmetric; the golden file's is random
  const FaceMeshCorrespondence c = register_face_mesh(m, canonical());
  const formats::CanonicalFaceMesh& mesh = canonical();
  // Edge lengths on the model against the canonical mesh's, scaled: no edge collapses or stretches far.
  std::vector<double> ratio;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
      const double before = c.scale * (mesh.vertices[std::size_t(a)] - mesh.vertices[std::size_t(b)]).norm();
      const double after = (rest_position(m, c.points[std::size_t(a)]) - rest_position(m, c.points[std::size_t(b)])).norm();
      ratio.push_back(after / before);
    }
  std::sort(ratio.begin(), ratio.end());
  const double p5 = ratio[ratio.size() / 20], p50 = ratio[ratio.size() / 2], p95 = ratio[ratio.size() * 19 / 20];
  std::cout << "edge length on the model / canonical: 5% " << p5 << ", median " << p50 << ", 95% " << p95 << "\n";
  EXPECT_GT(p5, 0.3);
  EXPECT_LT(p95, 3.0);
  EXPECT_GT(p50, 0.6);
  EXPECT_LT(p50, 1.6);
  // Mirror pairs (x -> -x in the canonical mesh) land mirrored on the model (x -> -x).
  std::vector<double> off;
  for (int i = 0; i < 468; ++i) {
    for (int j = 0; j < 468; ++j) {
      const Eigen::Vector3d a = mesh.vertices[std::size_t(i)], b = mesh.vertices[std::size_t(j)];
      if (std::abs(a.x() + b.x()) > 1e-4 || std::abs(a.y() - b.y()) > 1e-4 || std::abs(a.z() - b.z()) > 1e-4) continue;
      const Eigen::Vector3d pa = rest_position(m, c.points[std::size_t(i)]), pb = rest_position(m, c.points[std::size_t(j)]);
      off.push_back((pa - Eigen::Vector3d(-pb.x(), pb.y(), pb.z())).norm());
    }
  }
  std::sort(off.begin(), off.end());
  const double median = off[off.size() / 2], worst = off.back();
  std::cout << off.size() << " mirrored point pairs: median " << 1000 * median << " mm, worst " << 1000 * worst
            << " mm from mirrored\n";
  EXPECT_GT(off.size(), 400u);
  EXPECT_LT(median, 0.002);
  EXPECT_LT(worst, 0.010);
}

TEST(FaceMeshOnModel, AModelWithoutFaceLandmarksIsRefused) {
  smplx::Model m = model(false);
  m.landmark_faces.clear();
  EXPECT_THROW(register_face_mesh(m, canonical()), std::invalid_argument);
}

}  // namespace
}  // namespace vkm::host::face
