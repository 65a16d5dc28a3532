// Checks that a feature vector and its depths can be servoed on, before any matrix is built.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "ibvs/status.hpp"
#include "ibvs/types.hpp"

namespace ibvs {

template <class S> struct FeatureCheckOptions {
  S max_coordinate = S(10);            ///< |x|, |y| above this is no camera's image (±84° view)
  S min_separation = S(1e-4);          ///< two points closer than this (normalized) are one point
  S collinearity_tolerance = S(1e-3);  ///< minor/major spread of the points under this is a line

  template <class T> FeatureCheckOptions<T> cast() const {
    return {T(max_coordinate), T(min_separation), T(collinearity_tolerance)};
  }
};

/// N points as two coordinate arrays, x_i = xs[i], y_i = ys[i].
template <class S, int N> struct PointCoordinates {
  std::array<S, N> xs;
  std::array<S, N> ys;
};

/// Any i < j with (x_i − x_j)² + (y_i − y_j)² < min_separation², over all N(N−1)/2 pairs. No
/// early exit: a branch-free loop that the compiler unrolls for small N.
template <class S, int N>
bool any_pair_closer(const PointCoordinates<S, N>& p, S min_separation) noexcept {
  const S min_d2 = min_separation * min_separation;
  bool closer = false;
  for (int i = 0; i < N; ++i) {
    for (int j = i + 1; j < N; ++j) {
      const S dx = p.xs[i] - p.xs[j];
      const S dy = p.ys[i] - p.ys[j];
      closer |= dx * dx + dy * dy < min_d2;
    }
  }
  return closer;
}

/// Finite depths in front of the camera.
template <class S, int N> Status check_depths(const Depths<S, N>& Z) {
  if (!Z.allFinite()) return Status::non_finite_input;
  if (!(Z.minCoeff() > S(0))) return Status::non_positive_depth;
  return Status::ok;
}

/// Whether the points' scatter is (nearly) a line: sqrt(λ_min/λ_max) < tolerance, the
/// eigenvalues m ± r of the symmetric 2×2 scatter [a b; b c] (m = (a+c)/2, r² = h² + b²,
/// h = (a−c)/2). For tolerance t > 0 this is λ_min < t²·λ_max, i.e. m(1 − t²) < r(1 + t²), which
/// is compared squared when its left side is ≥ 0 (r ≥ 0) so no square root is taken; scatters
/// so large or small that the squares could overflow or underflow use the square roots, and r
/// there is hypot(h, b): h² and b² of a tiny scatter are subnormal and lose the digits that
/// decide m − r. All points equal (λ_max = 0) or a NaN tolerance is collinear; t ≤ 0 never is
/// otherwise. The coordinates are taken relative to the first point before the mean is
/// subtracted, so that equal points give an exactly zero scatter rather than the rounding error
/// of their mean.
template <class S, int N>
bool points_are_collinear(const PointCoordinates<S, N>& p, S tolerance) noexcept {
  using Coordinates = Eigen::Array<S, N, 1>;
  const Eigen::Map<const Coordinates> x(p.xs.data()), y(p.ys.data());
  const Coordinates x0 = x - p.xs[0], y0 = y - p.ys[0];
  const Coordinates dx = x0 - x0.mean();
  const Coordinates dy = y0 - y0.mean();
  const S a = dx.square().sum();
  const S b = (dx * dy).sum();
  const S c = dy.square().sum();
  const S m = (a + c) / S(2);
  const S h = (a - c) / S(2);
  // Squares of m, h, b (|h|, |b| ≤ m) times (1 + t²)² ≤ 4 stay normal and finite in this range.
  const S smallest = std::sqrt(std::numeric_limits<S>::min()) * S(4);
  const S largest = std::sqrt(std::numeric_limits<S>::max()) / S(4);
  if (tolerance > S(0) && tolerance <= S(1) && m >= smallest && m <= largest) {
    const S q = tolerance * tolerance;
    const S left = m * (S(1) - q);
    const S right = S(1) + q;
    return !(left * left >= (h * h + b * b) * (right * right));  // left ≥ 0 as q ≤ 1
  }
  const S r = std::hypot(h, b);
  return !(std::sqrt(std::max(m - r, S(0)) / (m + r)) >= tolerance);
}

/// Finite, in range, pairwise distinct, and (for three points or more) not on one line. The line
/// test compares the principal axes of the points' scatter: sqrt(λ_min/λ_max) of its 2×2 matrix
/// against collinearity_tolerance, evaluated without a square root where that is exact enough
/// (see points_are_collinear).
template <class S, int N>
Status check_features(const Features<S, N>& s, const FeatureCheckOptions<S>& options = {}) {
  // s − s is 0 for finite s and NaN for ±∞ or NaN: its sum is the finiteness test, vectorized
  // (allFinite() is not).
  if (!((s - s).sum() == S(0))) return Status::non_finite_input;
  if (!(s.cwiseAbs().maxCoeff() <= options.max_coordinate)) return Status::feature_out_of_range;
  PointCoordinates<S, N> p;
  for (int i = 0; i < N; ++i) {
    p.xs[i] = s[2 * i];
    p.ys[i] = s[2 * i + 1];
  }
  if (any_pair_closer<S, N>(p, options.min_separation)) return Status::coincident_points;
  if constexpr (N >= 3) {
    if (points_are_collinear<S, N>(p, options.collinearity_tolerance)) {
      return Status::collinear_points;
    }
  }
  return Status::ok;
}

}  // namespace ibvs
