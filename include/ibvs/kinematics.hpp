// Differential-drive kinematics (paper §II-A): wheel speeds ↔ (v, ω), the matrices T, H, J, and
// exact odometry along the arc.
#pragma once

#include <cmath>

#include "ibvs/types.hpp"

namespace ibvs {

/// A differential-drive robot: two driven wheels on one axle. Aggregate: DiffDrive<double>{r, L}.
template <class S> struct DiffDrive {
  S wheel_radius;      ///< r_w [m]
  S wheel_separation;  ///< L, distance between the wheel centres [m]

  /// T of eq 9-10: (ω_r, ω_l) → u = (v_d, ω_d).
  Mat2<S> T() const {
    const S a = wheel_radius / S(2);
    const S b = wheel_radius / wheel_separation;
    Mat2<S> t;
    t << a, a, b, -b;
    return t;
  }

  /// T⁻¹: u = (v_d, ω_d) → (ω_r, ω_l). Closed form of the inverse of eq 9.
  Mat2<S> T_inverse() const {
    const S a = S(1) / wheel_radius;
    const S b = wheel_separation / (S(2) * wheel_radius);
    Mat2<S> t;
    t << a, b, a, -b;
    return t;
  }

  /// H(θ) of eq 14-15: u = (v_d, ω_d) → world-frame pose rate (ẋ, ẏ, 0, 0, 0, θ̇).
  /// It belongs to odometry; the control law wants the body frame, H(0) (see docs/math.md).
  static Eigen::Matrix<S, 6, 2> H(S theta) {
    Eigen::Matrix<S, 6, 2> h = Eigen::Matrix<S, 6, 2>::Zero();
    h(0, 0) = std::cos(theta);
    h(1, 0) = std::sin(theta);
    h(5, 1) = S(1);
    return h;
  }

  /// J(θ) = H(θ) T of eq 16-17: wheel speeds → world-frame pose rate.
  RobotJacobian<S> J(S theta) const { return H(theta) * T(); }

  /// H(0) T: wheel speeds → the robot's twist (v, 0, 0, 0, 0, ω) in its own frame. This is the
  /// Jacobian the IBVS law needs, because the camera is fixed to the body.
  RobotJacobian<S> body_jacobian() const { return J(S(0)); }

  /// (ω_r, ω_l) → (v, ω), eq 5 and 8.
  Vec2<S> unicycle_from_wheels(const WheelSpeeds<S>& wheels) const { return T() * wheels; }

  /// (v, ω) → (ω_r, ω_l), the inverse of eq 9.
  WheelSpeeds<S> wheels_from_unicycle(S v, S omega) const {
    return T_inverse() * Vec2<S>(v, omega);
  }

  /// Wheel radius and separation finite and > 0.
  bool valid() const {
    return std::isfinite(wheel_radius) && std::isfinite(wheel_separation) && wheel_radius > S(0) &&
           wheel_separation > S(0);
  }

  template <class T> DiffDrive<T> cast() const { return {T(wheel_radius), T(wheel_separation)}; }
};

using DiffDrivef = DiffDrive<float>;
using DiffDrived = DiffDrive<double>;

/// Planar pose of the robot frame in the world frame: ξ_d = (x_d, y_d, θ_d) of §II-A.
template <class S> struct Pose2 {
  S x{0};
  S y{0};
  S theta{0};
};

using Pose2f = Pose2<float>;
using Pose2d = Pose2<double>;

/// `pose` expressed in the frame of `reference` (both given in one frame): reference⁻¹ ∘ pose.
/// The heading is not wrapped.
template <class S> Pose2<S> relative_pose(const Pose2<S>& reference, const Pose2<S>& pose) {
  const S c = std::cos(reference.theta), s = std::sin(reference.theta);
  const S dx = pose.x - reference.x, dy = pose.y - reference.y;
  return {c * dx + s * dy, -s * dx + c * dy, pose.theta - reference.theta};
}

/// sin(h)/h, with its Taylor series where the quotient would lose precision.
template <class S> S sinc(S h) {
  const S h2 = h * h;
  // The series' next term, h⁴/120, is below ε once h² < sqrt(120 ε).
  if (h2 < std::sqrt(S(120) * Eigen::NumTraits<S>::epsilon())) return S(1) - h2 / S(6);
  return std::sin(h) / h;
}

/// Integrates eq 11-13 over dt with (v, ω) held constant: the exact circular arc.
/// Written with the half-angle form, Δx = v·dt·sinc(ω·dt/2)·cos(θ + ω·dt/2), so the case of tiny
/// turns falls back smoothly to the second-order (midpoint) step instead of dividing by ω.
template <class S> Pose2<S> odometry_step(const Pose2<S>& pose, S v, S omega, S dt) {
  const S half = omega * dt / S(2);
  const S chord = v * dt * sinc(half);
  const S heading = pose.theta + half;
  return {pose.x + chord * std::cos(heading), pose.y + chord * std::sin(heading),
          pose.theta + S(2) * half};
}

}  // namespace ibvs
