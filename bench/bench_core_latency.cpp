// How far apart this machine's cores are: two threads pinned to CPUs 0 and 1
// hand a counter back and forth through one cache line, and the mean round
// trip is printed. Cores that share a cache answer in tens of nanoseconds;
// cores on different dies (or a VM's vCPUs there) in hundreds, which is what
// every line a lavapipe thread reads from the other thread's output costs
// (bench/README.md, "two cores that share no cache").
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

namespace {

constexpr long kRounds = 1'000'000;
alignas(64) std::atomic<long> counter{0};

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// Waits for the counter to reach each value of its parity and passes it on.
void play(long first) {
  for (long value = first; value < 2 * kRounds; value += 2) {
    while (counter.load(std::memory_order_acquire) != value) {
    }
    counter.store(value + 1, std::memory_order_release);
  }
}

}  // namespace

int main() {
  if (std::thread::hardware_concurrency() < 2) return std::puts("one CPU: nothing to measure"), 0;
  bool pinned = pin(0);
  std::thread other([&pinned] {
    pinned = pin(1) && pinned;
    play(1);
  });
  const auto start = std::chrono::steady_clock::now();
  play(0);
  other.join();
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
  std::printf("CPU 0 <-> CPU 1: %.0f ns a round trip of one cache line%s\n", ns / kRounds,
              pinned ? "" : " (threads not pinned)");
  return 0;
}
