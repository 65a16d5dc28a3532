// Counts heap allocations made anywhere in a binary: the benchmarks report them per step next to
// their time, the tests' AllocationCounter proves a path allocates nothing.
//
// heap_counter.cpp replaces the global operator new (all forms) and, with glibc, interposes
// malloc/calloc/realloc/aligned allocation: that catches Eigen's own allocator (it calls
// std::malloc) and ViSP's vpArray2D (realloc) as well as new. Under AddressSanitizer, which
// owns the malloc family, only operator new is counted. The counters are plain
// increments, not atomic read-modify-writes, so counting costs ViSP's allocation-heavy steps
// almost nothing; benchmarks here are single-threaded.
#pragma once

#include <cstdint>

namespace ibvs::support {

/// Heap allocations (operator new and, where interposed, the malloc family) since program start.
std::uint64_t heap_allocations();

/// True when the malloc family is counted too, not only operator new.
bool counts_malloc();

}  // namespace ibvs::support
