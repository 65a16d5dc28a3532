// Why a control step gave the command it gave. Anything but `ok` comes with zero wheel speeds.
#pragma once

#include <cstdint>

namespace ibvs {

enum class Status : std::uint8_t {
  ok,                     ///< a command was computed
  invalid_configuration,  ///< the law was built from unusable parameters (see configuration_problem())
  non_finite_input,       ///< a feature or depth is NaN or infinite
  non_positive_depth,     ///< a depth Z ≤ 0: the point is not in front of the camera
  feature_out_of_range,   ///< a normalized coordinate beyond the configured field of view
  coincident_points,      ///< two points closer than the configured separation
  collinear_points,       ///< the points lie (nearly) on one line: their image says too little
  rank_deficient,         ///< σ_min/σ_max of the task Jacobian under the threshold
  numerical_failure,      ///< the command came out non-finite (overflow)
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
  }
  return "unknown";
}

}  // namespace ibvs
