#pragma once
// The offline smoother's second half (--smooth offline): zero-phase
// smoothing of each tracked person's fitted parameters over a window of
// frames around each frame, so no lag, at the price of `half_window` frames
// of delay (a fixed-lag smoother; the whole video is never held). The first
// half (keypoint_window.hpp) smoothed the detections the fit followed; this
// one takes some of the jitter the fit adds on its own, and gives each
// track one shape.
//
// Each quantity (rotations as quaternions aligned to the centre frame's,
// expression, the camera in motion_vector.hpp's coordinates) is replaced by
// the centre value of a Whittaker smoother (whittaker.hpp) over the track's
// raw values in the window: closeness to the per-frame fits against their
// acceleration, which is what jitter is (bench/README.md: alone, at the same
// closeness it leaves a quarter less jitter than the local quadratic,
// Savitzky-Golay, this replaced). Near a track's ends or gaps it uses the
// frames there are (one frame alone is kept). Betas: the mean of every raw
// value of the track pushed so far, the window's future included.
#include <deque>
#include <map>
#include <optional>

#include "host/frame_result.hpp"
#include "host/smooth/track_shape.hpp"
#include "host/track/track_memory.hpp"

namespace vkm::host::smooth {

class WindowSmoother {
 public:
  // lambda in frames^4 (the penalty is on accelerations per frame^2).
  WindowSmoother(int half_window, double lambda) : half_window_(half_window), lambda_(lambda) {}
  // --offline's setting for a video of `fps` frames per second, after the
  // keypoint window: lambda 0.065 at 10 frames/s (bench/README.md), scaled
  // as fps^4 so that the response, 1 / (1 + lambda (2 - 2 cos w)^2) at w rad
  // per frame, stays about the same in Hz well below the frame rate (at 10
  // frames/s 1 Hz keeps 99%, 2 Hz 89%, 5 Hz half), and a window of 0.4 s
  // each side (at least 4 frames, at most 32: whittaker.hpp).
  static WindowSmoother for_fps(double fps);

  // The next frame of the sequence, its parameters as integration left them.
  void push(FrameResult frame);
  // The oldest frame not yet returned, smoothed, once `half_window` later
  // frames have been pushed; with `flushing` (the sequence ended), whatever remains.
  std::optional<FrameResult> pop(bool flushing = false);

  // The weights that give the smoothed value at offset 0 from the values at
  // `offsets` (increasing, 0 among them): the centre's row of
  // (I + lambda D^T D)^-1, D the second divided differences; public for tests.
  static Eigen::VectorXd centre_weights(const std::vector<int>& offsets, double lambda);

 private:
  struct Sample {
    Eigen::VectorXd rotations;  // 4 * kRotations
    Eigen::VectorXd expression;
    std::optional<Eigen::Vector3d> camera;
  };
  struct Entry {
    FrameResult frame;
    std::map<int, Sample> raw;  // by track id
    bool returned = false;
  };
  struct TrackState {
    double scale_ref = 0;  // the camera's S when the track started
    TrackShape shape;
  };
  // Frames a track may go unseen: the tracker's patience (15 frames), and
  // never less than the window reaches (the state is read half a window late).
  static constexpr int kTrackerPatience = 15;
  int half_window_;
  double lambda_;
  std::deque<Entry> entries_;  // up to half_window_ returned ones kept for their raw values
  long pushed_ = 0;            // frames pushed so far
  track::TrackMemory<TrackState> tracks_{double(kTrackerPatience + half_window_)};

  void smooth(Entry& entry, std::size_t index);
};

}  // namespace vkm::host::smooth
