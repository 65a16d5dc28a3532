// ibvs_servo: the program a robot builder runs on the BeagleBone Black. Camera → dots → law
// (parking, or the paper's IBVS) → wheel limits → protocol frames on the UART, every period, in
// ibvs::LoopScalar (float on the board). `--camera sim --serial sim` (the default) runs the same
// code against a rendered world and a simulated motor controller on a pseudo-terminal. See
// docs/hardware.md.
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

#include <sched.h>
#include <sys/mman.h>

#include <ibvs/hal/protocol_wheel_driver.hpp>
#include <ibvs/angle.hpp>
#include <ibvs/loop/loop_scalar.hpp>
#include <ibvs/loop/parking_servo_law.hpp>
#include <ibvs/loop/servo_step.hpp>
#include <ibvs/loop/tracked_features.hpp>
#include <ibvs/ibvs_law.hpp>
#include <ibvs/linux/uart.hpp>
#include <ibvs/linux/v4l2_camera.hpp>
#include <ibvs/types.hpp>

#include "servo_cli.hpp"
#include "servo_config.hpp"
#include "replace_file.hpp"
#include "servo_loop.hpp"
#include "sim_world.hpp"
#if IBVS_SERVO_FIRMWARE
#include "firmware_world.hpp"
#endif

namespace {

using namespace ibvs;
using namespace ibvs::servo;
using S = ibvs::LoopScalar;  // float on the board (NEON), double elsewhere
using hal::IoStatus;

enum Exit : int { exit_ok = 0, exit_hardware = 1, exit_usage = 2, exit_goal_missed = 3 };

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free);

extern "C" void on_signal(int number) {
  g_signal.store(number, std::memory_order_relaxed);
  g_stop.store(true, std::memory_order_relaxed);
}

/// Every catchable signal whose default would end the process ends the loop instead, which then
/// sends the stop frame and closes the log. SIGPIPE is ignored: a closed stdout (ibvs_servo |
/// head) or link is an EPIPE error where it happens.
void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking poll returns at once
  for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM,
                      SIGPROF, SIGXCPU, SIGXFSZ, SIGPWR})
    sigaction(s, &sa, nullptr);
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGPIPE, &ignore, nullptr);
}

int fail(const char* what, IoStatus s, const std::string& path) {
  std::fprintf(stderr, "ibvs_servo: %s %s: %s\n", what, path.c_str(), hal::to_string(s));
  return exit_hardware;
}

/// SCHED_FIFO at `priority` and every page locked, so neither another process nor a page fault
/// delays a command. The control step allocates nothing, so locking once here is enough.
bool go_realtime(int priority) {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr,
                 "ibvs_servo: --realtime: mlockall: %s (needs root, CAP_IPC_LOCK or "
                 "LimitMEMLOCK=infinity)\n",
                 std::strerror(errno));
    return false;
  }
  sched_param p{};
  p.sched_priority = priority;
  if (::sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
    std::fprintf(stderr, "ibvs_servo: --realtime: SCHED_FIFO %d: %s (needs root or CAP_SYS_NICE)\n",
                 priority, std::strerror(errno));
    return false;
  }
  return true;
}

/// Four points at the corners of a square, in the order the target is written (top-left,
/// top-right, bottom-right, bottom-left): what --teach orders the dots it finds by.
Features<S, kDots> canonical_order(const ServoConfig& c) {
  const S u = S(c.width) / 2, v = S(c.height) / 2, h = S(c.height) / 4;
  Features<S, kDots> f;
  f << u - h, v - h, u + h, v - h, u + h, v + h, u - h, v + h;
  return f;
}

