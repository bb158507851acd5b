#pragma once
// Every output of a run is a FrameWriter: it is handed each finished frame in
// order and told when the run is over (writers of whole sequences, such as
// videos, need finish() to close their files). A new output format is a new
// FrameWriter and a line where the command composes its writers.
#include "host/frame_result.hpp"

namespace vkm::host::io {

class FrameWriter {
 public:
  virtual ~FrameWriter() = default;
  virtual void write(const FrameResult& frame) = 0;
  virtual void finish() {}
};

}  // namespace vkm::host::io
