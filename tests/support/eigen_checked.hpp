// Force-included first in every test translation unit (see tests/CMakeLists.txt): Eigen's own
// heap allocations become observable, so a test can prove a code path allocates nothing.
#pragma once

#define EIGEN_RUNTIME_NO_MALLOC 1

namespace ibvs::test {
/// Called for every failed eigen_assert. Counts a forbidden heap allocation while an
/// AllocationCounter is live and aborts on any other failure, as eigen_assert would.
void eigen_assert_failed(const char* condition, const char* file, int line);
}  // namespace ibvs::test

#define eigen_assert(x)                                                  \
  do {                                                                   \
    if (!(x)) ::ibvs::test::eigen_assert_failed(#x, __FILE__, __LINE__); \
  } while (false)
