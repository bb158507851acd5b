#pragma once
// The frame's detections as OpenPose JSON: <dir>/<name>_keypoints.json, in
// the order the detector gave them (what `--keypoints` reads back).
#include <string>

#include "host/io/frame_writer.hpp"

namespace vkm::host::io {

class KeypointsWriter final : public FrameWriter {
 public:
  explicit KeypointsWriter(std::string out_dir) : dir_(std::move(out_dir)) {}
  void write(const FrameResult& frame) override;

 private:
  std::string dir_;
};

}  // namespace vkm::host::io
