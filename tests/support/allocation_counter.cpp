#include "allocation_counter.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include <Eigen/Core>

namespace {
std::atomic<std::size_t> g_allocations{0};
std::atomic<int> g_counters{0};

void* counted_allocation(std::size_t size) {
  if (g_counters.load(std::memory_order_relaxed) > 0) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return counted_allocation(size); }
void* operator new[](std::size_t size) { return counted_allocation(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace ibvs::test {

void eigen_assert_failed(const char* condition, const char* file, int line) {
  if (g_counters.load() > 0 && std::strstr(condition, "heap allocation is forbidden") != nullptr) {
    g_allocations.fetch_add(1);
    return;
  }
  std::fprintf(stderr, "%s:%d: eigen_assert failed: %s\n", file, line, condition);
  std::abort();
}

AllocationCounter::AllocationCounter() {
  if (g_counters.fetch_add(1) == 0) g_allocations.store(0);
  Eigen::internal::set_is_malloc_allowed(false);
}

AllocationCounter::~AllocationCounter() {
  if (g_counters.fetch_sub(1) == 1) Eigen::internal::set_is_malloc_allowed(true);
}

std::size_t AllocationCounter::count() const { return g_allocations.load(); }

}  // namespace ibvs::test
