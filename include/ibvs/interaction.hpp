// Interaction matrices of image points (eq 19, 27 and §II-B).
#pragma once

#include "ibvs/types.hpp"

namespace ibvs {

/// L of eq 27 for one point at normalized (x, y) and depth Z: ṡ = L·(v_c, ω_c), with the camera
/// twist expressed in the camera frame. Same convention as ViSP's vpFeaturePoint::interaction.
template <class S> Eigen::Matrix<S, 2, 6> point_interaction(S x, S y, S Z) {
  const S iz = S(1) / Z;
  Eigen::Matrix<S, 2, 6> l;
  l << -iz, S(0), x * iz, x * y, -(S(1) + x * x), y,  //
      S(0), -iz, y * iz, S(1) + y * y, -x * y, -x;
  return l;
}

/// The N point matrices of eq 27 stacked in the order of s = (x_1, y_1, ..., x_N, y_N).
template <class S, int N>
Eigen::Matrix<S, 2 * N, 6> stacked_interaction(const Eigen::Matrix<S, 2 * N, 1>& s,
                                               const Eigen::Matrix<S, N, 1>& Z) {
  Eigen::Matrix<S, 2 * N, 6> l;
  for (int i = 0; i < N; ++i)
    l.template middleRows<2>(2 * i) = point_interaction<S>(s(2 * i), s(2 * i + 1), Z(i));
  return l;
}

}  // namespace ibvs
