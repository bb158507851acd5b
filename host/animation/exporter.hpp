#pragma once
// The export stage: a finished run's per-track file becomes, per person,
// `<stem>_person<ID>.glb`, `.bvh` and (through Blender) `.fbx`. What
// `vkmocap run --export` does after the last frame and `vkmocap export` does
// from the files a run left.
#include <string>
#include <vector>

#include "host/animation/track_motion.hpp"
#include "smplx/model.hpp"

namespace vkm::host::animation {

struct ExportRequest {
  std::vector<std::string> formats;  // of "glb", "bvh", "fbx"
  std::string out_dir, stem;         // files are out_dir/<stem>_person<ID>.<format>
  int min_frames = 2;                // shorter tracks are not motion: skipped, and said so
};

struct ExportReport {
  std::vector<std::string> written;  // paths, in the order written
  std::vector<std::string> notes;    // what was skipped and why; per person, how close its skeleton is to the run's joints
};

// Throws (naming the file or the person) when nothing can be exported: no
// tracked people, every track too short, a body model that does not match,
// an unwritable folder. Files are whole or absent.
ExportReport export_tracks(const smplx::Model& model, const TracksFile& tracks, const ExportRequest& request);

// "glb,bvh" -> {"glb", "bvh"}; throws std::invalid_argument on an unknown name.
std::vector<std::string> parse_formats(const std::string& list);

}  // namespace vkm::host::animation
