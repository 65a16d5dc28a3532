// Fixed-size Eigen aliases used across the library. Every matrix on the control path is one of
// these; sizes are compile-time so nothing on that path touches the heap.
#pragma once

#include <Eigen/Core>

namespace ibvs {

template <class S> using Vec2 = Eigen::Matrix<S, 2, 1>;
template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Mat2 = Eigen::Matrix<S, 2, 2>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat6 = Eigen::Matrix<S, 6, 6>;

/// A twist (v, ω): linear velocity then angular velocity, both in the same frame.
template <class S> using Twist = Eigen::Matrix<S, 6, 1>;

/// (ω_r, ω_l): right wheel first, then left, in rad/s (the paper's order, eq 9).
template <class S> using WheelSpeeds = Eigen::Matrix<S, 2, 1>;

/// s = (x_1, y_1, ..., x_N, y_N): normalized image coordinates of N points (eq 20-21).
template <class S, int N> using Features = Eigen::Matrix<S, 2 * N, 1>;

/// Z_1 ... Z_N: depth of each point along the camera's optical axis [m].
template <class S, int N> using Depths = Eigen::Matrix<S, N, 1>;

/// Stacked interaction matrix of N points (§II-B), 2N×6.
template <class S, int N> using Interaction = Eigen::Matrix<S, 2 * N, 6>;

/// A 6×2 map from wheel speeds to a twist (eq 16-17).
template <class S> using RobotJacobian = Eigen::Matrix<S, 6, 2>;

/// A 2×2N map from a feature error to wheel speeds: the precomputed law of desired mode.
template <class S, int N> using ControlGain = Eigen::Matrix<S, 2, 2 * N>;

}  // namespace ibvs
