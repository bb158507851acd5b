// The tracker: ids that stay with people through crossings and short
// occlusions, new ids for new people, none reused.
#include <gtest/gtest.h>

#include "host/track/tracker.hpp"

namespace vkm::host::track {
namespace {

// A standing figure's BODY_25 points inside its box (enough for the keypoint term).
PersonDetection person(double x, double y, double w, double h, bool with_points = true) {
  PersonDetection p;
  p.body = {x, y, w, h};
  if (with_points) {
    p.keypoints.resize(kOpenPoseKeypoints);
    for (std::size_t k = 0; k < kBodyKeypoints; ++k)
      p.keypoints[k] = {float(x + w * (0.3 + 0.4 * double(k % 5) / 4)), float(y + h * (0.05 + 0.9 * double(k) / 24)), 0.9f};
  }
  return p;
}

int id_at(const std::vector<PersonDetection>& people, double x, double y) {
  for (const PersonDetection& p : people)
    if (std::abs(p.body.x - x) < 1e-6 && std::abs(p.body.y - y) < 1e-6) return p.track_id;
  return -2;
}

TEST(Tracker, KeepsIdsOfTwoPeopleWhoCrossEachOther) {
  for (bool with_points : {true, false}) {
    Tracker tracker;
    int a = -1, b = -1;
    // A walks right and B left, 6 px a frame, boxes 60 x 160: they overlap
    // for frames 20..40 and swap places; the detector lists them in a
    // different order every other frame.
    for (int f = 0; f <= 60; ++f) {
      const double xa = 100 + 6.0 * f, xb = 460 - 6.0 * f;
      std::vector<PersonDetection> people{person(xa, 50 + 0.5 * f, 60, 160, with_points),
                                          person(xb, 55, 60, 160, with_points)};
      if (f % 2) std::swap(people[0], people[1]);
      tracker.assign(people);
      const double ya = 50 + 0.5 * f, yb = 55;
      if (f == 0) a = id_at(people, xa, ya), b = id_at(people, xb, yb);
      ASSERT_EQ(id_at(people, xa, ya), a) << "frame " << f << (with_points ? "" : " (boxes only)");
      ASSERT_EQ(id_at(people, xb, yb), b) << "frame " << f;
    }
    EXPECT_NE(a, b);
    EXPECT_EQ(tracker.tracks_started(), 2);
  }
}

void frames_without_anyone(Tracker& tracker, int frames) {
  for (int f = 0; f < frames; ++f) {
    std::vector<PersonDetection> none;
    tracker.assign(none);
  }
}

TEST(Tracker, SurvivesAShortOcclusionAndEndsALongOne) {
  TrackerOptions options;
  options.max_missed = 10;
  Tracker tracker(options);
  std::vector<PersonDetection> people{person(100, 50, 60, 160)};
  tracker.assign(people);
  const int id = people[0].track_id;
  // Moving 4 px a frame; unseen for 6 frames; back where the motion leads.
  for (int f = 1; f <= 3; ++f) {
    people = {person(100 + 4.0 * f, 50, 60, 160)};
    tracker.assign(people);
    EXPECT_EQ(people[0].track_id, id);
  }
  frames_without_anyone(tracker, 6);  // frames 4..9
  people = {person(100 + 4.0 * 10, 50, 60, 160)};
  tracker.assign(people);
  EXPECT_EQ(people[0].track_id, id) << "a 6-frame occlusion keeps the id";
  frames_without_anyone(tracker, 12);  // frames 11..22
  people = {person(100 + 4.0 * 23, 50, 60, 160)};
  tracker.assign(people);
  EXPECT_NE(people[0].track_id, id) << "a 12-frame absence (limit 10) starts a new track";
  EXPECT_GT(people[0].track_id, id) << "ids are never reused";
}

TEST(Tracker, NewPeopleGetNewIdsAndGivenIdsAreKept) {
  Tracker tracker;
  std::vector<PersonDetection> people{person(0, 0, 50, 100), person(300, 0, 50, 100)};
  tracker.assign(people);
  EXPECT_EQ(people[0].track_id, 0);
  EXPECT_EQ(people[1].track_id, 1);
  people = {person(2, 0, 50, 100), person(302, 0, 50, 100), person(600, 0, 50, 100)};
  tracker.assign(people);
  EXPECT_EQ(people[0].track_id, 0);
  EXPECT_EQ(people[1].track_id, 1);
  EXPECT_EQ(people[2].track_id, 2);
  // A detector's own id is kept, and later new ids do not collide with it.
  people = {person(4, 0, 50, 100), person(900, 0, 50, 100)};
  people[1].track_id = 7;
  tracker.assign(people);
  EXPECT_EQ(people[0].track_id, 0);
  EXPECT_EQ(people[1].track_id, 7);
  people = {person(1200, 0, 50, 100)};
  tracker.assign(people);
  EXPECT_EQ(people[0].track_id, 8);
}

TEST(Tracker, SimilarityIsOverlapAndKeypointAgreement) {
  const PersonDetection p = person(100, 50, 60, 160);
  EXPECT_NEAR(Tracker::similarity(p.body, p.keypoints, p), 1.0, 1e-9);
  EXPECT_NEAR(Tracker::similarity({1000, 50, 60, 160}, {}, p), 0.0, 1e-9);
  // Same box, the points of someone else (shifted by half the box): below a box-only match.
  const PersonDetection q = person(130, 50, 60, 160);
  EXPECT_LT(Tracker::similarity(p.body, q.keypoints, p), Tracker::similarity(p.body, {}, p));
}

}  // namespace
}  // namespace vkm::host::track
