// Placeholder replaced by the benchmarks issue.
#include <benchmark/benchmark.h>
