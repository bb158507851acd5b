#include "host/track/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace vkm::host::track {
namespace {

double iou(const Box& a, const Box& b) {
  const double x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const double x1 = std::min(a.x + a.w, b.x + b.w), y1 = std::min(a.y + a.h, b.y + b.h);
  const double inter = std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0);
  const double uni = a.w * a.h + b.w * b.h - inter;
  return uni > 0 ? inter / uni : 0.0;
}

constexpr float kConfident = 0.3f;

}  // namespace

Box Tracker::Track::predicted() const {
  if (!has_previous) return box;
  // Constant velocity over the frames since the last match (missed + 1).
  const double steps = missed + 1;
  Box p = box;
  p.x += steps * (box.x - previous_box.x);
  p.y += steps * (box.y - previous_box.y);
  return p;
}

double Tracker::similarity(const Box& predicted, const std::vector<Keypoint>& track_points, const PersonDetection& p) {
  const double overlap = iou(predicted, p.body);
  // Keypoint agreement: exp(-d^2 / (2 sigma^2)) over the body points both
  // saw, sigma a tenth of the box's long side.
  const std::size_t n = std::min({track_points.size(), p.keypoints.size(), kBodyKeypoints});
  double sum = 0;
  int count = 0;
  const double sigma = 0.1 * std::max(p.body.w, p.body.h);
  for (std::size_t k = 0; k < n && sigma > 0; ++k) {
    const Keypoint &a = track_points[k], &b = p.keypoints[k];
    if (a.confidence < kConfident || b.confidence < kConfident) continue;
    const double dx = a.x - b.x, dy = a.y - b.y;
    sum += std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
    ++count;
  }
  if (count < 3) return overlap;
  return 0.5 * (overlap + sum / count);
}

void Tracker::assign(std::vector<PersonDetection>& people) {
  // Every (track, person) pair worth matching, best first.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const Box predicted = tracks_[t].predicted();
    for (std::size_t p = 0; p < people.size(); ++p) {
      if (people[p].track_id >= 0) continue;
      const double s = similarity(predicted, tracks_[t].points, people[p]);
      if (s >= options_.min_similarity) pairs.emplace_back(s, t, p);
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
  std::vector<bool> track_taken(tracks_.size(), false), person_taken(people.size(), false);
  for (const auto& [s, t, p] : pairs) {
    if (track_taken[t] || person_taken[p]) continue;
    track_taken[t] = person_taken[p] = true;
    people[p].track_id = tracks_[t].id;
  }
  // Tracks not seen this frame age; those unseen too long end.
  for (std::size_t t = 0; t < tracks_.size(); ++t)
    if (!track_taken[t]) ++tracks_[t].missed;
  // New people start tracks (in the frame's order, so ids follow it).
  std::vector<Track> next;
  for (const Track& t : tracks_)
    if (t.missed <= options_.max_missed) next.push_back(t);
  tracks_ = std::move(next);
  for (PersonDetection& person : people) {
    auto it = std::find_if(tracks_.begin(), tracks_.end(), [&](const Track& t) { return t.id == person.track_id; });
    if (it == tracks_.end()) {
      if (person.track_id < 0) person.track_id = next_id_++;
      else next_id_ = std::max(next_id_, person.track_id + 1);
      Track t;
      t.id = person.track_id;
      t.box = person.body;
      t.points.assign(person.keypoints.begin(), person.keypoints.begin() + std::min(person.keypoints.size(), kBodyKeypoints));
      tracks_.push_back(std::move(t));
      continue;
    }
    it->previous_box = it->box;
    it->has_previous = true;
    // The velocity is per frame: spread a gap's motion over its frames.
    if (it->missed > 0) {
      const double steps = it->missed + 1;
      it->previous_box.x = person.body.x - (person.body.x - it->box.x) / steps;
      it->previous_box.y = person.body.y - (person.body.y - it->box.y) / steps;
    }
    it->box = person.body;
    it->missed = 0;
    it->points.assign(person.keypoints.begin(), person.keypoints.begin() + std::min(person.keypoints.size(), kBodyKeypoints));
  }
}

}  // namespace vkm::host::track
