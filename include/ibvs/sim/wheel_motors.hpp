// The two wheel drives as the law sees them through the motor controller: each wheel follows its
// command with a first-order lag (the paper's PD-regulated DC motors, §V-A) and saturates.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "ibvs/types.hpp"

namespace ibvs::sim {

template <class S> struct WheelMotorOptions {
  S time_constant = S(0.05);  ///< τ [s] of ω̇ = (ω_cmd − ω)/τ; 0 is an ideal motor
  S max_speed = S(20);        ///< |ω| each motor can reach [rad/s]; the command is clamped to it
};

/// Right and left wheel speeds [rad/s], driven towards a command held constant over each
/// interval (zero-order hold), integrated exactly: ω(t+h) = c + (ω(t) − c)·e^(−h/τ).
template <class S> class WheelMotors {
 public:
  explicit WheelMotors(const WheelMotorOptions<S>& options = {}) : options_(options) {}

  /// Saturates each wheel's command on its own, as a real drive does (this can bend the path;
  /// the law's own limits in limits.hpp keep the curvature instead).
  WheelSpeeds<S> saturate(const WheelSpeeds<S>& command) const {
    return command.cwiseMax(-options_.max_speed).cwiseMin(options_.max_speed);
  }

  /// Holds `command` for h seconds. Returns the mean wheel speed over the interval, which is
  /// what moves the robot (the distance each wheel rolls divided by h).
  WheelSpeeds<S> advance(const WheelSpeeds<S>& command, S h) {
    const WheelSpeeds<S> c = saturate(command);
    if (!(options_.time_constant > S(0))) {
      speed_ = c;
      return c;
    }
    const S tau = options_.time_constant;
    const S decay = std::exp(-h / tau);
    const WheelSpeeds<S> start = speed_;
    speed_ = c + (start - c) * decay;
    // ∫₀ʰ (c + (ω₀ − c)e^(−t/τ)) dt / h = c + (ω₀ − c)·τ(1 − e^(−h/τ))/h
    return c + (start - c) * (tau * (S(1) - decay) / h);
  }

  const WheelSpeeds<S>& speed() const { return speed_; }
  void reset(const WheelSpeeds<S>& speed = WheelSpeeds<S>::Zero()) { speed_ = speed; }
  const WheelMotorOptions<S>& options() const { return options_; }

 private:
  WheelMotorOptions<S> options_;
  WheelSpeeds<S> speed_ = WheelSpeeds<S>::Zero();
};

using WheelMotorsf = WheelMotors<float>;
using WheelMotorsd = WheelMotors<double>;

}  // namespace ibvs::sim
