// ibvs_stage_workload STAGE K: runs one stage of the frame-to-command loop K times, after a setup
// that does not depend on K, so that the difference of two runs' executed-instruction counts
// (K and 2K, counted by qemu-arm: scripts/bbb-estimate) is K times the stage's own count.
// Not a benchmark (it times nothing); it exists to count instructions for the board estimate in
// docs/bbb.md. Everything runs in LoopScalar, which is float on the BeagleBone Black.
//
// Stages (kStages below, the one list of them: `ibvs_stage_workload --list` prints it for
// scripts/bbb-estimate and scripts/test):
// - step-desired-joint: IbvsLaw<S,4>::step(s), interaction L(s*, Z*) (eq 36/37), joint inverse;
// - step-current-joint: IbvsLaw<S,4>::step(s, Z), L(s, Z) each step, (L·V·J)⁺;
// - step-current-factored: the same, J⁺·V⁻¹·L⁺ (eq 31/37);
// - detect, detect-local: BlobDetector<S>::detect on a 640×480 frame with four dots, Otsu or the
//   local (per-tile) threshold of the tracker's full-frame mode;
// - track, track-smooth: DotTracker<S,4>::track on 640×480 frames, two alternating views or a
//   smooth path (the prediction holds: the tight first look);
// - encode: protocol::encode_wheel_command (12-byte frame, CRC-16);
// - park-step: park::Parking<S,4>::step (pose fit, filter, parking law) on 64 views of a drive;
// - focal-search-frame: one frame of pose::FocalScaleSearch (focal lengths 20 % short);
// - none: only the setup (K is ignored), the baseline of the other stages.
//
// Exit status 0 when every run of the stage succeeded, 1 otherwise, 2 for a bad command line.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <Eigen/Geometry>

#include "ibvs/hal/protocol.hpp"
#include "ibvs/loop/loop_scalar.hpp"
#include "ibvs/ibvs.hpp"
#include "ibvs/sim/dot_renderer.hpp"
#include "ibvs/vision/blob_detector.hpp"
#include "ibvs/vision/dot_tracker.hpp"
#include "ibvs/vision/gray_image.hpp"
#include "park_views.hpp"
#include "wall_scene.hpp"

namespace {

using S = ibvs::LoopScalar;
using namespace ibvs;

/// Whatever the stage computed goes here, so the compiler cannot drop the work.
volatile std::uint32_t g_sink = 0;

template <class T> void sink(T value) {
  const float v = static_cast<float>(value);
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  g_sink = g_sink + bits;
}

/// A 640×480 camera (f = 600 px) on a robot at (x, y, θ) in a world frame with x forward, y left,
/// z up, 0.3 m above the floor, looking at four 2.5 cm discs at the corners of a 0.3 m square on
/// the wall x = 2 m: the scene of the vision tests.
struct WallScene {
  Intrinsics<double> K{600, 600, 319.5, 239.5};
  std::array<sim::Disc<double>, 4> discs{{{{2.0, 0.15, 0.45}, 0.025},
                                          {{2.0, -0.15, 0.45}, 0.025},
                                          {{2.0, -0.15, 0.15}, 0.025},
                                          {{2.0, 0.15, 0.15}, 0.025}}};

  static sim::CameraPose<double> camera(double x, double y, double theta) {
    const Eigen::Vector3d forward(std::cos(theta), std::sin(theta), 0),
        left(-std::sin(theta), std::cos(theta), 0);
    Eigen::Matrix3d R;
    R << -left, -Eigen::Vector3d::UnitZ(), forward;
    return {R, Eigen::Vector3d(x, y, 0.3)};
  }

