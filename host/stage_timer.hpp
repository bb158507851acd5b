#pragma once
// Wall-clock time per pipeline stage, accumulated over frames (--profile).
#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace vkm::host {

class StageTimer {
 public:
  void add(const std::string& stage, double ms) {
    if (!totals_.count(stage)) order_.push_back(stage);
    totals_[stage] += ms;
    last_[stage] = ms;
  }
  // Stages in the order they first ran.
  const std::vector<std::string>& stages() const { return order_; }
  double total(const std::string& s) const { return totals_.count(s) ? totals_.at(s) : 0; }
  double last(const std::string& s) const { return last_.count(s) ? last_.at(s) : 0; }

 private:
  std::vector<std::string> order_;
  std::map<std::string, double> totals_, last_;
};

// Adds the time from its construction to its destruction to one stage.
class ScopedStage {
 public:
  ScopedStage(StageTimer& timer, std::string stage) : timer_(timer), stage_(std::move(stage)) {}
  ~ScopedStage() {
    timer_.add(stage_, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedStage(const ScopedStage&) = delete;
  ScopedStage& operator=(const ScopedStage&) = delete;

 private:
  StageTimer& timer_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace vkm::host
