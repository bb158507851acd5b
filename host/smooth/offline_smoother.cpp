#include "host/smooth/offline_smoother.hpp"

namespace vkm::host::smooth {

std::vector<FrameResult> OfflineSmoother::push(FrameResult frame, std::vector<PersonDetection> people) {
  std::vector<FrameResult> out;
  keypoints_.push(std::move(frame), std::move(people));
  drain_keypoints(false, out);
  return out;
}

std::vector<FrameResult> OfflineSmoother::finish() {
  std::vector<FrameResult> out;
  drain_keypoints(true, out);
  while (auto ready = parameters_.pop(true)) out.push_back(std::move(*ready));
  return out;
}

void OfflineSmoother::drain_keypoints(bool flushing, std::vector<FrameResult>& out) {
  while (auto smoothed = keypoints_.pop(flushing)) {
    smoothed->frame.people = estimate_(smoothed->frame, smoothed->people);
    parameters_.push(std::move(smoothed->frame));
    while (auto ready = parameters_.pop()) out.push_back(std::move(*ready));
  }
}

}  // namespace vkm::host::smooth
