#include "heap_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

// Relaxed load + store: a plain increment that is still free of data-race UB.
std::atomic<std::uint64_t> g_allocations{0};

inline void count_one() {
  g_allocations.store(g_allocations.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

}  // namespace

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IBVS_HEAP_COUNTER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define IBVS_HEAP_COUNTER_ASAN 1
#endif

#if defined(__GLIBC__) && !defined(IBVS_HEAP_COUNTER_ASAN)
// glibc exports its allocator under these names, so the public names can be taken over here
// and forwarded without dlsym. Every caller in the process, shared libraries included, binds
// to the executable's definitions.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) {
  count_one();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count_one();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count_one();
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count_one();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}  // extern "C"

namespace {
constexpr bool kCountsMalloc = true;
// operator new counts once and must not be counted again by malloc.
inline void* raw_allocate(std::size_t size) { return __libc_malloc(size == 0 ? 1 : size); }
inline void* raw_allocate_aligned(std::size_t size, std::size_t alignment) {
  return __libc_memalign(alignment, size == 0 ? 1 : size);
}
inline void raw_free(void* p) { __libc_free(p); }
}  // namespace
#else
namespace {
constexpr bool kCountsMalloc = false;
inline void* raw_allocate(std::size_t size) { return std::malloc(size == 0 ? 1 : size); }
inline void* raw_allocate_aligned(std::size_t size, std::size_t alignment) {
  return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
}
inline void raw_free(void* p) { std::free(p); }
}  // namespace
#endif

namespace {
void* counted_new(std::size_t size) {
  count_one();
  if (void* p = raw_allocate(size)) return p;
  throw std::bad_alloc();
}
void* counted_new_aligned(std::size_t size, std::align_val_t alignment) {
  count_one();
  if (void* p = raw_allocate_aligned(size, static_cast<std::size_t>(alignment))) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return counted_new(size); }
void* operator new[](std::size_t size) { return counted_new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count_one();
  return raw_allocate(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  count_one();
  return raw_allocate(size);
}
void* operator new(std::size_t size, std::align_val_t a) { return counted_new_aligned(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return counted_new_aligned(size, a); }
void operator delete(void* p) noexcept { raw_free(p); }
void operator delete[](void* p) noexcept { raw_free(p); }
void operator delete(void* p, std::size_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::size_t) noexcept { raw_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { raw_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { raw_free(p); }

namespace ibvs::support {
std::uint64_t heap_allocations() { return g_allocations.load(std::memory_order_relaxed); }
bool counts_malloc() { return kCountsMalloc; }
}  // namespace ibvs::support
