// Interaction matrices of image points (eq 19, 27 and §II-B).
#pragma once

#include "ibvs/types.hpp"

namespace ibvs {

namespace detail {
/// Writes L of eq 27 for the point (x, y, Z) into rows u and u + 1 of `l` (6 columns), in place:
/// both functions below write through this one formula.
template <class S, class M> void write_point_interaction(S x, S y, S Z, M& l, int u) {
  const S iz = S(1) / Z;
  const int v = u + 1;
  l.row(u) << -iz, S(0), x * iz, x * y, -(S(1) + x * x), y;
  l.row(v) << S(0), -iz, y * iz, S(1) + y * y, -x * y, -x;
}
}  // namespace detail

/// L of eq 27 for one point at normalized (x, y) and depth Z: ṡ = L·(v_c, ω_c), with the camera
/// twist expressed in the camera frame. Same convention as ViSP's vpFeaturePoint::interaction.
template <class S> Eigen::Matrix<S, 2, 6> point_interaction(S x, S y, S Z) {
  Eigen::Matrix<S, 2, 6> l;
  detail::write_point_interaction(x, y, Z, l, 0);
  return l;
}

/// The N point matrices of eq 27 stacked in the order of s = (x_1, y_1, ..., x_N, y_N).
template <class S, int N>
Eigen::Matrix<S, 2 * N, 6> stacked_interaction(const Eigen::Matrix<S, 2 * N, 1>& s,
                                               const Eigen::Matrix<S, N, 1>& Z) {
  Eigen::Matrix<S, 2 * N, 6> l;
  for (int i = 0; i < N; ++i)
    detail::write_point_interaction(s(2 * i), s(2 * i + 1), Z(i), l, 2 * i);
  return l;
}

}  // namespace ibvs
