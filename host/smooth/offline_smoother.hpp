#pragma once
// --smooth offline as one stage: a frame's tracked detections go through the
// keypoint window (keypoint_window.hpp), are estimated (crops, regression,
// fit: whatever `estimate` does), and the results go through the parameter
// window (window_smoother.hpp). Frames come out in order, 2 x half a window
// later, their parameters smoothed and not yet posed.
#include <functional>
#include <vector>

#include "host/frame_result.hpp"
#include "host/smooth/keypoint_window.hpp"
#include "host/smooth/window_smoother.hpp"

namespace vkm::host::smooth {

// The fit's temporal term under --smooth offline (fit::FitWeights::warm_pose;
// the pipeline sets it): the keypoints it fits are already smoothed over
// time, and its pull toward the person's fit in the previous frame, which
// only looks back, mostly lags. At 3 instead of 10 the fit follows the
// smoothed keypoints closer: on vtest.avi, with the keypoint window as it
// was then (linear, lambda 0.2), 2.65% jitter at 2.07% keypoint error
// instead of 2.62% at 2.20% (bench/README.md); the optimisation takes a
// quarter to a third longer.
inline constexpr double kOfflineWarmPoseWeight = 3;

class OfflineSmoother {
 public:
  // The people of `frame` (smoothed, tracked) estimated: the pipeline's
  // estimate_tracked().
  using Estimate = std::function<std::vector<PersonResult>(const FrameResult& frame, const std::vector<PersonDetection>& people)>;

  OfflineSmoother(double fps, Estimate estimate)
      : keypoints_(KeypointWindow::for_fps(fps)), parameters_(WindowSmoother::for_fps(fps)), estimate_(std::move(estimate)) {}

  // The next frame and its tracked people; returns the frames now complete.
  std::vector<FrameResult> push(FrameResult frame, std::vector<PersonDetection> people);
  // The sequence ended: every frame still held.
  std::vector<FrameResult> finish();

 private:
  KeypointWindow keypoints_;
  WindowSmoother parameters_;
  Estimate estimate_;

  void drain_keypoints(bool flushing, std::vector<FrameResult>& out);
};

}  // namespace vkm::host::smooth
