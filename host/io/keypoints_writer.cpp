#include "host/io/keypoints_writer.hpp"

#include <filesystem>

#include "host/io/detections_json.hpp"

namespace vkm::host::io {

void KeypointsWriter::write(const FrameResult& frame) {
  write_openpose_json((std::filesystem::path(dir_) / (frame.name + "_keypoints.json")).string(), frame.detections);
}

}  // namespace vkm::host::io
