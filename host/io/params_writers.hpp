#pragma once
// Per-frame results under the output folder, one file per frame:
//   <name>.json  people: SMPL-X parameters under the smplx package's names,
//                boxes, cameras, joints in OpenPose order, keypoints;
//   <name>.npz   the same arrays, one row per person.
#include <string>

#include "host/io/frame_writer.hpp"

namespace vkm::host::io {

class ParamsJsonWriter final : public FrameWriter {
 public:
  explicit ParamsJsonWriter(std::string out_dir) : dir_(std::move(out_dir)) {}
  void write(const FrameResult& frame) override;

 private:
  std::string dir_;
};

class ParamsNpzWriter final : public FrameWriter {
 public:
  explicit ParamsNpzWriter(std::string out_dir) : dir_(std::move(out_dir)) {}
  void write(const FrameResult& frame) override;

 private:
  std::string dir_;
};

}  // namespace vkm::host::io
