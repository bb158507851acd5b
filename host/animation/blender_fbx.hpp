#pragma once
// FBX through Blender: FBX is a closed format, and Blender's exporter is the
// well-kept free one, so vkmocap drives it headless (`blender -b`) with the
// script it ships (scripts/blender/glb_to_fbx.py, built into the binary) to
// turn each .glb into an .fbx: the same skeleton, mesh, skin, animation and
// shape keys. Without Blender the FBX is skipped, not an error.
#include <optional>
#include <string>
#include <vector>

namespace vkm::host::animation {

// The Blender executable: $VKMOCAP_BLENDER, else `blender` on the PATH; none when neither runs.
std::optional<std::string> find_blender();

struct FbxJob {
  std::string glb, fbx;  // from, to
};

// Converts every job in one Blender run; each .fbx appears whole or not at all.
// Throws with Blender's last lines when it fails.
void glb_to_fbx(const std::string& blender, const std::vector<FbxJob>& jobs, double fps, const std::string& log_path);

// The script's text (what scripts/blender/glb_to_fbx.py holds).
const char* glb_to_fbx_script();

}  // namespace vkm::host::animation
