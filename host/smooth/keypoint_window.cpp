#include "host/smooth/keypoint_window.hpp"

#include <algorithm>
#include <cmath>

#include "host/smooth/fixed_lag.hpp"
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

// The robust smoother of the keypoints and 3D body points: the detector
// misplaces a point for a frame now and then (a foot, the legs' left and
// right swapped), and the mean distance from the detections is what the fit
// is judged by (whittaker.hpp: robust_whittaker_centre).
struct RobustWindow {
  const std::vector<int>& offsets;
  double lambda;
};

// Each of `count` points of the centre sample smoothed over the samples:
// sample s's point k weighs weight(s, k) (where the centre's is 0 the point
// is left as it is) and is value(s, k), read only where it weighs;
// set(k, smoothed) writes it. By `coefficients` (linear, CentreWeights) or
// by a RobustWindow.
template <int D, class Weight, class Value, class Set>
void smooth_points(std::size_t count, const Samples& samples, std::size_t centre, CentreWeights& coefficients,
                   Weight weight, Value value, Set set) {
  Eigen::VectorXd w(Eigen::Index(samples.size()));
  for (std::size_t k = 0; k < count; ++k) {
    for (std::size_t i = 0; i < samples.size(); ++i) w[Eigen::Index(i)] = weight(*samples[i], k);
    if (w[Eigen::Index(centre)] <= 0) continue;  // not seen in this frame: stays unseen
    const std::optional<Eigen::VectorXd>& c = coefficients(w);
    if (!c) continue;
    Eigen::Matrix<double, D, 1> v = Eigen::Matrix<double, D, 1>::Zero();
    for (std::size_t i = 0; i < samples.size(); ++i)
      if ((*c)[Eigen::Index(i)] != 0) v += (*c)[Eigen::Index(i)] * value(*samples[i], k);  // weight 0: maybe no point
    set(k, v);
  }
}

template <int D, class Weight, class Value, class Set>
void smooth_points(std::size_t count, const Samples& samples, std::size_t centre, const RobustWindow& window,
                   Weight weight, Value value, Set set) {
  const Eigen::Index n = Eigen::Index(samples.size());
  Eigen::VectorXd w(n);
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(n, D);
  for (std::size_t k = 0; k < count; ++k) {
    for (std::size_t i = 0; i < samples.size(); ++i) w[Eigen::Index(i)] = weight(*samples[i], k);
    if (w[Eigen::Index(centre)] <= 0) continue;
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (w[Eigen::Index(i)] > 0) y.row(Eigen::Index(i)) = value(*samples[i], k).transpose();  // rows of weight 0 are not used
    if (const std::optional<Eigen::VectorXd> v = robust_whittaker_centre(window.offsets, w, window.lambda, y))
      set(k, Eigen::Matrix<double, D, 1>(*v));
  }
}

// Points `field`, each weighted by its confidence (0 in a sample whose list
// is not as long as the centre's).
template <class Smoother>
void smooth_keypoints(std::vector<Keypoint> PersonDetection::*field, const Samples& samples, std::size_t centre,
                      Smoother& smoother, PersonDetection& out) {
  const std::size_t count = (samples[centre]->*field).size();
  smooth_points<2>(
      count, samples, centre, smoother,
      [&](const PersonDetection& s, std::size_t k) {
        const std::vector<Keypoint>& points = s.*field;
        return points.size() == count ? std::max(0.0, double(points[k].confidence)) : 0.0;
      },
      [&](const PersonDetection& s, std::size_t k) { return Eigen::Vector2d((s.*field)[k].x, (s.*field)[k].y); },
      [&](std::size_t k, const Eigen::Vector2d& v) { (out.*field)[k].x = float(v[0]), (out.*field)[k].y = float(v[1]); });
}

// The 3D body points, weighted by their keypoints' confidences.
void smooth_world(const Samples& samples, std::size_t centre, const RobustWindow& window, PersonDetection& out) {
  const std::size_t count = samples[centre]->world.size();
  smooth_points<3>(
      count, samples, centre, window,
      [&](const PersonDetection& s, std::size_t k) {
        return s.world.size() == count && k < s.keypoints.size() ? std::max(0.0, double(s.keypoints[k].confidence)) : 0.0;
      },
      [](const PersonDetection& s, std::size_t k) { return s.world[k].cast<double>(); },
      [&](std::size_t k, const Eigen::Vector3d& v) { out.world[k] = v.cast<float>(); });
}

// A box (`box_of` a sample, none where it has none), each sample weighing 1
// where it has one; kept where the centre has none.
template <class BoxOf>
void smooth_box(const Samples& samples, std::size_t centre, CentreWeights& coefficients, BoxOf box_of,
                std::optional<Box>& out) {
  smooth_points<4>(
      1, samples, centre, coefficients,
      [&](const PersonDetection& s, std::size_t) { return box_of(s) ? 1.0 : 0.0; },
      [&](const PersonDetection& s, std::size_t) {
        const Box b = *box_of(s);
        return Eigen::Vector4d(b.x, b.y, b.w, b.h);
      },
      [&](std::size_t, const Eigen::Vector4d& b) {
        // A box keeps a positive size (the weights can overshoot at a sharp turn).
        if (b[2] > 0 && b[3] > 0) out = Box{b[0], b[1], b[2], b[3]};
      });
}

}  // namespace

KeypointWindow KeypointWindow::for_fps(double fps) {
  return KeypointWindow(offline_half_window(fps), 0.17 * std::pow(fps / 10, 4));
}

void KeypointWindow::push(FrameResult frame, std::vector<PersonDetection> people) {
  entries_.push_back({std::move(frame), std::move(people), false});
}

std::optional<KeypointWindow::Ready> KeypointWindow::pop(bool flushing) {
  const std::optional<std::size_t> index = next_ready(entries_, half_window_, flushing);
  if (!index) return std::nullopt;
  std::vector<PersonDetection> people = smoothed(*index);
  return Ready{hand_out(entries_, *index, half_window_), std::move(people)};
}

std::vector<PersonDetection> KeypointWindow::smoothed(std::size_t index) const {
  std::vector<PersonDetection> people = entries_[index].raw;
  const auto [first, last] = window_around(index, entries_.size(), half_window_);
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
    // The 137 keypoints (body, hands and the 70 face points) and the 3D body
    // points robustly; the face mesh and irises (468 + 10 points a face,
    // whose noise is a tenth of the body's: bench/README.md, a still person)
    // and the boxes linearly, by the weights their points share.
    const RobustWindow robust{offsets, lambda_};
    CentreWeights coefficients(offsets, lambda_);
    smooth_keypoints(&PersonDetection::keypoints, samples, centre, robust, person);
    smooth_keypoints(&PersonDetection::face_mesh, samples, centre, coefficients, person);
    smooth_keypoints(&PersonDetection::iris, samples, centre, coefficients, person);
    smooth_world(samples, centre, robust, person);
    std::optional<Box> body = person.body;
    smooth_box(samples, centre, coefficients, [](const PersonDetection& d) { return std::optional<Box>(d.body); }, body);
    person.body = *body;
    smooth_box(samples, centre, coefficients, [](const PersonDetection& d) { return d.left_hand; }, person.left_hand);
    smooth_box(samples, centre, coefficients, [](const PersonDetection& d) { return d.right_hand; }, person.right_hand);
  }
  return people;
}

}  // namespace vkm::host::smooth
