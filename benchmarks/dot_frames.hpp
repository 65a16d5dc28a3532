// The frames every vision benchmark reads: four dark dots (2 cm discs at the corners of a 0.2 m
// square on the wall x = 1.1 m, the closed-loop test's target) rendered by sim::DotRenderer as
// the forward camera of a robot sees them while it sways in front of the wall. The motion is
// periodic over the sequence (frame count → frame 0 is one more ordinary step), so a benchmark
// can cycle through the frames with a tracker and never see a jump. Per frame the robot turns
// by ≤ 3.5 mrad (≈ 2 px at f = 600 px), moves ≤ 4 mm along and ≤ 3 mm across its axis.
// Rendered once, in setup; shared by ibvs_bench_vision and the vpDot2 comparison of
// ibvs_bench_visp, which therefore read the same pixels.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "bench_support.hpp"

#include "ibvs/ibvs.hpp"
#include "ibvs/sim/dot_renderer.hpp"
#include "ibvs/sim/simulated_camera.hpp"
#include "ibvs/vision/dot_tracker.hpp"
#include "ibvs/vision/gray_image.hpp"

namespace ibvs::bench {

/// Frames in a tracking sequence. A Debug build (the smoke run of scripts/test) renders fewer:
/// rendering is what would take long there, and the per-frame motion stays the same.
#ifdef NDEBUG
inline constexpr int kSequenceFrames = 64;
#else
inline constexpr int kSequenceFrames = 6;
#endif

struct DotFrames {
  DiffDrive<double> robot{0.03, 0.20};
  CameraMount<double> mount = CameraMount<double>::forward_looking(Eigen::Vector3d(0.1, 0, 0.2));
  Intrinsics<double> K;
  int width = 0, height = 0;
  std::vector<vision::GrayImage> frames;
  std::vector<std::array<sim::DotTruth<double>, 4>> truth;  ///< per frame, per dot
  std::array<sim::DotTruth<double>, 4> goal_truth{};  ///< the view from the goal pose (0, 0, 0)

