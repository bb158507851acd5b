#include "host/smooth/keypoint_window.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "host/smooth/whittaker.hpp"

namespace vkm::host::smooth {
namespace {

// The coefficients for one weight pattern, kept while the next point has the
// same one (the face mesh's 468 points share one confidence, and steady
// keypoints share theirs across the window).
class CentreWeights {
 public:
  CentreWeights(const std::vector<int>& offsets, double lambda) : offsets_(offsets), lambda_(lambda) {}
  const std::optional<Eigen::VectorXd>& operator()(const Eigen::VectorXd& weights) {
    if (!known_ || weights != last_) {
      last_ = weights;
      coefficients_ = whittaker_centre_weights(offsets_, weights, lambda_);
      known_ = true;
    }
    return coefficients_;
  }

 private:
  const std::vector<int>& offsets_;
  double lambda_;
  bool known_ = false;
  Eigen::VectorXd last_;
  std::optional<Eigen::VectorXd> coefficients_;
};

using Samples = std::vector<const PersonDetection*>;

// Points `field` of the centre sample, each over the samples weighted by its
// confidence (0 in a sample whose list is not as long as the centre's).
void smooth_keypoints(std::vector<Keypoint> PersonDetection::*field, const Samples& samples, std::size_t centre,
                      CentreWeights& coefficients, PersonDetection& out) {
  const std::size_t count = (samples[centre]->*field).size();
  Eigen::VectorXd w(Eigen::Index(samples.size()));
  for (std::size_t k = 0; k < count; ++k) {
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const std::vector<Keypoint>& points = samples[i]->*field;
      w[Eigen::Index(i)] = points.size() == count ? std::max(0.0f, points[k].confidence) : 0.0;
    }
    if (w[Eigen::Index(centre)] <= 0) continue;  // not seen in this frame: stays unseen
    const std::optional<Eigen::VectorXd>& c = coefficients(w);
    if (!c) continue;
    double x = 0, y = 0;
    for (std::size_t i = 0; i < samples.size(); ++i)
      if ((*c)[Eigen::Index(i)] != 0) {
        const Keypoint& p = (samples[i]->*field)[k];
        x += (*c)[Eigen::Index(i)] * p.x, y += (*c)[Eigen::Index(i)] * p.y;
      }
    (out.*field)[k].x = float(x), (out.*field)[k].y = float(y);
  }
}

// The 3D body points, weighted by their keypoints' confidences.
void smooth_world(const Samples& samples, std::size_t centre, CentreWeights& coefficients, PersonDetection& out) {
  const std::size_t count = samples[centre]->world.size();
  Eigen::VectorXd w(Eigen::Index(samples.size()));
  for (std::size_t k = 0; k < count; ++k) {
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const PersonDetection& s = *samples[i];
      w[Eigen::Index(i)] = s.world.size() == count && k < s.keypoints.size() ? std::max(0.0f, s.keypoints[k].confidence) : 0.0;
    }
    if (w[Eigen::Index(centre)] <= 0) continue;
    const std::optional<Eigen::VectorXd>& c = coefficients(w);
    if (!c) continue;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < samples.size(); ++i)
      if ((*c)[Eigen::Index(i)] != 0) v += (*c)[Eigen::Index(i)] * samples[i]->world[k].cast<double>();  // weight 0: maybe no points
    out.world[k] = v.cast<float>();
  }
}

// A box (`box_of` a sample, none where it has none), each sample weighing 1
// where it has one; kept where the centre has none.
template <class BoxOf, class Set>
void smooth_box(const Samples& samples, std::size_t centre, CentreWeights& coefficients, BoxOf box_of, Set set) {
  Eigen::VectorXd w(Eigen::Index(samples.size()));
  for (std::size_t i = 0; i < samples.size(); ++i) w[Eigen::Index(i)] = box_of(*samples[i]) ? 1.0 : 0.0;
  if (w[Eigen::Index(centre)] <= 0) return;
  const std::optional<Eigen::VectorXd>& c = coefficients(w);
  if (!c) return;
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (const std::optional<Box> s = box_of(*samples[i])) b += (*c)[Eigen::Index(i)] * Eigen::Vector4d(s->x, s->y, s->w, s->h);
  // A box keeps a positive size (the weights can overshoot at a sharp turn).
  if (b[2] > 0 && b[3] > 0) set(Box{b[0], b[1], b[2], b[3]});
}

}  // namespace

KeypointWindow KeypointWindow::for_fps(double fps) {
  return KeypointWindow(offline_half_window(fps), 0.2 * std::pow(fps / 10, 4));
}

void KeypointWindow::push(FrameResult frame, std::vector<PersonDetection> people) {
  entries_.push_back({std::move(frame), std::move(people), false});
}

std::optional<KeypointWindow::Ready> KeypointWindow::pop(bool flushing) {
  const auto next = std::find_if(entries_.begin(), entries_.end(), [](const Entry& e) { return !e.returned; });
  if (next == entries_.end()) return std::nullopt;
  const std::size_t index = std::size_t(next - entries_.begin());
  if (!flushing && entries_.size() - index - 1 < std::size_t(half_window_)) return std::nullopt;
  Ready ready{std::move(next->frame), smoothed(index)};
  next->returned = true;
  next->frame = FrameResult{};
  // Returned entries are a prefix; keep the last half_window_ of them (a
  // later window reaches back that far).
  for (std::size_t returned = index + 1; returned > std::size_t(half_window_); --returned) entries_.pop_front();
  return ready;
}

std::vector<PersonDetection> KeypointWindow::smoothed(std::size_t index) const {
  std::vector<PersonDetection> people = entries_[index].raw;
  const int first = std::max(0, int(index) - half_window_);
  const int last = std::min(int(entries_.size()) - 1, int(index) + half_window_);
  for (PersonDetection& person : people) {
    if (person.track_id < 0) continue;
    // The track's raw detections in the window, by offset from this frame
    // (the tracker gives an id to one person of a frame; were there two,
    // both would take the first one's).
    std::vector<int> offsets;
    Samples samples;
    std::size_t centre = 0;
    for (int i = first; i <= last; ++i)
      for (const PersonDetection& d : entries_[std::size_t(i)].raw)
        if (d.track_id == person.track_id) {
          if (i == int(index)) centre = samples.size();
          offsets.push_back(i - int(index));
          samples.push_back(&d);
          break;
        }
    CentreWeights coefficients(offsets, lambda_);
    smooth_keypoints(&PersonDetection::keypoints, samples, centre, coefficients, person);
    smooth_keypoints(&PersonDetection::face_mesh, samples, centre, coefficients, person);
    smooth_keypoints(&PersonDetection::iris, samples, centre, coefficients, person);
    smooth_world(samples, centre, coefficients, person);
    smooth_box(samples, centre, coefficients, [](const PersonDetection& d) { return std::optional<Box>(d.body); },
               [&](const Box& b) { person.body = b; });
    smooth_box(samples, centre, coefficients, [](const PersonDetection& d) { return d.left_hand; },
               [&](const Box& b) { person.left_hand = b; });
    smooth_box(samples, centre, coefficients, [](const PersonDetection& d) { return d.right_hand; },
               [&](const Box& b) { person.right_hand = b; });
  }
  return people;
}

}  // namespace vkm::host::smooth
