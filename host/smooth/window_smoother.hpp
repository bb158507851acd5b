#pragma once
// The offline smoother (--offline): zero-phase smoothing of each tracked
// person's parameters over a window of frames around each frame, so no lag,
// at the price of `half_window` frames of delay (a fixed-lag smoother; the
// whole video is never held).
//
// Each quantity (rotations as quaternions aligned to the centre frame's,
// expression, the camera in motion_vector.hpp's coordinates) is replaced by a
// local quadratic fitted by least squares to the track's raw values in the
// window (Savitzky-Golay): noise falls as with a moving average, but a
// quadratic passes through a swing's turning point without flattening it.
// Near a track's ends or gaps, the fit uses the frames there are (a line for
// two, the value itself for one). Betas: the mean of every raw value of the
// track pushed so far, the window's future included.
#include <deque>
#include <map>
#include <optional>

#include "host/frame_result.hpp"
#include "host/smooth/track_shape.hpp"
#include "host/track/track_memory.hpp"

namespace vkm::host::smooth {

class WindowSmoother {
 public:
  explicit WindowSmoother(int half_window) : half_window_(half_window) {}

  // The next frame of the sequence, its parameters as integration left them.
  void push(FrameResult frame);
  // The oldest frame not yet returned, smoothed, once `half_window` later
  // frames have been pushed; with `flushing` (the sequence ended), whatever remains.
  std::optional<FrameResult> pop(bool flushing = false);

  // The weights that give a local polynomial's value at offset 0 from values
  // at `offsets` (least squares, degree min(2, count - 1)); public for tests.
  static Eigen::VectorXd center_weights(const std::vector<int>& offsets);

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
  std::deque<Entry> entries_;  // up to half_window_ returned ones kept for their raw values
  long pushed_ = 0;            // frames pushed so far
  track::TrackMemory<TrackState> tracks_{double(kTrackerPatience + half_window_)};

  void smooth(Entry& entry, std::size_t index);
};

}  // namespace vkm::host::smooth
