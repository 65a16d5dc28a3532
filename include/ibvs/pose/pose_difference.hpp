// How far one planar pose is from another: the difference with the heading wrapped, and its
// Mahalanobis² under a covariance (the filter's innovation, the flip and drive tests of parking).
#pragma once

#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ibvs/angle.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/types.hpp"

namespace ibvs::pose {

/// a − b as (Δx, Δy, Δθ), Δθ wrapped to (−π, π].
template <class S> Vec3<S> pose_difference(const Pose2<S>& a, const Pose2<S>& b) {
  return {a.x - b.x, a.y - b.y, wrap_angle<S>(a.theta - b.theta)};
}

/// dᵀ·Σ⁻¹·d with d = pose_difference(a, b); +∞ when Σ or d is not finite, Σ cannot be
/// factored, or the result is negative (Σ indefinite).
template <class S>
S mahalanobis_squared(const Pose2<S>& a, const Pose2<S>& b, const Mat3<S>& covariance) {
  constexpr S infinity = std::numeric_limits<S>::infinity();
  const Vec3<S> d = pose_difference(a, b);
  if (!covariance.allFinite() || !d.allFinite()) return infinity;
  const Eigen::LDLT<Mat3<S>> ldlt(covariance);
  if (ldlt.info() != Eigen::Success) return infinity;
  const S m = d.dot(ldlt.solve(d));
  return m >= S(0) && m < infinity ? m : infinity;
}

}  // namespace ibvs::pose