/// --teach: the first frame in which four dots are found becomes the target, written into the
/// configuration file in place.
template <class Source>
int teach(Source& camera, const ServoConfig& c, const std::string& config_path) {
  loop::TrackedFeatures<S, kDots> dots(c.intrinsics.cast<S>(), canonical_order(c),
                                       c.tracking_options<S>());
  const auto timeout = nanoseconds_from_seconds(c.camera_timeout);
  for (int attempt = 0; attempt < 60; ++attempt) {  // about two seconds: auto exposure settles
    hal::CameraFrame frame;
    const IoStatus s = camera.next_frame(timeout, frame);
    if (s == IoStatus::disconnected) return fail("camera", s, "");
    if (s != IoStatus::ok) continue;
    Features<S, kDots> ignored;
    if (!dots(frame, ignored)) continue;
    const Features<double, kDots> pixels = dots.pixels().template cast<double>();
    std::ifstream in(config_path);
    std::ostringstream text;
    text << in.rdbuf();
    const std::string updated = with_target_dots(text.str(), pixels);
    const ConfigResult check =
        parse_config(updated, {}, std::filesystem::path(config_path).parent_path());
    if (!check.ok() || !check.config.has_target) {
      std::fprintf(stderr,
                   "ibvs_servo: --teach: the updated configuration does not read back: %s\n",
                   check.errors.empty() ? "no dots" : check.errors.front().message.c_str());
      return exit_usage;
    }
    if (const ReplaceResult r = replace_file(config_path, updated); !r.ok()) {
      std::fprintf(stderr, "ibvs_servo: --teach: %s (%s %s)\n", r.error.c_str(),
                   config_path.c_str(), r.replaced ? "was replaced" : "is unchanged");
      return exit_hardware;
    }
    std::printf("taught: dots =");
    for (int i = 0; i < 2 * kDots; ++i) std::printf(" %.3f", pixels(i));
    std::printf("\nwritten to %s ([target] depth kept: measure it and set it)\n",
                config_path.c_str());
    return exit_ok;
  }
  std::fprintf(
      stderr, "ibvs_servo: --teach: no frame with four dots in 60 frames (last search: %s; %s)\n",
      vision::to_string(dots.last_acquisition()),
      vision::describe(dots.tracker().full_frame_counts(), dots.tracker().config().detector)
          .c_str());
  return exit_hardware;
}

/// What the simulator knows and a real robot does not: the true pose and wheel speeds.
struct TruthColumns {
  std::function<WheelSpeeds<double>()> wheels;  ///< the motors' true speeds
  std::function<Pose2<double>()> pose;
};

/// The parking law (law.type = park) shows its estimate on the status line and in the log.
template <class Law> constexpr bool is_parking = requires(const Law& l) { l.last().park; };

constexpr double kDegrees = 57.29577951308232;

/// What the parking law believes: its mode, and the estimate in the goal's frame with its 1σ.
template <class Law> void print_park_status(const Law& law) {
  const auto& p = law.last();
  const auto& e = p.park.error;
  const auto& P = p.belief.covariance;
  std::printf(
      "%-8s %-15s along %+7.3f lateral %+7.3f m heading %+6.2f deg (1 sigma %5.1f mm "
      "%5.2f deg)  ",
      park::to_string(p.park.mode), park::to_string(p.park.outcome), double(e.x), double(e.y),
      double(e.theta) * kDegrees, 1e3 * std::sqrt(double(std::max(P(0, 0), P(1, 1)))),
      std::sqrt(double(P(2, 2))) * kDegrees);
}

