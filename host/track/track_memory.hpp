#pragma once
// What a later stage remembers of each tracked person between frames (the
// optimiser's last fit, a smoother's filter state), by track id, and the one
// rule for when it is forgotten: a track not seen for longer than `patience`
// (frames or seconds, as the owner counts time) starts over when it comes
// back, as does every track when time runs backwards (a new sequence).
// The tracker never reuses an id, so forgetting only frees memory and drops
// state that is too old to help.
#include <map>
#include <utility>

namespace vkm::host::track {

template <class State>
class TrackMemory {
 public:
  explicit TrackMemory(double patience) : patience_(patience) {}

  // Forgets the tracks last seen more than `patience` before `now`.
  void forget_stale(double now) {
    for (auto it = tracks_.begin(); it != tracks_.end();)
      it = now - it->second.last_seen > patience_ || now < it->second.last_seen ? tracks_.erase(it) : std::next(it);
  }

  // The state of track `id`, or nullptr when none is remembered.
  State* find(int id) {
    const auto it = tracks_.find(id);
    return it == tracks_.end() ? nullptr : &it->second.state;
  }

  // The state of track `id`, seen at `now`; a new one made by `make()` if it
  // was not remembered.
  template <class Make>
  State& seen(int id, double now, Make&& make) {
    auto it = tracks_.find(id);
    if (it == tracks_.end()) it = tracks_.emplace(id, Entry{make(), now}).first;
    it->second.last_seen = now;
    return it->second.state;
  }
  State& seen(int id, double now) {
    return seen(id, now, [] { return State{}; });
  }

  std::size_t size() const { return tracks_.size(); }

 private:
  struct Entry {
    State state;
    double last_seen;
  };
  double patience_;
  std::map<int, Entry> tracks_;
};

}  // namespace vkm::host::track
