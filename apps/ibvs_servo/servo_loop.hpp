// ibvs_servo's loop: loop::servo_step period after period, with the rules of when to end. It
// watches the image error with the Lyapunov monitor (eq 38-39) and ends on a stop request
// (SIGINT/SIGTERM), a failed serial link, an unplugged camera, the goal reached (if asked) or the
// run's duration. Every way out commands the wheels to stop first, except a dead link, where
// nothing can be sent. The loop allocates nothing; what to log is the observer's business.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>

#include <ibvs/camera.hpp>
#include <ibvs/loop/servo_step.hpp>
#include <ibvs/monitor.hpp>
#include <ibvs/nodiscard.hpp>

namespace ibvs::servo {

enum class IBVS_NODISCARD_ENUM LoopEnd : std::uint8_t {
  duration,      ///< the run's time was up
  stop_request,  ///< SIGINT / SIGTERM (or the caller's flag)
  goal,          ///< at the goal (exit_at_goal): the law says so, or the image error held
  link_failed,   ///< a wheel command could not be sent: the robot may still be moving
  camera_lost,   ///< the camera went away (unplugged): wheels stopped
};

constexpr const char* to_string(LoopEnd e) {
  switch (e) {
    case LoopEnd::duration: return "duration";
    case LoopEnd::stop_request: return "stop_request";
    case LoopEnd::goal: return "goal";
    case LoopEnd::link_failed: return "link_failed";
    case LoopEnd::camera_lost: return "camera_lost";
  }
  return "unknown";
}

struct LoopOptions {
  std::chrono::nanoseconds camera_timeout = std::chrono::milliseconds(100);
  double duration = std::numeric_limits<double>::infinity();  ///< [s] of loop time
  double goal_tolerance_px =
      1.0;                 ///< RMS distance of the dots from their goal [pixel] counted as there
  double goal_hold = 0.5;  ///< [s] the error must stay under the tolerance before exit_at_goal ends
  bool exit_at_goal = false;
  /// [s] the motor controller's watchdog (docs/protocol.md). When the loop sent nothing for
  /// longer (the process was stopped, the machine stalled), the wheels have stopped: the law
  /// restarts from rest, so that its acceleration limit counts from zero, not from the last
  /// command.
  double controller_watchdog = 0.2;
};

/// What one period looked like, beyond the StepReport.
struct LoopTick {
  double time = 0;      ///< [s] since the loop started (the source's clock)
  double rms_px = NAN;  ///< RMS pixel distance of the dots from the goal (NaN without dots)
  Convergence convergence = Convergence::converging;
};

struct [[nodiscard]] LoopSummary {
  LoopEnd end = LoopEnd::duration;
  hal::IoStatus link = hal::IoStatus::ok;  ///< the link's last status (the failure for link_failed)
  hal::IoStatus camera = hal::IoStatus::ok;  ///< the camera's last status
  long periods = 0;
  long driving = 0, camera_stopped = 0, dots_lost = 0, law_stopped = 0;
  long stalls = 0;  ///< periods after which the law restarted from rest (see controller_watchdog)
  double time = 0;  ///< [s] when it ended
  double first_at_goal = NAN;  ///< [s] the goal was first reached
  double rms_px = NAN;         ///< the last measured RMS pixel error
  Convergence convergence = Convergence::converging;
};

/// RMS over the N dots of the pixel distance between s and s* (normalized → pixel with px, py).
template <class S, int N> double rms_pixel_error(const Features<S, N>& s,
                                                 const Features<S, N>& s_star,
                                                 const Intrinsics<S>& K) {
  double sum = 0;
  for (int i = 0; i < N; ++i) {
    const double du = double(s(2 * i) - s_star(2 * i)) * double(K.px);
    const double dv = double(s(2 * i + 1) - s_star(2 * i + 1)) * double(K.py);
    sum += du * du + dv * dv;
  }
  return std::sqrt(sum / N);
}

/// Runs until one of LoopEnd happens. `observer(report, tick)` is called after every period.
/// The loop's clock is source.time() when the source has one (the simulator's time), else the
/// steady clock.
template <class Source, class Extract, class Law, class Driver, class Observer>
LoopSummary run_servo(Source& source, Extract& extract, Law& law, Driver& driver,
                      const Intrinsics<typename Law::Scalar>& camera,
                      const Features<typename Law::Scalar, Law::points>& s_star,
                      const LoopOptions& options, const std::atomic<bool>& stop_requested,
                      Observer&& observer) {
  using S = typename Law::Scalar;
  constexpr int N = Law::points;
  const auto start = std::chrono::steady_clock::now();
  auto now = [&]() -> double {
    if constexpr (requires { source.time(); })
      return std::chrono::duration<double>(source.time()).count();
    else
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  // ‖e‖ < tol·√N / f  ⇔  RMS pixel distance < tol (with f the mean focal length in pixels).
  MonitorOptions<double> mo;
  mo.tolerance =
      options.goal_tolerance_px * std::sqrt(double(N)) / (0.5 * double(camera.px + camera.py));
  LyapunovMonitor<double> monitor(mo);

  LoopSummary sum;
  double last_time = 0, under_since = NAN;
  for (;;) {
    if (stop_requested.load(std::memory_order_relaxed)) {
      sum.end = LoopEnd::stop_request;
      break;
    }
    const loop::StepReport<S, N> r = loop::servo_step(
        source, extract, law, driver, options.camera_timeout,
        [&] { return sum.periods > 0 && now() - last_time > options.controller_watchdog; });
    if (r.restarted) ++sum.stalls;
    LoopTick tick;
    tick.time = now();
    ++sum.periods;
    sum.camera = r.camera;
    sum.link = r.link;
    switch (r.outcome) {
      case loop::StepOutcome::driving: ++sum.driving; break;
      case loop::StepOutcome::camera_stopped: ++sum.camera_stopped; break;
      case loop::StepOutcome::dots_lost: ++sum.dots_lost; break;
      case loop::StepOutcome::law_stopped: ++sum.law_stopped; break;
      case loop::StepOutcome::link_failed: break;
    }
    const bool have_dots =
        r.outcome == loop::StepOutcome::driving || r.outcome == loop::StepOutcome::law_stopped;
    if (have_dots) {
      const auto e = (r.features - s_star).template cast<double>();
      monitor.update(e.squaredNorm(), tick.time - last_time);
      tick.rms_px = rms_pixel_error<S, N>(r.features, s_star, camera);
      sum.rms_px = tick.rms_px;
    }
    // A law that judges its own goal (parking: on the estimated pose, held for its hold time)
    // decides; otherwise the image error must stay under the tolerance for goal_hold.
    bool there = false;
    double hold = options.goal_hold;
    if constexpr (requires { law.at_goal(); }) {
      there = law.at_goal();
      hold = 0;
    } else {
      there = have_dots && tick.rms_px < options.goal_tolerance_px;
    }
    if (there) {
      if (std::isnan(sum.first_at_goal)) sum.first_at_goal = tick.time;
      if (std::isnan(under_since)) under_since = tick.time;
    } else {
      under_since = NAN;
    }
    tick.convergence = monitor.status();
    sum.convergence = tick.convergence;
    last_time = tick.time;
    sum.time = tick.time;
    observer(r, tick);

    if (r.outcome == loop::StepOutcome::link_failed) {
      sum.end = LoopEnd::link_failed;
      return sum;  // nothing more can be sent
    }
    if (r.camera == hal::IoStatus::disconnected) {
      sum.end = LoopEnd::camera_lost;  // servo_step has sent the stop
      return sum;
    }
    if (options.exit_at_goal && !std::isnan(under_since) && tick.time - under_since >= hold) {
      sum.end = LoopEnd::goal;
      break;
    }
    if (tick.time >= options.duration) {
      sum.end = LoopEnd::duration;
      break;
    }
  }
  sum.link = driver.stop();
  if (sum.link != hal::IoStatus::ok) sum.end = LoopEnd::link_failed;
  return sum;
}

}  // namespace ibvs::servo
