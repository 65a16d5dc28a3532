// The world the simulated camera looks at: N target points fixed in the world frame.
#pragma once

#include <Eigen/Core>

#include "ibvs/types.hpp"

namespace ibvs::sim {

/// N points in the world frame F_w (x, y on the floor, z up) [m]. Column i is point i; the
/// order is the order of the features s = (x_1, y_1, ..., x_N, y_N).
template <class S, int N> struct Target {
  Eigen::Matrix<S, 3, N> points;

  /// Four dots at the corners of a square of side `side` on the wall x = wall_x, centred at
  /// (wall_x, centre_y, height). A robot facing +x sees them in the order top-left, top-right,
  /// bottom-right, bottom-left, the order of the paper's s_1 ... s_8.
  static Target four_dot_square(S wall_x, S height, S side = S(0.2),
                                S centre_y = S(0)) requires(N == 4) {
    const S h = side / S(2);
    Target t;
    t.points << wall_x, wall_x, wall_x, wall_x,                  //
        centre_y + h, centre_y - h, centre_y - h, centre_y + h,  //
        height + h, height + h, height - h, height - h;
    return t;
  }

  Vec3<S> point(int i) const { return points.col(i); }

  template <class T> Target<T, N> cast() const { return {points.template cast<T>()}; }
};

template <int N> using Targetf = Target<float, N>;
template <int N> using Targetd = Target<double, N>;

}  // namespace ibvs::sim
