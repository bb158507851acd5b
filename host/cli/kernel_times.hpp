#pragma once
// Where the time of a profiled call went (VKMOCAP_PROFILE=1): one line per
// kernel, slowest first, as `vkmocap infer --repeat` and `vkmocap regress` print it.
#include <iomanip>
#include <ostream>

#include "compute/sequence.hpp"

namespace vkm::cli {

inline void print_kernel_times(std::ostream& out, const Sequence& seq) {
  if (!seq.profiling()) return;
  for (const KernelTime& k : seq.kernel_times())
    out << "  kernel " << std::left << std::setw(18) << k.kernel << std::right << std::setw(4) << k.dispatches
        << " dispatches " << std::fixed << std::setprecision(2) << k.total_ms << " ms\n";
}

}  // namespace vkm::cli
