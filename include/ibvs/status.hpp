// Why a control step gave the command it gave. Anything but `ok` comes with zero wheel speeds.
// A law built from unusable parameters returns its configuration problem at every step.
#pragma once

#include <cstdint>

#include "ibvs/nodiscard.hpp"

namespace ibvs {

enum class IBVS_NODISCARD_ENUM Status : std::uint8_t {
  ok,                      ///< a command was computed
  invalid_configuration,   ///< unusable parameters no status below names (a simulation's own)
  non_finite_input,        ///< a feature or depth is NaN or infinite
  non_positive_depth,      ///< a depth Z ≤ 0: the point is not in front of the camera
  feature_out_of_range,    ///< a normalized coordinate beyond the configured field of view
  coincident_points,       ///< two points closer than the configured separation
  collinear_points,        ///< the points lie (nearly) on one line: their image says too little
  rank_deficient,          ///< σ_min/σ_max of the task Jacobian under the threshold
  numerical_failure,       ///< the command came out non-finite (overflow)
  invalid_robot,           ///< wheel radius or separation not finite and > 0
  invalid_camera_mount,    ///< the mount not finite, or its rotation not orthonormal
  invalid_gain,            ///< λ0, λ∞ or λ'0 of the gain not finite and ≥ 0
  invalid_wheel_limits,    ///< a wheel speed or acceleration limit not > 0
  invalid_period,          ///< the control period not finite and > 0
  invalid_smooth_start,    ///< the smooth start's μ not finite and ≥ 0
  invalid_rank_threshold,  ///< the pseudo-inverses' relative threshold not ≥ 0
  invalid_layout,          ///< the target's dot layout not finite, or its dots (nearly) collinear
  layout_mismatch,         ///< the dots seen do not fit the layout (reprojection error too large)
  no_convergence,          ///< the pose estimate did not converge
  no_planar_solution,      ///< no homography decomposition is a planar motion of the robot
  invalid_filter_options,  ///< a pose filter's noise or gate not finite and > 0
  ambiguous_pose,          ///< the dots fit a view and its flipped twin about equally well
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::invalid_configuration: return "invalid_configuration";
    case Status::non_finite_input: return "non_finite_input";
    case Status::non_positive_depth: return "non_positive_depth";
    case Status::feature_out_of_range: return "feature_out_of_range";
    case Status::coincident_points: return "coincident_points";
    case Status::collinear_points: return "collinear_points";
    case Status::rank_deficient: return "rank_deficient";
    case Status::numerical_failure: return "numerical_failure";
    case Status::invalid_robot: return "invalid_robot";
    case Status::invalid_camera_mount: return "invalid_camera_mount";
    case Status::invalid_gain: return "invalid_gain";
    case Status::invalid_wheel_limits: return "invalid_wheel_limits";
    case Status::invalid_period: return "invalid_period";
    case Status::invalid_smooth_start: return "invalid_smooth_start";
    case Status::invalid_rank_threshold: return "invalid_rank_threshold";
    case Status::invalid_layout: return "invalid_layout";
    case Status::layout_mismatch: return "layout_mismatch";
    case Status::no_convergence: return "no_convergence";
    case Status::no_planar_solution: return "no_planar_solution";
    case Status::invalid_filter_options: return "invalid_filter_options";
    case Status::ambiguous_pose: return "ambiguous_pose";
  }
  return "unknown";
}

}  // namespace ibvs
