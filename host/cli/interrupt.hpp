#pragma once
// Ctrl-C and SIGTERM during a long run: the handler only records the signal;
// the frame loop checks it between frames, finishes the frame it is on,
// closes every writer (so an MP4 is playable and every file complete) and
// exits 128 + the signal (130 for SIGINT, 143 for SIGTERM).
#include <csignal>

namespace vkm::cli {

class InterruptGuard {
 public:
  InterruptGuard();   // installs the handlers for SIGINT and SIGTERM
  ~InterruptGuard();  // restores the previous ones
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // The signal received since construction, or 0.
  static int received();
  // 128 + the signal, the shell's convention for a process ended by it.
  static int exit_code() { return 128 + received(); }

 private:
  struct sigaction old_int_, old_term_;
};

}  // namespace vkm::cli