/// The loop and everything around it, for any camera, law and wheel driver.
template <class Source, class Law, class Driver>
int servo_with(Source& camera, Law& law, Driver& wheels, const ServoConfig& c, const CliOptions& o,
               std::FILE* log, const TruthColumns& truth) {
  const Intrinsics<S> K = c.intrinsics.cast<S>();
  const Features<S, kDots> s_star = c.desired_features<S>();
  loop::TrackedFeatures<S, kDots> dots(K, c.target_pixels.cast<S>(), c.tracking_options<S>());

  LoopOptions lo;
  lo.camera_timeout = nanoseconds_from_seconds(c.camera_timeout);
  lo.duration = !std::isnan(o.duration) ? o.duration : o.camera == "sim" ? 60.0 : INFINITY;
  lo.goal_tolerance_px = o.goal_tolerance;
  lo.exit_at_goal = o.exit_at_goal;

  if (log) {
    std::fputs("t,frame,outcome,camera,link,law,rms_px,convergence,omega_r,omega_l,limited", log);
    for (int i = 1; i <= kDots; ++i) std::fprintf(log, ",u%d,v%d", i, i);
    if constexpr (is_parking<Law>)
      std::fputs(
          ",park_mode,park_outcome,passes,along,lateral,heading,sigma_position,"
          "sigma_heading,update",
          log);
    if (truth.pose) std::fputs(",true_x,true_y,true_theta", log);
    if (truth.wheels) std::fputs(",wheel_r,wheel_l", log);
    std::fputc('\n', log);
  }
  double next_status = 0;
  long frames_at_status = 0;
  auto observe = [&](const loop::StepReport<S, kDots>& r, const LoopTick& t) {
    const Features<S, kDots> px = dots.pixels();
    if (log) {
      std::fprintf(log, "%.4f,%u,%s,%s,%s,%s,%.4f,%s,%.5f,%.5f,%d", t.time,
                   unsigned(r.frame.sequence), loop::to_string(r.outcome), hal::to_string(r.camera),
                   hal::to_string(r.link), ibvs::to_string(r.law_status), t.rms_px,
                   ibvs::to_string(t.convergence), double(r.command.wheels(0)),
                   double(r.command.wheels(1)), int(r.command.limited));
      for (int i = 0; i < 2 * kDots; ++i) std::fprintf(log, ",%.3f", double(px(i)));
      if constexpr (is_parking<Law>) {
        const auto& p = law.last();
        const auto& P = p.belief.covariance;
        std::fprintf(log, ",%s,%s,%d,%.5f,%.5f,%.5f,%.5f,%.5f,%s", park::to_string(p.park.mode),
                     park::to_string(p.park.outcome), p.park.passes, double(p.park.error.x),
                     double(p.park.error.y), double(p.park.error.theta),
                     std::sqrt(double(std::max(P(0, 0), P(1, 1)))), std::sqrt(double(P(2, 2))),
                     pose::to_string(p.update));
      }
      if (truth.pose) {
        const Pose2<double> p = truth.pose();
        std::fprintf(log, ",%.5f,%.5f,%.5f", p.x, p.y, p.theta);
      }
      if (truth.wheels) {
        const WheelSpeeds<double> w = truth.wheels();
        std::fprintf(log, ",%.5f,%.5f", w(0), w(1));
      }
      std::fputc('\n', log);
      if (std::ferror(log)) g_stop.store(true);  // a log that cannot be written ends the run
    }
    ++frames_at_status;
    if (!o.quiet && t.time >= next_status) {
      std::printf("[%7.1f s] %-14s ", t.time, loop::to_string(r.outcome));
      if constexpr (is_parking<Law>)
        print_park_status(law);
      else
        std::printf("rms %7.2f px  %-10s  ", t.rms_px, ibvs::to_string(t.convergence));
      std::printf("wheels %+6.2f %+6.2f rad/s  %ld periods\n", double(r.command.wheels(0)),
                  double(r.command.wheels(1)), frames_at_status);
      std::fflush(stdout);
      frames_at_status = 0;
      next_status += 1.0;
    }
  };

  const LoopSummary sum = run_servo(camera, dots, law, wheels, K, s_star, lo, g_stop, observe);
  const bool log_failed = log && (std::fflush(log) != 0 || std::ferror(log));
  const int log_errno = errno;

  if (const int sig = g_signal.load(); sum.end == LoopEnd::stop_request && sig != 0)
    std::printf("stop requested by SIG%s\n", sigabbrev_np(sig));
  std::printf(
      "ended: %s after %.2f s, %ld periods (driving %ld, camera stopped %ld, dots lost %ld, law "
      "stopped %ld, stalls %ld)\n",
      to_string(sum.end), sum.time, sum.periods, sum.driving, sum.camera_stopped, sum.dots_lost,
      sum.law_stopped, sum.stalls);
  if constexpr (is_parking<Law>) {
    std::printf("estimate (reverse passes: %d): ", law.last().park.passes);
    print_park_status(law);
    if (!std::isnan(sum.first_at_goal))
      std::printf("\nparked (within %.3g m and %.3g rad on the estimate) first at %.2f s\n",
                  c.position_tolerance, c.heading_tolerance, sum.first_at_goal);
    else
      std::printf("\nnot parked\n");
  } else {
    std::printf("image error: %.3f px RMS (%s; goal %.3g px", sum.rms_px,
                ibvs::to_string(sum.convergence), o.goal_tolerance);
    if (!std::isnan(sum.first_at_goal))
      std::printf(", first reached at %.2f s)\n", sum.first_at_goal);
    else
      std::printf(", not reached)\n");
  }
  if (truth.pose) {
    const Pose2<double> p = truth.pose();
    std::printf(
        "true pose: x %.4f m, y %.4f m, theta %.4f rad (the goal is 0 0 0): %.1f mm and "
        "%.2f deg off\n",
        p.x, p.y, p.theta, 1e3 * std::hypot(p.x, p.y), std::abs(wrap_angle(p.theta)) * kDegrees);
  }
  const int status = [&] {
    switch (sum.end) {
      case LoopEnd::link_failed:
        std::fprintf(stderr, "ibvs_servo: serial link failed: %s: the robot may not have stopped\n",
                     hal::to_string(sum.link));
        return exit_hardware;
      case LoopEnd::camera_lost:
        std::fprintf(stderr, "ibvs_servo: camera lost: %s (wheels stopped)\n",
                     hal::to_string(sum.camera));
        return exit_hardware;
      case LoopEnd::duration:
        if (o.exit_at_goal) {
          std::fprintf(stderr, "ibvs_servo: the goal was not reached in %.1f s\n", sum.time);
          return exit_goal_missed;
        }
        return exit_ok;
      case LoopEnd::goal:
      case LoopEnd::stop_request: return exit_ok;
    }
    return exit_ok;
  }();
  if (log_failed) {
    std::fprintf(stderr, "ibvs_servo: cannot write the log %s: %s\n", o.log.c_str(),
                 std::strerror(log_errno));
    return exit_hardware;
  }
  return status;
}

