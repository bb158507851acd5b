#pragma once
// Files appear complete or not at all: a writer writes "<stem>.partial<ext>"
// and renames it to its name when it is done (a rename within a folder is
// atomic), so an interrupted run never leaves a half-written file that looks
// finished. The extension is kept last for writers that choose the format by
// it (OpenCV's image and video writers).
#include <string>

namespace vkm::host::io {

std::string partial_path(const std::string& path);
// Renames partial_path(path) to path; throws naming the file on failure.
void commit(const std::string& path);

}  // namespace vkm::host::io
