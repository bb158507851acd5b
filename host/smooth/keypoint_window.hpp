#pragma once
// The offline smoother's first half (--smooth offline): zero-phase smoothing
// of each tracked person's detections over a window of frames around each
// frame, before the crops, the regression and the fit see them. The fit then
// follows the detector's motion without its frame-to-frame noise, smoothed in
// the space the noise lives in; the parameter window (window_smoother.hpp)
// then takes a little of what the fit adds (bench/README.md: the two, with
// the fit's weaker temporal term of offline_smoother.hpp, leave 2.14%
// jitter at 2.16% keypoint error on vtest.avi; the parameter window alone,
// with the old temporal term, 2.93% at 2.22%).
//
// Every coordinate of the 2D keypoints (OpenPose's 137), the 3D body points,
// the face mesh and the irises is replaced by the centre value of a Whittaker
// smoother (whittaker.hpp) over the track's detections in the window, each
// sample weighted by its confidence: a keypoint the detector barely saw pulls
// little, one it did not see (confidence 0) not at all, and a keypoint the
// centre frame did not see stays unseen. (A keypoint seen with confidence c
// throughout is smoothed as with lambda / c: the less sure, the smoother.)
// The 137 keypoints and the 3D body points are smoothed robustly (absolute,
// not squared, distances beyond a floor: robust_whittaker_centre), so a frame
// where the detector misplaced a foot or swapped the legs hardly pulls its
// neighbours; on vtest.avi that leaves 6% less jitter at the same keypoint
// error than the squared distances. The face mesh and irises, whose noise
// is a tenth of the body's, are smoothed linearly.
// The body and hand boxes are smoothed likewise (linearly, weight 1 where a
// frame has the box). Confidences are kept. Untracked people pass unchanged.
//
// It waits for `half_window` later frames; the frame's own `detections` stay
// as detected (what `<frame>_keypoints.json` records).
#include <deque>
#include <optional>
#include <vector>

#include "host/frame_result.hpp"

namespace vkm::host::smooth {

class KeypointWindow {
 public:
  // lambda in frames^4, as the parameter window (window_smoother.hpp).
  KeypointWindow(int half_window, double lambda) : half_window_(half_window), lambda_(lambda) {}
  // --smooth offline's setting for `fps` frames per second: lambda 0.17 at 10
  // frames/s (bench/README.md), scaled as fps^4 (the same response in Hz well
  // below the frame rate: the linear smoother's at 10 frames/s keeps 98% of
  // 1 Hz and half of 2.8 Hz; the robust one smooths noise within its floor
  // less), a window of 0.4 s each side (at least 4 frames, at most 32:
  // whittaker.hpp).
  static KeypointWindow for_fps(double fps);

  struct Ready {
    FrameResult frame;                   // as pushed
    std::vector<PersonDetection> people;  // the frame's tracked people, smoothed
  };
  // The next frame and its tracked people (track ids set; the order kept).
  void push(FrameResult frame, std::vector<PersonDetection> people);
  // The oldest frame not yet returned, once `half_window` later frames were
  // pushed; with `flushing` (the sequence ended), whatever remains.
  std::optional<Ready> pop(bool flushing = false);

 private:
  struct Entry {
    FrameResult frame;
    std::vector<PersonDetection> raw;
    bool returned = false;
  };
  int half_window_;
  double lambda_;
  std::deque<Entry> entries_;  // up to half_window_ returned ones kept for their raw values

  std::vector<PersonDetection> smoothed(std::size_t index) const;
};

}  // namespace vkm::host::smooth