  /// The true image centroids of frame k in tracker order (u_1, v_1, ...) [pixel].
  Features<double, 4> centroids(int k) const {
    Features<double, 4> c;
    for (int i = 0; i < 4; ++i)
      c.segment<2>(2 * i) = truth[std::size_t(k)][std::size_t(i)].image_centroid;
    return c;
  }
};

/// Renders `count` frames of width × height with focal length `focal` [pixel], principal point
/// at the image centre. Noise σ = 2 gray levels, blur σ = 0.4 px, background 205, dots 35.
inline DotFrames render_dot_frames(int width, int height, double focal, int count) {
  DotFrames f;
  f.width = width;
  f.height = height;
  f.K = {focal, focal, (width - 1) / 2.0, (height - 1) / 2.0};
  const std::array<sim::Disc<double>, 4> discs{{{{1.1, 0.1, 0.3}, 0.02},
                                                {{1.1, -0.1, 0.3}, 0.02},
                                                {{1.1, -0.1, 0.1}, 0.02},
                                                {{1.1, 0.1, 0.1}, 0.02}}};
  sim::DotRenderOptions<double> o;
  o.background = 205;
  o.dot = 35;
  o.noise_sigma = 2.0;
  o.blur_sigma = 0.4;
  sim::DotRenderer<double> renderer(o, 5);
  const auto camera_at = [&](double x, double y, double theta) {
    return sim::camera_pose_in_world(Pose2<double>{x, y, theta}, f.mount);
  };
  const auto check = [](sim::RenderStatus s) {  // a benchmark on a blank frame measures nothing
    if (s == sim::RenderStatus::ok) return;
    std::fprintf(stderr, "render_dot_frames: %s\n", sim::to_string(s));
    std::exit(1);
  };
  vision::GrayImage scratch(width, height);
  check(renderer.render(scratch.mutable_view(), f.K, camera_at(0, 0, 0), Eigen::Vector3d::UnitX(),
                        discs, f.goal_truth));
  // Amplitudes that keep the per-frame motion the same whatever the count (see the header).
  const double per_turn = double(count) / (2 * M_PI);
  for (int k = 0; k < count; ++k) {
    const double phi = 2 * M_PI * k / count;
    const double theta = 0.0035 * per_turn * std::sin(phi);
    const double x = -0.004 * per_turn * (1 - std::cos(phi));
    const double y = 0.0015 * per_turn * std::sin(2 * phi);
    f.frames.emplace_back(width, height);
    f.truth.emplace_back();
    check(renderer.render(f.frames.back().mutable_view(), f.K, camera_at(x, y, theta),
                          Eigen::Vector3d::UnitX(), discs, f.truth.back()));
  }
  return f;
}

/// The 640×480 tracking sequence (f = 600 px), rendered on first use.
inline const DotFrames& vga_sequence() {
  static const DotFrames frames = render_dot_frames(640, 480, 600, kSequenceFrames);
  return frames;
}

/// Largest distance [pixel] between two centre lists (u_1, v_1, ...).
inline double max_centre_distance(const Features<double, 4>& a, const Features<double, 4>& b) {
  double worst = 0;
  for (int i = 0; i < 4; ++i)
    worst = std::max(worst, (a.segment<2>(2 * i) - b.segment<2>(2 * i)).norm());
  return worst;
}

/// Our tracker on a sequence: initialised by full-frame detection on frame 0 in the goal's dot
/// order, then frame to frame. Kept at the last frame it tracked (next() says which comes next).
template <class S> class SequenceTracker {
 public:
  explicit SequenceTracker(const DotFrames& f)
      : frames_(f), tracker_({}, {.max_width = f.width, .max_height = f.height}) {
    std::array<Vec2<S>, 4> order{};
    for (std::size_t i = 0; i < 4; ++i) order[i] = f.goal_truth[i].projected_centre.cast<S>();
    ok_ = tracker_.initialise(f.frames[0].view(), order) == vision::InitStatus::ok;
  }

  bool initialised() const { return ok_; }
  vision::DotTracker<S, 4>& tracker() { return tracker_; }

  /// Tracks the next frame of the cycle; returns its index.
  int step(vision::TrackingStatus& status) {
    k_ = (k_ + 1) % int(frames_.frames.size());
    status = tracker_.track(frames_.frames[std::size_t(k_)].view());
    return k_;
  }

  /// One full cycle: every frame tracked, worst distance to the true centroids [pixel].
  bool check_cycle(double& worst) {
    worst = 0;
    if (!ok_) return false;
    for (std::size_t n = 0; n < frames_.frames.size(); ++n) {
      vision::TrackingStatus st;
      const int k = step(st);
      if (st != vision::TrackingStatus::all_tracked) return false;
      worst = std::max(worst, max_centre_distance(tracker_.pixels().template cast<double>(),
                                                  frames_.centroids(k)));
    }
    return true;
  }

 private:
  const DotFrames& frames_;
  vision::DotTracker<S, 4> tracker_;
  bool ok_ = false;
  int k_ = 0;
};

/// Our tracker's centres are within this of the renderer's true centroids [pixel].
inline constexpr double kTrackerTruthTolerance = 0.2;

/// The timed loop of a tracking benchmark: one DotTracker::track per iteration, next frame each
/// time; fails the benchmark if a frame was not all_tracked.
template <class S> void time_tracking(benchmark::State& state, SequenceTracker<S>& seq) {
  long not_ok = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    vision::TrackingStatus st;
    seq.step(st);
    not_ok += st != vision::TrackingStatus::all_tracked;
    benchmark::DoNotOptimize(seq.tracker().dots().data());
  }
  allocations.report();
  if (not_ok != 0) state.SkipWithError("a frame was not all_tracked");
}

}  // namespace ibvs::bench
