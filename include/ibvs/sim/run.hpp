// A whole simulated run and what it comes to: the log and its summary.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "ibvs/angle.hpp"
#include "ibvs/sim/simulation.hpp"

namespace ibvs::sim {

/// The pose error expressed in the goal's frame: along (forward), lateral (left) and heading.
template <class S> struct PoseError {
  S along = S(0), lateral = S(0), heading = S(0);
  S distance() const { return std::hypot(along, lateral); }
};

template <class S> PoseError<S> pose_error(const Pose2<S>& pose, const Pose2<S>& goal) {
  const Pose2<S> p = relative_pose<S>(goal, pose);
  return {p.x, p.y, wrap_angle<S>(p.theta)};
}

template <class S> struct RunSummary {
  bool configured = true;  ///< the simulation could be set up (see the log's first status)
  Convergence final_monitor = Convergence::converging;
  bool converged = false;                             ///< the monitor's last word was `converged`
  bool target_lost = false;                           ///< some image missed a point
  S time_lost = std::numeric_limits<S>::quiet_NaN();  ///< first such image [s]
  S initial_error = std::numeric_limits<S>::quiet_NaN();  ///< ‖e‖ of the first image
  S final_error = std::numeric_limits<S>::quiet_NaN();  ///< ‖e‖ of the last image with features
  S min_error = std::numeric_limits<S>::quiet_NaN();
  S time_to_1_percent = std::numeric_limits<S>::quiet_NaN();  ///< first t with ‖e‖ ≤ 0.01·‖e(0)‖
  PoseError<S> final_pose_error{};                            ///< at the end of the run
  S max_wheel_speed = S(0);                                   ///< max |ω| the motors reached
  long limited_steps = 0;                                     ///< steps the law's limits acted
  S min_border = std::numeric_limits<S>::infinity();  ///< nearest any dot came to the border [px]
  park::ParkOutcome final_park_outcome = park::ParkOutcome::pose_unreliable;  ///< (park only)
  S time_parked = std::numeric_limits<S>::quiet_NaN();  ///< start of the final parked stretch [s]
  int passes = 0;                                       ///< reverse passes used (park only)
};

/// What the parking issue counts as reaching the goal, judged on the TRUE pose: the final
/// position within `position` [m] and heading within `heading` [rad], every dot at least
/// `border` pixels inside the image on every frame, and the wheels within `max_wheel_speed`.
template <class S> struct GoalCriteria {
  S position = S(0.01);
  S heading = S(0.017453292519943295);  // 1°
  S border = S(10);
  S max_wheel_speed = std::numeric_limits<S>::infinity();
};

template <class S> bool reached_goal(const RunSummary<S>& s, const GoalCriteria<S>& c = {}) {
  return s.configured && s.final_pose_error.distance() < c.position &&
         std::abs(s.final_pose_error.heading) < c.heading && s.min_border >= c.border &&
         s.max_wheel_speed <= c.max_wheel_speed;
}

template <class S, int N> struct [[nodiscard]] RunResult {
  std::vector<StepRecord<S, N>> log;
  RunSummary<S> summary;
  Pose2<S> final_pose{};
  Features<S, N> desired_features;
  Features<S, N> desired_pixels;
};

template <class S, int N> RunSummary<S> summarize(const std::vector<StepRecord<S, N>>& log,
                                                  const Pose2<S>& final_pose,
                                                  const Pose2<S>& goal) {
  RunSummary<S> sum;
  for (const auto& r : log) {
    if (r.outcome == StepOutcome::target_lost && !sum.target_lost) {
      sum.target_lost = true;
      sum.time_lost = r.t;
    }
    if (std::isfinite(r.error_norm)) {
      if (!std::isfinite(sum.initial_error)) sum.initial_error = r.error_norm;
      sum.final_error = r.error_norm;
      if (!(sum.min_error <= r.error_norm)) sum.min_error = r.error_norm;
      if (!std::isfinite(sum.time_to_1_percent) && r.error_norm <= S(0.01) * sum.initial_error)
        sum.time_to_1_percent = r.t;
    }
    sum.max_wheel_speed = std::max(sum.max_wheel_speed, r.wheels.cwiseAbs().maxCoeff());
    if (r.limited) ++sum.limited_steps;
    sum.min_border = std::min(sum.min_border, r.border);
    const bool parked = r.park_outcome == park::ParkOutcome::parked;
    if (parked && !std::isfinite(sum.time_parked)) sum.time_parked = r.t;
    if (!parked) sum.time_parked = std::numeric_limits<S>::quiet_NaN();
  }
  if (!log.empty()) {
    sum.final_park_outcome = log.back().park_outcome;
    sum.passes = log.back().passes;
  }
  if (!log.empty()) sum.final_monitor = log.back().monitor;
  sum.converged = sum.final_monitor == Convergence::converged && !log.empty() &&
                  log.back().outcome == StepOutcome::commanded;
  sum.final_pose_error = pose_error<S>(final_pose, goal);
  return sum;
}

/// Runs `config` to its end. The only allocation is the log, reserved once before the loop.
template <class S, int N> RunResult<S, N> run(const SimulationConfig<S, N>& config) {
  Simulation<S, N> sim(config);
  RunResult<S, N> out;
  out.log.reserve(static_cast<std::size_t>(sim.total_steps()));
  while (!sim.finished()) out.log.push_back(sim.step());
  out.final_pose = sim.pose();
  out.desired_features = sim.desired_features();
  out.desired_pixels = sim.desired_pixels();
  out.summary = summarize<S, N>(out.log, out.final_pose, config.goal);
  if (sim.configuration_problem() != Status::ok) out.summary.configured = false;
  return out;
}

}  // namespace ibvs::sim
