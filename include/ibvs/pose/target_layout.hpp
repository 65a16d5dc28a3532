// Where the target's dots are, in metres: the layout the pose estimator fits the image to.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "ibvs/status.hpp"
#include "ibvs/types.hpp"

namespace ibvs::pose {

/// N dots in a floor frame F_w (z up, the floor at z = 0) [m]. Column i is dot i, in the order of
/// the features s = (x_1, y_1, ..., x_N, y_N). The robot's pose is estimated in this frame.
template <class S, int N> struct TargetLayout {
  Eigen::Matrix<S, 3, N> points;

  /// Dots on a wall that faces the robot along +x, the wall being the plane x = wall_x: dot i at
  /// `right_up(0, i)` to the right (as the robot sees it, so y = −right) and `right_up(1, i)` above
  /// the floor.
  static TargetLayout on_wall(const Eigen::Matrix<S, 2, N>& right_up, S wall_x = S(0)) {
    TargetLayout l;
    l.points.row(0).setConstant(wall_x);
    l.points.row(1) = -right_up.row(0);
    l.points.row(2) = right_up.row(1);
    return l;
  }

  /// The dots' centre (their mean).
  Vec3<S> centre() const { return points.rowwise().mean(); }

  /// The principal axes of the dots' scatter about their centre: eigenvalues (ascending) and
  /// unit eigenvectors (columns). The first axis is the plane's normal, for dots on a plane.
  Eigen::SelfAdjointEigenSolver<Mat3<S>> principal_axes() const {
    const Eigen::Matrix<S, 3, N> centred = points.colwise() - centre();
    return Eigen::SelfAdjointEigenSolver<Mat3<S>>(centred * centred.transpose());
  }

  /// ok, or invalid_layout: a coordinate not finite, fewer than three dots, or the dots (nearly)
  /// on one line, i.e. the second principal spread under 1e-3 of the first.
  Status check() const {
    if constexpr (N < 3) {
      return Status::invalid_layout;
    } else {
      if (!points.allFinite()) return Status::invalid_layout;
      const Vec3<S> lambda = principal_axes().eigenvalues();  // ascending
      if (!(lambda(2) > S(0)) || !(lambda(1) >= S(1e-6) * lambda(2))) return Status::invalid_layout;
      return Status::ok;
    }
  }

  template <class T> TargetLayout<T, N> cast() const { return {points.template cast<T>()}; }
};

}  // namespace ibvs::pose
