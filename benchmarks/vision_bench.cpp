// The vision side of the loop, timed on rendered frames (dot_frames.hpp):
//   detect/...            full-frame dot detection (BlobDetector, as
//   examples/tools/ibvs_detect_dots
//                         runs it) on one 640×480 and one 1280×720 frame, local and Otsu threshold;
//   memory_pass/...       the floor it is compared with: one pass that reads (sums) every byte of
//                         the same frame;
//   track4/...            DotTracker<S,4>::track from frame to frame of the moving sequence;
//   frame_to_command/...  one whole period of the servo loop after the frame is grabbed: track,
//                         normalize (eq 45), IbvsLaw::step (desired interaction, joint inversion,
//                         wheel limits 10 rad/s and 60 rad/s²), encode the wheel command frame.
// Every benchmark checks its output against the renderer's truth before timing (SkipWithError
// otherwise) and reports "allocs_per_step"; the frame benchmarks report bytes per second.
#include <array>
#include <cstdint>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "dot_frames.hpp"
#include "ibvs/hal/protocol.hpp"
#include "ibvs/vision/blob_detector.hpp"

namespace ibvs::bench {
namespace {

/// One frame of each size, rendered on first use: the same world, f scaled with the width.
const DotFrames& still_frame(int width) {
  static const DotFrames vga = render_dot_frames(640, 480, 600, 1);
  static const DotFrames hd = render_dot_frames(1280, 720, 900, 1);
  return width == 640 ? vga : hd;
}

std::string size_name(int width) { return width == 640 ? "640x480" : "1280x720"; }

/// The sum of every byte of the frame: the memory-bound floor of any full-frame pass.
std::uint64_t sum_of_bytes(const vision::GrayImageView& image) {
  std::uint64_t sum = 0;
  for (int y = 0; y < image.height(); ++y) {
    const std::uint8_t* row = image.data() + y * image.stride();
    std::uint32_t row_sum = 0;  // ≤ 255 · width: no overflow for any width below 16 million
    for (int x = 0; x < image.width(); ++x) row_sum += row[x];
    sum += row_sum;
  }
  return sum;
}

void memory_pass(benchmark::State& state, int width) {
  const vision::GrayImage& frame = still_frame(width).frames[0];
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    std::uint64_t sum = sum_of_bytes(frame.view());
    benchmark::DoNotOptimize(sum);
    benchmark::ClobberMemory();
  }
  allocations.report();
  state.SetBytesProcessed(std::int64_t(state.iterations()) * frame.width() * frame.height());
}

/// The detector of ibvs_detect_dots (its buffer sizes and default filters).
template <class S> vision::BlobDetector<S> tool_detector(vision::ThresholdMode mode) {
  vision::DetectorConfig config;
  config.threshold_mode = mode;
  return vision::BlobDetector<S>(
      config, {.max_width = 8192, .max_height = 8192, .max_components = 1 << 16, .max_blobs = 256});
}

template <class S> void detect(benchmark::State& state, int width, vision::ThresholdMode mode) {
  const DotFrames& f = still_frame(width);
  const vision::GrayImage& frame = f.frames[0];
  vision::BlobDetector<S> detector = tool_detector<S>(mode);
  // Before timing: exactly the four dots, each within tolerance of a true centroid.
  if (detector.detect(frame.view()) != vision::DetectionStatus::ok ||
      detector.blobs().size() != 4) {
    state.SkipWithError("the detector did not find exactly the four dots");
    return;
  }
  double worst = 0;
  for (const vision::Blob<S>& b : detector.blobs()) {
    double nearest = 1e30;
    for (const sim::DotTruth<double>& t : f.truth[0])
      nearest = std::min(nearest, (b.centre.template cast<double>() - t.image_centroid).norm());
    worst = std::max(worst, nearest);
  }
  state.counters["max_error_px"] = worst;
  if (!(worst <= kTrackerTruthTolerance)) {
    state.SkipWithError("a detected centre is off the truth");
    return;
  }
  long not_ok = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    not_ok += detector.detect(frame.view()) != vision::DetectionStatus::ok;
    benchmark::DoNotOptimize(detector.blobs().data());
  }
  allocations.report();
  state.SetBytesProcessed(std::int64_t(state.iterations()) * frame.width() * frame.height());
  if (not_ok != 0) state.SkipWithError("a detection did not return ok");
}

