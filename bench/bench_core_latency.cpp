// How far apart this machine's cores are: two threads pinned to the first
// two CPUs this process may use hand a counter back and forth through one cache line, and the mean round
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
#include <utility>

namespace {

constexpr long kRounds = 1'000'000;
alignas(64) std::atomic<long> counter{0};

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

// The first two CPUs of this process's affinity mask (-1 where there are not two).
std::pair<int, int> two_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return {-1, -1};
  int found[2] = {-1, -1}, n = 0;
  for (int cpu = 0; cpu < CPU_SETSIZE && n < 2; ++cpu)
    if (CPU_ISSET(cpu, &set)) found[n++] = cpu;
  return {found[0], found[1]};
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
  // Both threads spin: on one CPU each hand-off would wait for a time slice.
  const auto [a, b] = two_cpus();
  if (b < 0) return std::puts("fewer than two CPUs to run on: nothing to measure"), 0;
  if (!pin(a)) return std::puts("cannot pin a thread to a CPU: nothing measured"), 1;
  std::atomic<bool> pinned{true};
  std::thread other([&pinned, b = b] {
    if (!pin(b)) {
      pinned = false;
      counter.store(-1);  // (tells the main thread to stop)
      return;
    }
    play(1);
  });
  const auto start = std::chrono::steady_clock::now();
  for (long value = 0; value < 2 * kRounds; value += 2) {
    long seen;
    while ((seen = counter.load(std::memory_order_acquire)) != value && seen >= 0) {
    }
    if (seen < 0) break;
    counter.store(value + 1, std::memory_order_release);
  }
  other.join();
  if (!pinned) return std::puts("cannot pin a thread to a CPU: nothing measured"), 1;
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
  std::printf("CPU %d <-> CPU %d: %.0f ns a round trip of one cache line\n", a, b, ns / kRounds);
  return 0;
}
