#include "host/animation/exporter.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <algorithm>
#include <cstdio>

#include "host/animation/animated_body.hpp"
#include "host/animation/blender_fbx.hpp"
#include "host/animation/bvh_writer.hpp"
#include "host/animation/gltf_writer.hpp"
#include "host/io/atomic_file.hpp"
#include "smplx/forward.hpp"

namespace vkm::host::animation {
namespace {

namespace fs = std::filesystem;

bool wants(const ExportRequest& r, const char* format) {
  return std::find(r.formats.begin(), r.formats.end(), format) != r.formats.end();
}

// Largest distance between the exported skeleton's joints and the run's own
// joints (E (joints_3d + transl)) over the track's frames, metres: what the
// one shape per track and float rounding leave.
double skeleton_error(const AnimatedBody& body, const TrackMotion& track) {
  const std::vector<int> map = smplx::openpose_joint_map(track.frames.front().joints_3d.rows() == 135);
  const Eigen::Matrix3d E = camera_to_export();
  double worst = 0;
  for (std::size_t i = 0; i < body.keys.size(); ++i) {
    const auto joints = posed_joints(body.rest, body.keys[i]);
    const TrackFrame& f = track.frames[i];
    for (std::size_t k = 0; k < map.size(); ++k)
      if (map[k] < smplx::kJoints)
        worst = std::max(worst, (E * (f.joints_3d.row(Eigen::Index(k)).transpose() + f.transl) -
                                 joints.row(map[k]).transpose()).norm());
  }
  return worst;
}

std::string mm(double metres) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f mm", metres * 1000);
  return s;
}

}  // namespace

std::vector<std::string> parse_formats(const std::string& list) {
  std::vector<std::string> formats;
  std::stringstream in(list);
  for (std::string f; std::getline(in, f, ',');) {
    if (f != "glb" && f != "bvh" && f != "fbx")
      throw std::invalid_argument("unknown export format '" + f + "' (glb, bvh or fbx, comma-separated)");
    if (std::find(formats.begin(), formats.end(), f) == formats.end()) formats.push_back(f);
  }
  if (formats.empty()) throw std::invalid_argument("no export format given (glb, bvh or fbx, comma-separated)");
  return formats;
}

ExportReport export_tracks(const smplx::Model& model, const TracksFile& tracks, const ExportRequest& request) {
  if (tracks.tracks.empty()) throw std::runtime_error("no tracked people to export (the run found no one)");
  ExportReport report;
  std::optional<std::string> blender;
  if (wants(request, "fbx")) {
    blender = find_blender();
    if (!blender)
      report.notes.push_back("FBX skipped: Blender is not installed (Debian: apt install blender; or set VKMOCAP_BLENDER "
                             "to its path); the .glb imports into Blender and Unity as it is");
  }
  std::vector<FbxJob> fbx_jobs;
  std::vector<std::string> temporary_glbs;
  int exported = 0;
  for (const TrackMotion& track : tracks.tracks) {
    const std::string who = "person " + std::to_string(track.person_id);
    if (int(track.frames.size()) < request.min_frames) {
      report.notes.push_back(who + " skipped: seen in " + std::to_string(track.frames.size()) + " frame(s), fewer than " +
                             std::to_string(request.min_frames) + " (no motion to export)");
      continue;
    }
    const AnimatedBody body = animate_track(model, track, tracks.fps);
    const std::string base = (fs::path(request.out_dir) / (request.stem + "_person" + std::to_string(track.person_id))).string();
    if (wants(request, "glb")) write_glb(base + ".glb", body), report.written.push_back(base + ".glb");
    if (wants(request, "bvh")) write_bvh(base + ".bvh", body), report.written.push_back(base + ".bvh");
    if (blender) {
      std::string glb = base + ".glb";
      if (!wants(request, "glb")) {  // Blender reads the .glb: a temporary one
        glb = io::partial_path(base + ".for_fbx.glb");
        write_glb(glb, body);
        temporary_glbs.push_back(glb);
      }
      fbx_jobs.push_back({glb, base + ".fbx"});
    }
    report.notes.push_back(who + ": " + std::to_string(track.frames.size()) + " frames (" +
                           std::to_string(track.frames.front().frame) + "-" + std::to_string(track.frames.back().frame) +
                           "), skeleton joints within " + mm(skeleton_error(body, track)) + " of the run's");
    ++exported;
  }
  if (exported == 0) {
    std::string why;
    for (const std::string& note : report.notes) why += "; " + note;
    throw std::runtime_error("nothing to export: every track is shorter than " + std::to_string(request.min_frames) +
                             " frames" + why);
  }
  if (blender && !fbx_jobs.empty()) {
    try {
      glb_to_fbx(*blender, fbx_jobs, tracks.fps, (fs::path(request.out_dir) / (request.stem + "_blender.log")).string());
    } catch (...) {
      for (const std::string& t : temporary_glbs) fs::remove(t);
      throw;
    }
    for (const FbxJob& j : fbx_jobs) report.written.push_back(j.fbx);
  }
  for (const std::string& t : temporary_glbs) fs::remove(t);
  return report;
}

}  // namespace vkm::host::animation