/// The law the configuration asks for. check_law() has accepted it.
template <class Source, class Driver> int servo(Source& camera, Driver& wheels,
                                                const ServoConfig& c, const CliOptions& o,
                                                std::FILE* log, const TruthColumns& truth) {
  if (c.law_type == LawType::park) {
    loop::ParkingServoLaw<S, kDots> law(c.parking_config<S>(), c.pinhole_target_pixels<S>());
    return servo_with(camera, law, wheels, c, o, log, truth);
  }
  IbvsLaw<S, kDots> law(c.robot.cast<S>(), c.mount().cast<S>(), c.desired_features<S>(),
                        c.target_depths.cast<S>(), c.law_options().cast<S>());
  return servo_with(camera, law, wheels, c, o, log, truth);
}

/// Whether the configured law can run: what is wrong, or empty.
std::string check_law(const ServoConfig& c) {
  if (c.law_type == LawType::ibvs) {
    const IbvsLaw<double, kDots> check(c.robot, c.mount(), c.desired_features<double>(),
                                       c.target_depths, c.law_options());
    if (check.configuration_problem() == Status::ok) return {};
    return std::string("the law cannot run with this configuration: ") +
           to_string(check.configuration_problem());
  }
  if (!c.has_layout)
    return "law.type = park needs the dots' positions on the target: give [target] layout, or "
           "use law.type = ibvs";
  // In the loop's own scalar: a value that fits a double may not fit a float.
  const auto config = c.parking_config<S>();
  const Features<S, kDots> taught = c.pinhole_target_pixels<S>();
  const auto goal = park::Parking<S, kDots>::goal_from_pixels(config, taught);
  if (!goal.ok()) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the [target] layout does not fit the [target] dots as this camera and mount "
                  "see them: %s (%.2f px RMS)",
                  to_string(goal.status), double(goal.rms));
    return buf;
  }
  const Status s = park::Parking<S, kDots>(config, taught).configuration_problem();
  if (s != Status::ok)
    return std::string("the parking law cannot run with this configuration: ") + to_string(s);
  return {};
}

