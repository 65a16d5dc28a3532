// Counts heap allocations (support/heap_counter.hpp, and Eigen's allocator) while an
// AllocationCounter is alive.
#pragma once

#include <cstddef>

namespace ibvs::test {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Allocations since construction.
  std::size_t count() const;
};

}  // namespace ibvs::test
