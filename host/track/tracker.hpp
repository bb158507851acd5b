#pragma once
// The tracking stage: gives every person of a video (or a folder of frames) a
// `track_id` that stays with them from frame to frame.
//
// Each live track predicts where its body box is now (constant velocity of the
// box, from its last two matched frames) and is matched to this frame's people
// by a similarity that is the predicted box's IoU with the person's box, and,
// where both carry body keypoints, the keypoints' agreement (COCO's OKS form
// with a tolerance of a tenth of the box) averaged in. Pairs are taken best
// first (greedy: at most a handful of people, and a pair below
// `min_similarity` never matches). A track unmatched for `max_missed` frames
// ends (short occlusions survive); an unmatched person starts a new id.
// Ids are never reused.
#include <vector>

#include "host/person.hpp"

namespace vkm::host::track {

struct TrackerOptions {
  int max_missed = 15;          // frames a track may go unseen (half a second at 30 fps)
  double min_similarity = 0.2;  // below it, a person and a track are not the same
};

class Tracker {
 public:
  explicit Tracker(TrackerOptions options = {}) : options_(options) {}

  // Sets every person's `track_id`; people already carrying one keep it.
  void assign(std::vector<PersonDetection>& people);
  void reset() { tracks_.clear(); }
  int tracks_started() const { return next_id_; }

  // The similarity used for matching, in [0, 1] (public for its tests).
  static double similarity(const Box& predicted, const std::vector<Keypoint>& track_points, const PersonDetection& p);

 private:
  struct Track {
    int id = 0;
    Box box, previous_box;        // last two matched boxes
    bool has_previous = false;
    int missed = 0;               // frames since it was last matched
    std::vector<Keypoint> points; // body keypoints at the last match
    Box predicted() const;
  };
  TrackerOptions options_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
};

}  // namespace vkm::host::track
