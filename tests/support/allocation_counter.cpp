#include "allocation_counter.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <Eigen/Core>

#include "heap_counter.hpp"

namespace {
std::atomic<int> g_counters{0};
std::atomic<std::size_t> g_eigen_forbidden{0};  ///< Eigen allocations the heap counter missed
std::uint64_t g_start = 0;
}  // namespace

namespace ibvs::test {

// Where the heap counter does not see the malloc family (under AddressSanitizer), Eigen's
// allocations are counted here instead, from Eigen's "heap allocation is forbidden" assertion.
void eigen_assert_failed(const char* condition, const char* file, int line) {
  if (g_counters.load() > 0 && std::strstr(condition, "heap allocation is forbidden") != nullptr) {
    if (!support::counts_malloc()) g_eigen_forbidden.fetch_add(1);
    return;
  }
  std::fprintf(stderr, "%s:%d: eigen_assert failed: %s\n", file, line, condition);
  std::abort();
}

AllocationCounter::AllocationCounter() {
  if (g_counters.fetch_add(1) == 0) {
    g_start = support::heap_allocations();
    g_eigen_forbidden.store(0);
  }
  Eigen::internal::set_is_malloc_allowed(false);
}

AllocationCounter::~AllocationCounter() {
  if (g_counters.fetch_sub(1) == 1) Eigen::internal::set_is_malloc_allowed(true);
}

std::size_t AllocationCounter::count() const {
  return std::size_t(support::heap_allocations() - g_start) + g_eigen_forbidden.load();
}

}  // namespace ibvs::test
