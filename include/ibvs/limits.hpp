// Wheel speed and acceleration limits that keep the commanded path's curvature.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "ibvs/types.hpp"

namespace ibvs {

/// Bounds on each wheel's angular speed [rad/s] and angular acceleration [rad/s²]. Infinite
/// (the default) means that bound is off.
template <class S> struct WheelLimits {
  S max_speed = std::numeric_limits<S>::infinity();
  S max_acceleration = std::numeric_limits<S>::infinity();

  bool valid() const { return max_speed > S(0) && max_acceleration > S(0); }  // NaN fails too

  template <class T> WheelLimits<T> cast() const { return {T(max_speed), T(max_acceleration)}; }

  /// Limits `wanted` given the command `previous` sent one period `dt` ago.
  ///
  /// Both wheels are scaled by one factor k ∈ [0, 1], so ω_r/ω_l and with it the curvature of
  /// the path are kept: k is the largest value with |k·ω_i| ≤ max_speed and
  /// |k·ω_i − previous_i| ≤ max_acceleration·dt for both wheels. When no such k exists (the
  /// previous command had another curvature and is too far away to reach within one step), the
  /// change is scaled instead, ω = previous + c·(k_speed·wanted − previous), which keeps both
  /// bounds and turns towards the wanted curvature as fast as allowed.
  [[nodiscard]] WheelSpeeds<S> apply(const WheelSpeeds<S>& wanted, const WheelSpeeds<S>& previous,
                                     S dt) const {
    const S top = wanted.cwiseAbs().maxCoeff();
    const S k_speed = top > max_speed ? max_speed / top : S(1);
    const S step = max_acceleration * dt;
    if (!(step < std::numeric_limits<S>::infinity())) return k_speed * wanted;

    // Intersect, for each wheel, the interval of k with |k·w − p| ≤ step.
    S lo = S(0), hi = k_speed;
    for (int i = 0; i < 2; ++i) {
      const S w = wanted(i), p = previous(i);
      if (w == S(0)) {
        if (std::abs(p) > step) hi = S(-1);  // this wheel cannot reach 0 in one step
        continue;
      }
      S a = (p - step) / w, b = (p + step) / w;
      if (a > b) std::swap(a, b);
      lo = std::max(lo, a);
      hi = std::min(hi, b);
    }
    if (lo <= hi) return hi * wanted;

    const WheelSpeeds<S> target = k_speed * wanted;
    const WheelSpeeds<S> change = target - previous;
    const S largest = change.cwiseAbs().maxCoeff();
    return previous + (largest > step ? step / largest : S(1)) * change;
  }
};

using WheelLimitsf = WheelLimits<float>;
using WheelLimitsd = WheelLimits<double>;

}  // namespace ibvs
