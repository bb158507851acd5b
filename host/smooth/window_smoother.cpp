#include "host/smooth/window_smoother.hpp"

#include <algorithm>
#include <cmath>

#include "host/smooth/fixed_lag.hpp"
#include "host/smooth/motion_vector.hpp"
#include "host/smooth/whittaker.hpp"

namespace vkm::host::smooth {

WindowSmoother WindowSmoother::for_fps(double fps) {
  return WindowSmoother(offline_half_window(fps), 0.065 * std::pow(fps / 10, 4));
}

Eigen::VectorXd WindowSmoother::centre_weights(const std::vector<int>& offsets, double lambda) {
  // Every sample of weight 1: never nothing (one sample weighs itself).
  return *whittaker_centre_weights(offsets, Eigen::VectorXd::Ones(Eigen::Index(offsets.size())), lambda);
}

void WindowSmoother::push(FrameResult frame) {
  Entry e;
  ++pushed_;
  tracks_.forget_stale(double(pushed_));
  for (const PersonResult& p : frame.people) {
    const int id = p.detection.track_id;
    if (id < 0) continue;
    TrackState& track = tracks_.seen(id, double(pushed_), [&p] { return TrackState{image_scale(p), {}}; });
    track.shape.add(p.params.betas);
    e.raw[id] = {rotation_quaternions(p.params), p.params.expression.cast<double>(), camera_coordinates(p, track.scale_ref)};
  }
  e.frame = std::move(frame);
  entries_.push_back(std::move(e));
}

std::optional<FrameResult> WindowSmoother::pop(bool flushing) {
  const std::optional<std::size_t> index = next_ready(entries_, half_window_, flushing);
  if (!index) return std::nullopt;
  smooth(entries_[*index], *index);
  return hand_out(entries_, *index, half_window_);
}

void WindowSmoother::smooth(Entry& entry, std::size_t index) {
  for (PersonResult& person : entry.frame.people) {
    const int id = person.detection.track_id;
    const auto centre = entry.raw.find(id);
    const TrackState* track = tracks_.find(id);  // seen at most half a window ago, so remembered
    if (id < 0 || centre == entry.raw.end() || !track) continue;
    // The track's raw samples in the window, by offset from this frame.
    std::vector<int> offsets;
    std::vector<const Sample*> samples;
    const auto [first, last] = window_around(index, entries_.size(), half_window_);
    for (int i = first; i <= last; ++i) {
      const auto s = entries_[std::size_t(i)].raw.find(id);
      if (s == entries_[std::size_t(i)].raw.end()) continue;
      offsets.push_back(i - int(index));
      samples.push_back(&s->second);
    }
    const Eigen::VectorXd w = centre_weights(offsets, lambda_);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(4 * kRotations), x = Eigen::VectorXd::Zero(centre->second.expression.size());
    for (std::size_t k = 0; k < samples.size(); ++k) {
      Eigen::VectorXd aligned = samples[k]->rotations;
      for (int r = 0; r < kRotations; ++r)
        if (aligned.segment<4>(4 * r).dot(centre->second.rotations.segment<4>(4 * r)) < 0)
          aligned.segment<4>(4 * r) *= -1;
      q += w[Eigen::Index(k)] * aligned;
      x += w[Eigen::Index(k)] * samples[k]->expression;
    }
    set_rotations(person.params, q);
    person.params.expression = x.cast<float>();
    // The camera: the same fit over the samples that have one.
    std::vector<int> camera_offsets;
    std::vector<Eigen::Vector3d> cameras;
    for (std::size_t k = 0; k < samples.size(); ++k)
      if (samples[k]->camera) camera_offsets.push_back(offsets[k]), cameras.push_back(*samples[k]->camera);
    if (centre->second.camera && !cameras.empty()) {
      const Eigen::VectorXd wc = centre_weights(camera_offsets, lambda_);
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < cameras.size(); ++k) c += wc[Eigen::Index(k)] * cameras[k];
      set_camera(person, c, track->scale_ref);
    }
    person.params.betas = track->shape.mean();
  }
}

}  // namespace vkm::host::smooth
