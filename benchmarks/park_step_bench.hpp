// One park::Parking::step (fit, filter, law) per view of park_views.hpp, taught at the goal:
// the benchmark body of park/<scalar>/step in ibvs_bench_core and of PlanarPose/ibvs_park_step
// next to vpPose in ibvs_bench_visp.
#pragma once

#include <cstddef>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "park_views.hpp"

namespace ibvs::bench {

template <class S> void park_step_benchmark(benchmark::State& state) {
  const ParkViews<S>& v = park_views<S>();
  const auto goal = park::Parking<S, 4>::goal_from_pixels(v.config, v.desired);
  park::Parking<S, 4> parking(v.config, goal.pose);
  std::size_t k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const auto step = parking.step(&v.pixels[k]);
    benchmark::DoNotOptimize(step);
    k = (k + 1) % v.pixels.size();
  }
  allocations.report();
}

}  // namespace ibvs::bench
