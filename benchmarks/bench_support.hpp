// Small helpers shared by the benchmark files: allocation counters and registration names.
#pragma once

#include <string>

#include <benchmark/benchmark.h>

#include "heap_counter.hpp"
#include "ibvs/ibvs.hpp"

namespace ibvs::bench {

/// Counts the heap allocations of a benchmark's timed loop and reports them per iteration
/// as the counter "allocs_per_step". Construct right before the loop, call report() right after.
class AllocationsPerStep {
 public:
  explicit AllocationsPerStep(benchmark::State& state)
      : state_(state), start_(support::heap_allocations()) {}
  void report() {
    const auto n = support::heap_allocations() - start_;
    state_.counters["allocs_per_step"] =
        benchmark::Counter(static_cast<double>(n), benchmark::Counter::kAvgIterations);
  }

 private:
  benchmark::State& state_;
  std::uint64_t start_;
};

template <class S> constexpr const char* scalar_name() {
  return sizeof(S) == sizeof(float) ? "float" : "double";
}

}  // namespace ibvs::bench