/// The wheel driver: protocol frames on a UART (or the simulated controller's terminal), or none
/// (--dry-run). Given `followed`, the commands also go there: the simulated robot of a dry run or
/// of a bench test follows them.
template <class Source> int with_wheels(Source& camera, const ServoConfig& c, const CliOptions& o,
                                        std::FILE* log, const std::string* link_device,
                                        const TruthColumns& truth,
                                        loop::NoWheels<S>* followed = nullptr) {
  if (o.dry_run) {
    loop::NoWheels<S> own;
    return servo(camera, followed ? *followed : own, c, o, log, truth);
  }
  const std::string path = link_device ? *link_device : o.serial;
  linux_hal::UartPort uart;
  if (const IoStatus s = uart.open(path.c_str(), c.baud); s != IoStatus::ok)
    return fail("cannot open serial port", s, path);
  const auto write_timeout = nanoseconds_from_seconds(c.write_timeout);
  hal::ProtocolWheelDriver<S, linux_hal::UartPort> wheels(uart, write_timeout);
  if (followed) {
    RecordingWheels<decltype(wheels)> recorded(wheels, *followed);
    return servo(camera, recorded, c, o, log, truth);
  }
  return servo(camera, wheels, c, o, log, truth);
}

}  // namespace

int main(int argc, char** argv) {
  const CliResult cli = parse_command_line(argc, argv);
  if (!cli.ok()) {
    std::fprintf(stderr, "ibvs_servo: %s\n", cli.error.c_str());
    return exit_usage;
  }
  const CliOptions& o = cli.options;
  if (o.help) {
    std::fputs(usage_text, stdout);
    return exit_ok;
  }

  const ConfigResult config = o.config.empty() ? ConfigResult{} : load_config(o.config);
  constexpr std::size_t shown_errors = 20;  // a hostile file must not flood the terminal
  for (const ConfigError& e : config.errors) {
    if (&e - config.errors.data() == shown_errors) {
      std::fprintf(stderr, "%s: ... and %zu more errors\n", o.config.c_str(),
                   config.errors.size() - shown_errors);
      break;
    }
    if (e.line > 0)
      std::fprintf(stderr, "%s:%d: %s\n", o.config.c_str(), e.line, e.message.c_str());
    else
      std::fprintf(stderr, "%s: %s\n", o.config.empty() ? "defaults" : o.config.c_str(),
                   e.message.c_str());
  }
  if (!config.ok()) return exit_usage;
  ServoConfig c = config.config;
  if (!c.has_target && !o.config.empty() && !o.teach && !o.print_config) {
    std::fprintf(stderr, "ibvs_servo: no [target] dots in %s: give them, or --teach them\n",
                 o.config.c_str());
    return exit_usage;
  }
  if (!c.has_target) {  // built-in defaults: the example robot's target (apps/ibvs_servo/robot.ini)
    c.target_pixels << 260, 180, 380, 180, 380, 300, 260, 300;
    c.has_target = !o.teach;
    if (o.config.empty()) {
      c.layout << -0.1, 0.1, 0.1, -0.1,  // right [m]
          0.3, 0.3, 0.1, 0.1;            // up
      c.has_layout = true;
    }
  }
  if (o.print_config) {
    std::fputs(format_config(c).c_str(), stdout);
    return exit_ok;
  }
  const bool sim_camera = o.camera == "sim", avr_serial = o.serial == "avr" && !o.dry_run;
  const bool sim_serial = (o.serial == "sim" || o.serial == "avr") && !o.dry_run;
  if (!sim_camera && sim_serial && !o.teach) {
    std::fprintf(stderr,
                 "ibvs_servo: the simulated motor controller moves the simulated robot, which only "
                 "the simulated "
                 "camera sees: use --camera sim, or --dry-run to try a real camera alone\n");
    return exit_usage;
  }
  if (!o.teach) {
    if (const std::string why = check_law(c); !why.empty()) {
      std::fprintf(stderr, "ibvs_servo: %s\n", why.c_str());
      return exit_usage;
    }
  }

  std::FILE* log = nullptr;
  if (!o.log.empty() && !o.teach) {
    std::error_code same_ec;
    if (!o.config.empty() && std::filesystem::equivalent(o.log, o.config, same_ec)) {
      std::fprintf(stderr, "ibvs_servo: --log %s is the configuration file: give another path\n",
                   o.log.c_str());
      return exit_usage;
    }
    log = std::fopen(o.log.c_str(), "w");
    if (!log) {
      std::fprintf(stderr, "ibvs_servo: cannot write the log %s: %s\n", o.log.c_str(),
                   std::strerror(errno));
      return exit_usage;
    }
  }
  struct CloseLog {
    std::FILE* f;
    ~CloseLog() {
      if (f) std::fclose(f);
    }
  } close_log{log};

  install_signal_handlers();
  if (o.realtime && !go_realtime(o.realtime_priority)) return exit_hardware;

  if (!sim_camera) {
    linux_hal::V4l2Camera camera;
    linux_hal::CaptureConfig cc;
    cc.width = c.width;
    cc.height = c.height;
    cc.frames_per_second = c.fps;
    if (const IoStatus s = camera.open(o.camera.c_str(), cc); s != IoStatus::ok)
      return fail("cannot open camera", s, o.camera);
    if (o.teach) return teach(camera, c, o.config);
    return with_wheels(camera, c, o, log, nullptr, {});
  }

  // The simulated world.
  std::string why;
  const std::optional<sim::DiscTarget<kDots>> target = world_target(c, why);
  if (!target) {
    std::fprintf(stderr, "ibvs_servo: --camera sim: %s\n", why.c_str());
    return exit_usage;
  }
  const sim::SimulatedCameraOptions co = simulated_camera_options(c, o.sim_drop_frames);
  auto run_sim = [&](auto& camera, const std::string* device,
                     std::function<WheelSpeeds<double>()> wheels, loop::NoWheels<S>* followed) {
    if (o.sim_hide_dot != 0)
      camera.hide_dot(o.sim_hide_dot - 1, nanoseconds_from_seconds(o.sim_hide_at));
    const TruthColumns truth{std::move(wheels), [&camera] { return camera.last_pose(); }};
    if (o.teach) return teach(camera, c, o.config);
    if (followed && !o.dry_run) {  // a real controller: frames at the camera's rate
      RealTimeCamera<std::remove_reference_t<decltype(camera)>> paced(camera, co.period);
      return with_wheels(paced, c, o, log, device, truth, followed);
    }
    return with_wheels(camera, c, o, log, device, truth, followed);
  };
  if (avr_serial && !o.teach) {
#if IBVS_SERVO_FIRMWARE
    FirmwareMotorLink link;
    if (!link.open(c, o.firmware.empty() ? IBVS_FIRMWARE_ELF : o.firmware, why)) {
      std::fprintf(stderr, "ibvs_servo: --serial avr: %s\n", why.c_str());
      return exit_hardware;
    }
    sim::SimulatedCamera<kDots, PoseOf<FirmwareMotorLink>> camera(c.intrinsics, c.mount(), *target,
                                                                  co, {&link});
    return run_sim(
        camera, &link.device(), [&link] { return link.wheel_speeds(); }, nullptr);
#else
    std::fprintf(stderr,
                 "ibvs_servo: --serial avr: this ibvs_servo was built without the firmware "
                 "simulator (configure with -DIBVS_BUILD_FIRMWARE=ON; needs gcc-avr and "
                 "libsimavr-dev)\n");
    return exit_usage;
#endif
  }
  if (sim_serial || o.teach) {
    SimulatedMotorLink link;
    ServoConfig world = c;
    if (o.teach)
      world.sim_start = {0.0, 0.0,
                         0.0};  // teaching happens at the goal: the simulated robot is put there
    if (const IoStatus s = link.open(world); s != IoStatus::ok)
      return fail("cannot create", s, "the simulated link");
    if (!std::isnan(o.sim_kill_controller))
      link.kill_at(nanoseconds_from_seconds(o.sim_kill_controller));
    sim::SimulatedCamera<kDots, PoseOf<SimulatedMotorLink>> camera(c.intrinsics, c.mount(), *target,
                                                                   co, {&link});
    return run_sim(
        camera, &link.device(), [&link] { return link.controller().wheel_speeds(); }, nullptr);
  }
  // --dry-run: nothing is sent. --serial PATH: the bench test of a real motor controller, the
  // frames sent in real time. Either way the simulated robot turns its wheels as commanded.
  loop::NoWheels<S> commanded;
  CommandFollowingRobot<loop::NoWheels<S>> robot(c.robot, c.sim_start, commanded);
  sim::SimulatedCamera<kDots, PoseOf<CommandFollowingRobot<loop::NoWheels<S>>>> camera(
      c.intrinsics, c.mount(), *target, co, {&robot});
  return run_sim(camera, nullptr, nullptr, &commanded);
}
