// ViSP 3.5's vpDot2 next to ibvs's DotTracker: four dots tracked from frame to frame on the same
// pre-rendered 640×480 sequence (dot_frames.hpp), in the same binary and run, so their ratio
// comes from one run on one machine.
//
// The ViSP side (bridges/visp/visp_dot2.cpp) is what a ViSP program does per frame: one
// vpDot2::track per dot on a vpImage (the frames are copied into vpImages once, in setup, as a
// ViSP grabber would deliver them), each dot initialised by vpDot2::initTracking at its true
// centroid on frame 0. Our side: DotTracker<S,4>::track, initialised by its own full-frame
// detection on frame 0.
//
// Before timing, both run one full cycle of the sequence side by side: every frame must be
// tracked by both, our centres within kTrackerTruthTolerance of the true centroids and vpDot2's
// within kDot2Tolerance of ours (counter "max_diff_px"), else the benchmark fails.
#include <algorithm>
#include <memory>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "dot_frames.hpp"
#include "visp_dot2.hpp"

namespace ibvs::bench {
namespace {

/// vpDot2's centre of gravity is the plain centroid of the pixels within its gray-level bounds;
/// it measures 0.05-0.3 px from the truth on such frames (docs/vision.md), ours ≤ 0.05 px.
constexpr double kDot2Tolerance = 0.5;

/// vpDot2 trackers over the sequence, initialised on frame 0; track() goes to the next frame.
class Dot2Sequence {
 public:
  explicit Dot2Sequence(const DotFrames& f) : frames_(f), tracker_(4) {
    for (const vision::GrayImage& img : f.frames)
      tracker_.add_frame(img.data(), img.width(), img.height(), int(img.stride()));
    const Features<double, 4> seeds = f.centroids(0);
    ok_ = tracker_.initialise(0, seeds.data(), centres_.data());
  }
  bool initialised() const { return ok_; }
  const Features<double, 4>& centres() const { return centres_; }
  bool step(int& k) {
    k_ = (k_ + 1) % int(frames_.frames.size());
    k = k_;
    return tracker_.track(k_, centres_.data());
  }

 private:
  const DotFrames& frames_;
  visp_bridge::Dot2Tracker tracker_;
  Features<double, 4> centres_ = Features<double, 4>::Zero();
  bool ok_ = false;
  int k_ = 0;
};

/// One cycle of both trackers side by side; false (with the reason set) if they do not agree.
template <class S> bool check_agreement(benchmark::State& state) {
  const DotFrames& f = vga_sequence();
  SequenceTracker<S> ours(f);
  Dot2Sequence visp(f);
  if (!ours.initialised() || !visp.initialised()) {
    state.SkipWithError("initialisation failed (ibvs or vpDot2)");
    return false;
  }
  double to_truth = 0, between = 0;
  for (std::size_t n = 0; n < f.frames.size(); ++n) {
    vision::TrackingStatus st;
    const int k = ours.step(st);
    int kv = -1;
    if (!visp.step(kv) || st != vision::TrackingStatus::all_tracked || kv != k) {
      state.SkipWithError("a dot was lost on the agreement cycle (ibvs or vpDot2)");
      return false;
    }
    const Features<double, 4> c = ours.tracker().pixels().template cast<double>();
    to_truth = std::max(to_truth, max_centre_distance(c, f.centroids(k)));
    between = std::max(between, max_centre_distance(c, visp.centres()));
  }
  state.counters["max_error_px"] = to_truth;
  state.counters["max_diff_px"] = between;
  if (!(to_truth <= kTrackerTruthTolerance) || !(between <= kDot2Tolerance)) {
    state.SkipWithError("ibvs and vpDot2 disagree: the comparison would not be of the same work");
    return false;
  }
  return true;
}

void visp_track4(benchmark::State& state) {
  if (!check_agreement<double>(state)) return;
  Dot2Sequence visp(vga_sequence());
  long failed = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    int k;
    failed += !visp.step(k);
    benchmark::DoNotOptimize(visp.centres().data());
  }
  allocations.report();
  if (failed != 0) state.SkipWithError("vpDot2::track threw");
}

template <class S> void ibvs_track4(benchmark::State& state) {
  if (!check_agreement<S>(state)) return;
  SequenceTracker<S> ours(vga_sequence());
  time_tracking(state, ours);
}

const bool registered = [] {
  benchmark::RegisterBenchmark("visp/vpdot2/track4/640x480", visp_track4);
  benchmark::RegisterBenchmark("ibvs/double/track4/640x480", ibvs_track4<double>);
  benchmark::RegisterBenchmark("ibvs/float/track4/640x480", ibvs_track4<float>);
  return true;
}();

}  // namespace
}  // namespace ibvs::bench
