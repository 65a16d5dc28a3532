// The gain λ of the law ė = −λe (eq 30): constant, or adaptive as ViSP's vpAdaptiveGain.
#pragma once

#include <cmath>

namespace ibvs {

/// λ(x) = (λ0 − λ∞)·exp(−λ'0·x / (λ0 − λ∞)) + λ∞, where x = ‖e‖∞, the largest feature error in
/// normalized coordinates (the norm vpAdaptiveGain applies to a vector). λ0 is the gain at x = 0
/// (near convergence), λ∞ the gain for large errors, λ'0 how fast λ leaves λ0 (dλ/dx = −λ'0 at
/// x = 0). With λ0 = λ∞ the gain is constant. A high λ0 and a low λ∞ keep the first commands small
/// and still finish fast.
template <class S> struct Gain {
  S at_zero = S(0.5);      ///< λ0
  S at_infinity = S(0.5);  ///< λ∞
  S slope_at_zero = S(0);  ///< λ'0

  static Gain constant(S lambda) { return {lambda, lambda, S(0)}; }
  static Gain adaptive(S at_zero, S at_infinity, S slope_at_zero) {
    return {at_zero, at_infinity, slope_at_zero};
  }

  bool is_constant() const { return at_zero == at_infinity; }

  template <class T> Gain<T> cast() const { return {T(at_zero), T(at_infinity), T(slope_at_zero)}; }

  /// λ(x) for x = ‖e‖∞ ≥ 0.
  S operator()(S x) const {
    const S span = at_zero - at_infinity;
    if (span == S(0)) return at_zero;
    return span * std::exp(-slope_at_zero * x / span) + at_infinity;
  }

  /// Finite, non-negative, and falling from λ0 to λ∞. With λ0 < λ∞ and λ'0 > 0 the formula
  /// would not rise to λ∞ but fall without bound, below zero.
  bool valid() const {
    return std::isfinite(at_zero) && std::isfinite(at_infinity) && std::isfinite(slope_at_zero) &&
           at_zero >= S(0) && at_infinity >= S(0) && slope_at_zero >= S(0) &&
           (at_zero >= at_infinity || slope_at_zero == S(0));
  }
};

using Gainf = Gain<float>;
using Gaind = Gain<double>;

}  // namespace ibvs