  /// Renders the view from (x, y, θ); returns the projected dot centres.
  std::array<Vec2<S>, 4> render(vision::GrayImage& image, double x, double y, double theta) const {
    sim::DotRenderOptions<double> o;
    o.background = 210;
    o.dot = 40;
    o.noise_sigma = 2.0;
    o.supersampling = 2;
    sim::DotRenderer<double> renderer(o, 11);
    std::array<sim::DotTruth<double>, 4> truth{};
    image.resize(640, 480);
    if (renderer.render(image.mutable_view(), K, camera(x, y, theta), Eigen::Vector3d::UnitX(),
                        discs, truth) != sim::RenderStatus::ok) {
      std::fputs("ibvs_stage_workload: the wall scene did not render\n", stderr);
      std::exit(1);  // a workload on a blank frame measures nothing
    }
    std::array<Vec2<S>, 4> c{};
    for (std::size_t i = 0; i < 4; ++i) c[i] = truth[i].projected_centre.cast<S>();
    return c;
  }
};

int run_step(long k, InteractionModel model, Inversion inversion) {
  const support::ServoViews<S, 4> sc;
  LawOptions<S> options;
  options.interaction = model;
  options.inversion = inversion;
  IbvsLaw<S, 4> law(sc.scene.robot, sc.scene.mount, sc.desired_features, sc.desired_depths,
                    options);
  if (law.configuration_problem() != Status::ok) return 1;
  long failed = 0;
  for (long i = 0; i < k; ++i) {
    const int v = static_cast<int>(i % support::kViews);
    const Command<S> c = model == InteractionModel::desired
                             ? law.step(sc.views[std::size_t(v)])
                             : law.step(sc.views[std::size_t(v)], sc.depths[std::size_t(v)]);
    failed += !c.ok();
    sink(c.wheels(0) + c.wheels(1));
  }
  return failed == 0 ? 0 : 1;
}

int run_detect(long k, vision::ThresholdMode mode) {
  const WallScene scene;
  vision::GrayImage image;
  scene.render(image, 1.0, 0.05, 0.05);
  vision::DetectorConfig config;
  config.threshold_mode = mode;
  vision::BlobDetector<S> detector(config);
  long failed = 0;
  for (long i = 0; i < k; ++i) {
    const vision::DetectionStatus st = detector.detect(image.view());
    failed += st != vision::DetectionStatus::ok || detector.blobs().size() != 4;
    if (!detector.blobs().empty()) sink(detector.blobs()[0].centre.x());
  }
  return failed == 0 ? 0 : 1;
}

/// Initialises a tracker on frames[0] at the dots `first`, then tracks frames[frame_at(i)] for
/// steps i = 1 .. k. 0 when every step tracked all four dots.
template <std::size_t F, class FrameAt>
int track_steps(const std::array<vision::GrayImage, F>& frames, const std::array<Vec2<S>, 4>& first,
                long k, FrameAt frame_at) {
  vision::DotTracker<S, 4> tracker;
  if (tracker.initialise(frames[0].view(), first) != vision::InitStatus::ok) return 1;
  long failed = 0;
  for (long i = 1; i <= k; ++i) {
    const vision::TrackingStatus st = tracker.track(frames[std::size_t(frame_at(i))].view());
    failed += st != vision::TrackingStatus::all_tracked;
    sink(tracker.dot(0).centre.x());
  }
  return failed == 0 ? 0 : 1;
}

int run_track(long k) {
  const WallScene scene;
  // Two views 5 mm and 0.6° apart: the tracker follows the dots back and forth between them.
  std::array<vision::GrayImage, 2> frames;
  const std::array<Vec2<S>, 4> first = scene.render(frames[0], 1.0, 0.05, 0.05);
  scene.render(frames[1], 1.005, 0.05, 0.06);
  return track_steps(frames, first, k, [](long i) { return i % 2; });
}

/// Four views 3 mrad apart in turn (≈ 1.8 px at f = 600 px) and 2 mm apart along the axis, visited
/// 0, 1, 2, 3, 2, 1, 0, ...: constant velocity but at the two ends of the path, the motion the
/// tracker's prediction is made for. A multiple of kSmoothCycle steps visits each step of the cycle
/// equally.
constexpr long kSmoothCycle = 6;
int run_track_smooth(long k) {
  const WallScene scene;
  std::array<vision::GrayImage, 4> frames;
  std::array<Vec2<S>, 4> first{};
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto c = scene.render(frames[f], 1.0 + 0.002 * double(f), 0.05, 0.05 + 0.003 * double(f));
    if (f == 0) first = c;
  }
  return track_steps(frames, first, k, [](long i) {
    const long phase = i % kSmoothCycle;
    return phase <= 3 ? phase : kSmoothCycle - phase;
  });
}

int run_encode(long k) {
  hal::protocol::FrameBytes bytes{};
  long failed = 0;
  for (long i = 0; i < k; ++i) {
    const WheelSpeeds<S> w(S(0.001) * S(i % 2000), S(-0.002) * S(i % 1000));
    failed += hal::protocol::encode_wheel_command(static_cast<std::uint8_t>(i), w, bytes) !=
              hal::protocol::FrameCheck::ok;
    g_sink = g_sink + bytes[10] + bytes[11];
  }
  return failed == 0 ? 0 : 1;
}

/// Parking::step on the views of park_views.hpp (exact projections: the stage is the fit, the
/// filter and the law, not the tracker).
int run_park_step(long k) {
  const bench::ParkViews<S> v;
  const auto goal = park::Parking<S, 4>::goal_from_pixels(v.config, v.desired);
  if (!goal.ok()) return 1;
  park::Parking<S, 4> parking(v.config, goal.pose);
  long failed = 0;
  for (long i = 0; i < k; ++i) {
    const auto step = parking.step(&v.pixels[std::size_t(i) % v.pixels.size()]);
    failed += !step.command().ok();
    g_sink = g_sink + static_cast<std::uint32_t>(step.park.mode);
  }
  return failed == 0 ? 0 : 1;
}

