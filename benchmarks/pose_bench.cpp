// The parking pieces, timed on the paper's target from 64 poses along a drive: the pose fit
// from a seed near the answer (the filter's prediction, the per-frame case) and from the
// closed-form seed alone, the focal scale fitted with the pose by a model whose focal lengths are
// 20 % short (what Parking does on some frames at rest), and one whole Parking::step.
//
// Names: pose/<scalar>/estimate_seeded, pose/<scalar>/estimate_closed_form,
// pose/<scalar>/focal_scale, park/<scalar>/step.
#include <string>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "ibvs/pose/focal_scale.hpp"
#include "park_step_bench.hpp"
#include "park_views.hpp"

namespace ibvs::bench {
namespace {

template <class S> void estimate(benchmark::State& state, bool seeded) {
  const ParkViews<S>& v = park_views<S>();
  const pose::PlanarPoseEstimator<S, 4> est(v.config.layout, v.config.mount, v.config.camera);
  std::size_t k = 0;
  long failed = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const auto e =
        seeded ? est.estimate(v.pixels[k], seed_near(v.poses[k])) : est.estimate(v.pixels[k]);
    failed += !e.ok();
    benchmark::DoNotOptimize(e);
    k = (k + 1) % v.pixels.size();
  }
  allocations.report();
  if (failed) state.SkipWithError("a fit failed");
}

template <class S> void focal_scale(benchmark::State& state) {
  const ParkViews<S>& v = park_views<S>();
  const pose::PlanarPoseEstimator<S, 4> est(v.config.layout, v.config.mount,
                                            pose::scaled_focal(v.config.camera, S(0.8)));
  std::size_t k = 0;
  long failed = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const auto f = pose::fit_focal_scale(est, v.pixels[k], 4, v.poses[k], pose::FocalScale<S>{});
    failed += !f.has_value();
    benchmark::DoNotOptimize(f);
    k = (k + 1) % v.pixels.size();
  }
  allocations.report();
  if (failed) state.SkipWithError("a focal fit failed");
}

template <class S> void register_scalar() {
  const std::string s = scalar_name<S>();
  benchmark::RegisterBenchmark(("pose/" + s + "/estimate_seeded").c_str(), estimate<S>, true);
  benchmark::RegisterBenchmark(("pose/" + s + "/estimate_closed_form").c_str(), estimate<S>, false);
  benchmark::RegisterBenchmark(("pose/" + s + "/focal_scale").c_str(), focal_scale<S>);
  benchmark::RegisterBenchmark(("park/" + s + "/step").c_str(), park_step_benchmark<S>);
}

const bool registered = [] {
  register_scalar<float>();
  register_scalar<double>();
  return true;
}();

}  // namespace
}  // namespace ibvs::bench
