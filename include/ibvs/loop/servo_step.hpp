// One period of the servo loop, generic over the hardware concepts: frame → features → law →
// wheels. It holds the loop's safety rules in one place: a silent camera, lost dots or a law
// that refuses all send the stop frame in the same period, and a failing link is reported so
// the program can exit. Any hal::FrameSource, feature extractor, law and hal::WheelDriver plug in.
#pragma once

#include <chrono>
#include <concepts>
#include <cstdint>
#include <utility>

#include "ibvs/hal/frame_source.hpp"
#include "ibvs/hal/camera_frame.hpp"
#include "ibvs/hal/io_status.hpp"
#include "ibvs/hal/wheel_driver.hpp"
#include "ibvs/ibvs_law.hpp"
#include "ibvs/nodiscard.hpp"
#include "ibvs/types.hpp"

namespace ibvs::loop {

/// Turns a frame into N points' normalized coordinates (eq 20-21), or says they are not all
/// there (returns false). The vision module's tracker, wrapped, is one.
template <class E, class S, int N>
concept FeatureExtractor = requires(E& extract, const hal::CameraFrame& frame, Features<S, N>& s) {
  { extract(frame, s) } -> std::same_as<bool>;
};

/// A control law with IbvsLaw's per-image call.
template <class L>
concept ServoLaw = requires {
  typename L::Scalar;
  L::points;
}
&&requires(L& law, const Features<typename L::Scalar, L::points>& s) {
  { law.step(s) } -> std::same_as<Command<typename L::Scalar>>;
};

enum class IBVS_NODISCARD_ENUM StepOutcome : std::uint8_t {
  driving,         ///< wheel speeds from the law were sent
  camera_stopped,  ///< no frame (timeout, unplugged): stop sent
  dots_lost,       ///< the features are not all there: stop sent
  law_stopped,     ///< the law refused (see law_status): stop sent
  link_failed,     ///< the wheel driver failed (see link): the robot may not have stopped
};

constexpr const char* to_string(StepOutcome o) {
  switch (o) {
    case StepOutcome::driving: return "driving";
    case StepOutcome::camera_stopped: return "camera_stopped";
    case StepOutcome::dots_lost: return "dots_lost";
    case StepOutcome::law_stopped: return "law_stopped";
    case StepOutcome::link_failed: return "link_failed";
  }
  return "unknown";
}

template <class S, int N> struct [[nodiscard]] StepReport {
  StepOutcome outcome = StepOutcome::camera_stopped;
  hal::IoStatus camera = hal::IoStatus::ok;  ///< what next_frame() said
  hal::IoStatus link = hal::IoStatus::ok;    ///< what send() or stop() said
  Status law_status = Status::ok;            ///< the law's status (ok unless it ran and refused)
  Command<S> command{};                      ///< what the law computed (zero unless driving)
  Features<S, N> features = Features<S, N>::Zero();  ///< valid unless camera_stopped / dots_lost
  hal::CameraFrame frame{};  ///< the frame used (valid until the source's next call)
  bool restarted = false;    ///< the frame came after a stall: the law restarted from rest
};

/// servo_step's default: no stall is ever detected.
struct NeverStalled {
  constexpr bool operator()() const { return false; }
};

/// One period. Allocates nothing beyond what the four parts do. `stalled()` is asked once a
/// frame has arrived: true when so much time passed since the last command that the motor
/// controller's watchdog has stopped the wheels; the law then restarts from rest, so that its
/// acceleration limit counts from zero.
template <class Source, class Extract, class Law, class Driver, class Stalled = NeverStalled>
requires hal::FrameSource<Source> && ServoLaw<Law> && hal::WheelDriver<Driver> &&
    std::same_as<typename Law::Scalar, typename Driver::Scalar> &&
    FeatureExtractor<Extract, typename Law::Scalar, Law::points> && std::predicate<Stalled&>
        StepReport<typename Law::Scalar, Law::points> servo_step(
            Source& source, Extract& extract, Law& law, Driver& driver,
            std::chrono::nanoseconds camera_timeout, Stalled stalled = {}) {
  StepReport<typename Law::Scalar, Law::points> r;
  auto restart_law = [&] {
    if constexpr (requires { law.reset(); }) law.reset();
  };
  auto stop_because = [&](StepOutcome why) {
    restart_law();  // the next good step starts from rest
    r.link = driver.stop();
    r.outcome = r.link == hal::IoStatus::ok ? why : StepOutcome::link_failed;
    return r;
  };
  r.camera = source.next_frame(camera_timeout, r.frame);
  if (r.camera != hal::IoStatus::ok) return stop_because(StepOutcome::camera_stopped);
  if (stalled()) {
    restart_law();
    r.restarted = true;
  }
  if (!extract(std::as_const(r.frame), r.features)) return stop_because(StepOutcome::dots_lost);
  r.command = law.step(r.features);
  r.law_status = r.command.status;
  if (!r.command.ok()) return stop_because(StepOutcome::law_stopped);
  r.link = driver.send(r.command.wheels);
  r.outcome = r.link == hal::IoStatus::ok ? StepOutcome::driving : StepOutcome::link_failed;
  return r;
}

/// A hal::WheelDriver that drives nothing: `ibvs_servo --dry-run`. Remembers the last command.
template <class S> struct NoWheels {
  using Scalar = S;
  WheelSpeeds<S> last = WheelSpeeds<S>::Zero();
  long sends = 0;
  long stops = 0;
  hal::IoStatus send(const WheelSpeeds<S>& w) {
    last = w;
    ++sends;
    return hal::IoStatus::ok;
  }
  hal::IoStatus stop() {
    last.setZero();
    ++stops;
    return hal::IoStatus::ok;
  }
};

using NoWheelsf = NoWheels<float>;
using NoWheelsd = NoWheels<double>;

}  // namespace ibvs::loop