/// The first frame of a focal-length search (pose::FocalScaleSearch, the focal lengths 20 %
/// short) on the views of park_views.hpp: start and Parking's focal_fits_per_frame fits. A frame
/// on which Parking searches costs park-step plus this.
int run_focal_search_frame(long k) {
  const bench::ParkViews<S> v;
  const pose::PlanarPoseEstimator<S, 4> estimator(v.config.layout, v.config.mount,
                                                  pose::scaled_focal(v.config.camera, S(0.8)));
  pose::FocalScaleSearch<S, 4> search;
  long failed = 0;
  for (long i = 0; i < k; ++i) {
    const std::size_t view = std::size_t(i) % v.pixels.size();
    failed += !search.start(estimator, v.pixels[view], 1, v.poses[view], pose::FocalScale<S>{});
    const auto f = search.advance(park::Parking<S, 4>::focal_fits_per_frame);
    failed += f.has_value() || !search.running();  // a search takes more than one frame
    g_sink = g_sink + static_cast<std::uint32_t>(search.running());
  }
  return failed == 0 ? 0 : 1;
}

/// A stage: its name on the command line, the K that scripts/bbb-estimate counts it with (runs
/// enough that the difference of two counts is many of them, few enough that qemu's log of
/// executed blocks stays short), its row label in the estimate, and what it runs.
struct Stage {
  const char* name;
  long estimate_k;
  const char* label;
  int (*run)(long k);
};

constexpr Stage kStages[] = {
    {"step-desired-joint", 200, "control step, desired L(s*, Z*), joint (float)",
     [](long k) { return run_step(k, InteractionModel::desired, Inversion::joint); }},
    {"step-current-joint", 200, "control step, current L(s, Z), joint (float)",
     [](long k) { return run_step(k, InteractionModel::current, Inversion::joint); }},
    {"step-current-factored", 200, "control step, current L(s, Z), factored (float)",
     [](long k) { return run_step(k, InteractionModel::current, Inversion::factored); }},
    {"encode", 1000, "protocol encode, one wheel command", run_encode},
    {"park-step", 64, "parking step: pose fit, filter, law (float)", run_park_step},
    {"focal-search-frame", 32,
     "focal-length search, one frame's fits, on top of a parking step (float)",
     run_focal_search_frame},
    {"track", 20, "tracking 4 dots, 640×480 (float)", run_track},
    {"track-smooth", 4 * kSmoothCycle, "tracking 4 dots along a smooth path, 640×480 (float)",
     run_track_smooth},
    {"detect", 4, "dot detection, 640×480, whole frame, Otsu threshold (float)",
     [](long k) { return run_detect(k, vision::ThresholdMode::otsu); }},
    {"detect-local", 4, "dot detection, 640×480, whole frame, local threshold (float)",
     [](long k) { return run_detect(k, vision::ThresholdMode::local); }},
};

void usage(const char* program) {
  std::fprintf(stderr,
               "usage: %s STAGE K   runs STAGE K times (see the header of stage_workload.cpp)\n",
               program);
  std::fprintf(
      stderr,
      "       %s --list    one line per stage: name, K for scripts/bbb-estimate, label (tabs)\n",
      program);
  std::fprintf(stderr, "stages:");
  for (const Stage& s : kStages) std::fprintf(stderr, " %s", s.name);
  std::fprintf(stderr, " none\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--list") == 0) {
    for (const Stage& s : kStages) std::printf("%s\t%ld\t%s\n", s.name, s.estimate_k, s.label);
    return 0;
  }
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    usage(argv[0]);
    return 0;
  }
  if (argc != 3) {
    usage(argv[0]);
    return 2;
  }
  const std::string stage = argv[1];
  char* end = nullptr;
  const long k = std::strtol(argv[2], &end, 10);
  if (end == argv[2] || *end != '\0' || k < 0) {
    std::fprintf(stderr, "K must be a count >= 0\n");
    return 2;
  }
  if (stage == "none") return 0;
  for (const Stage& s : kStages) {
    if (stage != s.name) continue;
    const int rc = s.run(k);
    if (rc == 1) std::fprintf(stderr, "%s: a run of the stage failed\n", s.name);
    return rc;
  }
  std::fprintf(stderr, "unknown stage %s\n", stage.c_str());
  usage(argv[0]);
  return 2;
}
