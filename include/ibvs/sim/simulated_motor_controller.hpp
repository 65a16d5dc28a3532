// The motor controller of docs/protocol.md, simulated: it sits on the far end of a serial link
// (a pseudo-terminal in the tests and in `ibvs_servo --serial sim`), decodes the frames with the
// same protocol code as a real controller would, applies the 200 ms watchdog and the wheels'
// first-order lag, and moves a simulated robot with the core's exact-arc odometry (eq 11-13).
//
// Time is injected: every call takes `now`, the simulated time, so tests of the watchdog do not
// depend on how busy the machine is. Reads use real (wall-clock) timeouts only to wait for bytes.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <span>

#include "ibvs/hal/io_status.hpp"
#include "ibvs/hal/protocol.hpp"
#include "ibvs/hal/serial_port.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/sim/wheel_motors.hpp"

namespace ibvs::sim {

template <class S> struct MotorControllerConfig {
  DiffDrive<S> robot{S(0.03), S(0.2)};  ///< true wheel radius and separation [m]
  S wheel_time_constant = S(0.05);  ///< τ of the PD-regulated wheels' first-order lag [s]; 0: none
  std::chrono::nanoseconds watchdog =
      std::chrono::milliseconds(200);  ///< stop after this long without a valid frame
  std::int16_t max_abs_speed =
      hal::protocol::max_raw_speed;  ///< the motors' limit [mrad/s]; faster commands are refused
  std::chrono::nanoseconds telemetry_period{0};                         ///< 0: no telemetry
  std::chrono::nanoseconds max_substep = std::chrono::milliseconds(1);  ///< odometry step
};

template <class S, hal::SerialPort Port> class SimulatedMotorController {
 public:
  using Scalar = S;
  using Config = MotorControllerConfig<S>;
  using ns = std::chrono::nanoseconds;

  /// Starts at rest at `pose`, at simulated time `start`; the watchdog counts from `start`.
  SimulatedMotorController(Port& port, const Config& config, const Pose2<S>& pose = {},
                           ns start = ns(0))
      : port_(&port),
        config_(config),
        decoder_(config.max_abs_speed),
        pose_(pose),
        motors_({config.wheel_time_constant, hal::protocol::from_counts<S>(config.max_abs_speed)}),
        time_(start),
        last_valid_(start),
        last_telemetry_(start) {}

  /// advance(now), then receive(now, wait), then telemetry when due. Returns the link's state.
  hal::IoStatus step(ns now, ns wait = ns(0)) {
    advance(now);
    const hal::IoStatus s = receive(now, wait);
    if (s != hal::IoStatus::ok) return s;
    return send_telemetry_if_due(now);
  }

  /// Moves the wheels and the robot from the last time to `now`. If the watchdog expires inside
  /// the interval, the wheels aim at zero from that instant on.
  void advance(ns now) {
    if (now <= time_) return;
    const ns expiry = last_valid_ + config_.watchdog;
    if (!watchdog_tripped_ && expiry < now) {
      if (expiry > time_) integrate(expiry - time_);
      time_ = std::max(time_, expiry);
      watchdog_tripped_ = true;
      target_.setZero();
    }
    integrate(now - time_);
    time_ = now;
  }

  /// Reads what the port has (waiting at most `wait` for the first byte) and applies every valid
  /// command as of `now`. ok unless the link failed (timeout = no bytes is ok).
  hal::IoStatus receive(ns now, ns wait = ns(0)) {
    ns budget = wait;
    for (int reads = 0; reads < 64; ++reads) {  // bounded even when flooded
      std::array<std::uint8_t, 64> chunk{};
      const hal::IoResult r = port_->read(chunk, budget);
      if (r.status == hal::IoStatus::timeout) return hal::IoStatus::ok;
      if (r.status != hal::IoStatus::ok) return r.status;
      for (std::size_t i = 0; i < r.bytes; ++i) consume(chunk[i], now);
      budget = ns(0);
    }
    return hal::IoStatus::ok;
  }

  /// Waits (wall clock, at most `timeout`) until at least one more valid frame was accepted.
  hal::IoStatus wait_for_command(ns now, ns timeout) {
    const std::uint32_t before = decoder_.stats().frames;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (decoder_.stats().frames == before) {
      const auto left = std::chrono::duration_cast<ns>(deadline - std::chrono::steady_clock::now());
      if (left <= ns(0)) return hal::IoStatus::timeout;
      std::array<std::uint8_t, 1> one{};
      const hal::IoResult r = port_->read(one, left);
      if (r.status == hal::IoStatus::timeout) return hal::IoStatus::timeout;
      if (r.status != hal::IoStatus::ok) return r.status;
      consume(one[0], now);
    }
    return hal::IoStatus::ok;
  }

  /// Writes a telemetry frame now (zero write timeout: a full line drops it).
  hal::IoStatus send_telemetry(ns now) {
    last_telemetry_ = now;
    std::int16_t r = 0, l = 0;
    hal::protocol::to_counts(motors_.speed()(0), r);
    hal::protocol::to_counts(motors_.speed()(1), l);
    std::uint8_t flags = 0;
    if (stopped_) flags |= hal::protocol::flag::stopped;
    if (watchdog_tripped_) flags |= hal::protocol::flag::watchdog_tripped;
    hal::protocol::FrameBytes bytes{};
    (void)hal::protocol::encode(  // always ok: to_counts keeps r and l in range
        {hal::protocol::FrameType::telemetry, last_sequence_, flags, r, l}, bytes);
    const hal::IoResult w = port_->write(std::span<const std::uint8_t>(bytes), ns(0));
    return w.status == hal::IoStatus::timeout ? hal::IoStatus::ok : w.status;
  }

  const Pose2<S>& pose() const { return pose_; }
  /// Measured (ω_r, ω_l) [rad/s].
  const WheelSpeeds<S>& wheel_speeds() const { return motors_.speed(); }
  /// What the wheels aim at: the last command, or zero after a stop or the watchdog.
  const WheelSpeeds<S>& target() const { return target_; }
  bool watchdog_tripped() const { return watchdog_tripped_; }
  bool stopped() const { return stopped_; }
  std::uint8_t last_sequence() const { return last_sequence_; }
  /// Accepted commands whose sequence number was not the previous one + 1.
  std::uint32_t sequence_gaps() const { return gaps_; }
  const hal::protocol::DecoderStats& decoder_stats() const { return decoder_.stats(); }
  ns time() const { return time_; }

 private:
  void consume(std::uint8_t byte, ns now) {
    hal::protocol::Frame f;
    if (!decoder_.push(byte, f) || f.type != hal::protocol::FrameType::wheel_command) return;
    if (have_sequence_ && f.sequence != std::uint8_t(last_sequence_ + 1)) ++gaps_;
    have_sequence_ = true;
    last_sequence_ = f.sequence;
    last_valid_ = std::max(now, time_);
    watchdog_tripped_ = false;
    stopped_ = (f.flags & hal::protocol::flag::stop) != 0;
    target_ = WheelSpeeds<S>(hal::protocol::from_counts<S>(f.right),
                             hal::protocol::from_counts<S>(f.left));
  }

  /// Holds the target for `span` in substeps: the wheels follow it with their first-order lag
  /// (WheelMotors), and the pose moves by odometry_step with each substep's mean wheel speeds.
  void integrate(ns span) {
    const ns step = config_.max_substep > ns(0) ? config_.max_substep : span;
    while (span > ns(0)) {
      const ns h = std::min(step, span);
      const S dt = S(std::chrono::duration<double>(h).count());
      const WheelSpeeds<S> mean = motors_.advance(target_, dt);
      const Vec2<S> u = config_.robot.unicycle_from_wheels(mean);  // (v, ω), eq 5 and 8
      pose_ = odometry_step(pose_, u(0), u(1), dt);
      span -= h;
    }
  }

  hal::IoStatus send_telemetry_if_due(ns now) {
    if (config_.telemetry_period <= ns(0) || now - last_telemetry_ < config_.telemetry_period)
      return hal::IoStatus::ok;
    return send_telemetry(now);
  }

  Port* port_;
  Config config_;
  hal::protocol::Decoder decoder_;
  Pose2<S> pose_;
  WheelMotors<S> motors_;
  WheelSpeeds<S> target_ = WheelSpeeds<S>::Zero();
  ns time_;
  ns last_valid_;
  ns last_telemetry_;
  bool watchdog_tripped_ = false;
  bool stopped_ = false;
  bool have_sequence_ = false;
  std::uint8_t last_sequence_ = 0;
  std::uint32_t gaps_ = 0;
};

using MotorControllerConfigf = MotorControllerConfig<float>;
using MotorControllerConfigd = MotorControllerConfig<double>;
template <class Port> using SimulatedMotorControllerf = SimulatedMotorController<float, Port>;
template <class Port> using SimulatedMotorControllerd = SimulatedMotorController<double, Port>;

}  // namespace ibvs::sim
