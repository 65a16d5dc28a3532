// The Lyapunov function of eq 38, V = eᵀe, its rate (eq 39), and what they say about the run.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace ibvs {

enum class Convergence : std::uint8_t {
  converging,  ///< V is decreasing
  converged,   ///< ‖e‖ is under the tolerance
  stalled,     ///< ‖e‖ above the tolerance but V no longer decreasing: a local minimum of V
  diverging,   ///< V grew over the last window
};

constexpr const char* to_string(Convergence c) {
  switch (c) {
    case Convergence::converging: return "converging";
    case Convergence::converged: return "converged";
    case Convergence::stalled: return "stalled";
    case Convergence::diverging: return "diverging";
  }
  return "unknown";
}

template <class S> struct MonitorOptions {
  S tolerance = S(1e-3);  ///< ‖e‖ below this is converged (normalized units: ~0.5 px at f=500)
  int window = 30;        ///< steps over which V is compared (1 s at 30 Hz)
  S stall_ratio = S(0.98);    ///< V(end)/V(start) above this over a window: no longer decreasing
  S diverge_ratio = S(1.05);  ///< V(end)/V(start) above this over a window: diverging
};

/// Watches V = eᵀe step by step. The status is judged over whole windows so that noise and the
/// slow start of a limited command do not flip it every step; V̇ is the last one-step difference.
template <class S> class LyapunovMonitor {
 public:
  explicit LyapunovMonitor(const MonitorOptions<S>& options = {}) : options_(options) {}

  /// Feed the error norm² of this step (V of eq 38) and the time since the last one.
  Convergence update(S V, S dt) {
    rate_ = has_last_ && dt > S(0) ? (V - last_) / dt : S(0);
    last_ = V;
    has_last_ = true;
    if (!std::isfinite(V)) return status_ = Convergence::diverging;
    if (V < options_.tolerance * options_.tolerance) {
      restart_window(V);
      return status_ = Convergence::converged;
    }
    if (status_ == Convergence::converged) status_ = Convergence::converging;  // left the ball
    if (steps_ == 0) {
      restart_window(V);
    } else if (steps_ >= options_.window) {
      const S ratio = window_start_ > S(0) ? V / window_start_ : S(1);
      status_ = ratio > options_.diverge_ratio ? Convergence::diverging
                : ratio > options_.stall_ratio ? Convergence::stalled
                                               : Convergence::converging;
      restart_window(V);
    }
    ++steps_;
    return status_;
  }

  Convergence status() const { return status_; }
  S value() const { return last_; }  ///< V of the last step
  S rate() const { return rate_; }   ///< V̇ ≈ ΔV/Δt of the last step (eq 39)
  void reset() { *this = LyapunovMonitor(options_); }

 private:
  void restart_window(S V) {
    window_start_ = V;
    steps_ = 0;
  }

  MonitorOptions<S> options_;
  Convergence status_ = Convergence::converging;
  S last_ = S(0);
  S rate_ = S(0);
  S window_start_ = S(0);
  int steps_ = 0;
  bool has_last_ = false;
};

using LyapunovMonitorf = LyapunovMonitor<float>;
using LyapunovMonitord = LyapunovMonitor<double>;

}  // namespace ibvs
