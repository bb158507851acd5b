#pragma once
// The bookkeeping both offline windows share (keypoint_window.hpp,
// window_smoother.hpp): entries pushed in frame order onto a deque, each
// handed out once `half_window` later ones are in (or at the end), the last
// `half_window` handed out kept for the windows of the frames after them.
// An entry is any struct with `FrameResult frame` and `bool returned`.
#include <algorithm>
#include <cstddef>
#include <deque>
#include <optional>
#include <utility>

#include "host/frame_result.hpp"

namespace vkm::host::smooth {

// The index of the oldest entry not yet handed out, once its window is
// complete (with `flushing`, the sequence ended: at once), or nothing.
template <class Entry>
std::optional<std::size_t> next_ready(const std::deque<Entry>& entries, int half_window, bool flushing) {
  const auto next = std::find_if(entries.begin(), entries.end(), [](const Entry& e) { return !e.returned; });
  if (next == entries.end()) return std::nullopt;
  const std::size_t index = std::size_t(next - entries.begin());
  if (!flushing && entries.size() - index - 1 < std::size_t(half_window)) return std::nullopt;
  return index;
}

// The entries a window around `index` spans, first and last.
inline std::pair<int, int> window_around(std::size_t index, std::size_t size, int half_window) {
  return {std::max(0, int(index) - half_window), std::min(int(size) - 1, int(index) + half_window)};
}

// Hands entry `index` out: its frame moved out, the entry marked, and the
// entries no later window reaches dropped (handed-out ones are a prefix).
template <class Entry>
FrameResult hand_out(std::deque<Entry>& entries, std::size_t index, int half_window) {
  Entry& entry = entries[index];
  FrameResult frame = std::move(entry.frame);
  entry.frame = FrameResult{};
  entry.returned = true;
  for (std::size_t returned = index + 1; returned > std::size_t(half_window); --returned) entries.pop_front();
  return frame;
}

}  // namespace vkm::host::smooth