template <class S> void track4(benchmark::State& state) {
  SequenceTracker<S> seq(vga_sequence());
  double worst = 0;
  const bool ok = seq.check_cycle(worst);
  state.counters["max_error_px"] = worst;
  if (!ok || !(worst <= kTrackerTruthTolerance)) {
    state.SkipWithError("the tracker lost a dot or is off the truth on the check cycle");
    return;
  }
  time_tracking(state, seq);
}

/// The law of the loop: desired features and depths from the goal view's true projections.
template <class S> IbvsLaw<S, 4> loop_law(const DotFrames& f) {
  Features<S, 4> pixels_star;
  for (int i = 0; i < 4; ++i)
    pixels_star.template segment<2>(2 * i) =
        f.goal_truth[std::size_t(i)].projected_centre.template cast<S>();
  const Intrinsics<S> K = f.K.cast<S>();
  LawOptions<S> o;
  o.interaction = InteractionModel::desired;
  o.inversion = Inversion::joint;
  o.gain = Gain<S>::constant(S(0.5));
  o.limits = WheelLimits<S>{S(10), S(60)};
  o.period = S(1) / S(30);
  return IbvsLaw<S, 4>(
      f.robot.cast<S>(), f.mount.cast<S>(), K.template normalized_features<4>(pixels_star),
      Depths<S, 4>::Constant(S(1.0)), o);  // the camera is 1 m from the wall at the goal
}

template <class S> void frame_to_command(benchmark::State& state) {
  const DotFrames& f = vga_sequence();
  SequenceTracker<S> seq(f);
  double worst = 0;
  if (!seq.check_cycle(worst)) {
    state.SkipWithError("the tracker lost a dot on the check cycle");
    return;
  }
  IbvsLaw<S, 4> law = loop_law<S>(f);
  if (law.configuration_problem() != Status::ok) {
    state.SkipWithError(to_string(law.configuration_problem()));
    return;
  }
  const Intrinsics<S> K = f.K.cast<S>();
  hal::protocol::FrameBytes bytes{};
  std::uint8_t sequence = 0;
  long stopped = 0, limited = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    vision::TrackingStatus st;
    seq.step(st);
    bool sent = false;
    if (st == vision::TrackingStatus::all_tracked) {
      const Command<S> c = law.step(K.template normalized_features<4>(seq.tracker().pixels()));
      limited += c.limited;
      sent = c.ok() && hal::protocol::encode_wheel_command<S>(sequence, c.wheels, bytes) ==
                           hal::protocol::FrameCheck::ok;
    }
    if (!sent) {
      hal::protocol::encode_stop(sequence, bytes);
      ++stopped;
    }
    ++sequence;
    benchmark::DoNotOptimize(bytes.data());
    benchmark::ClobberMemory();
  }
  allocations.report();
  state.counters["limited_share"] =
      benchmark::Counter(static_cast<double>(limited), benchmark::Counter::kAvgIterations);
  if (stopped != 0)
    state.SkipWithError("a period sent a stop: the timing would be of the stop path");
}

const bool registered = [] {
  for (int width : {640, 1280}) {
    const std::string size = size_name(width);
    benchmark::RegisterBenchmark(("memory_pass/" + size).c_str(), memory_pass, width);
    for (auto [mode, mode_name] : {std::pair{vision::ThresholdMode::local, "local"},
                                   std::pair{vision::ThresholdMode::otsu, "otsu"}}) {
      benchmark::RegisterBenchmark(("detect/float/" + size + "/" + mode_name).c_str(),
                                   detect<float>, width, mode);
      benchmark::RegisterBenchmark(("detect/double/" + size + "/" + mode_name).c_str(),
                                   detect<double>, width, mode);
    }
  }
  benchmark::RegisterBenchmark("track4/float/640x480", track4<float>);
  benchmark::RegisterBenchmark("track4/double/640x480", track4<double>);
  benchmark::RegisterBenchmark("frame_to_command/float/640x480", frame_to_command<float>);
  benchmark::RegisterBenchmark("frame_to_command/double/640x480", frame_to_command<double>);
  return true;
}();

}  // namespace
}  // namespace ibvs::bench
