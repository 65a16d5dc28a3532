// Putting N detected dots in the order of the desired features: sort both sets by angle about their
// centroid and take the cyclic shift that needs the smallest rotation. And the least-squares
// similarity (scale, rotation, translation) between two point sets, used to judge and predict a
// configuration. Image axes are u right, v down; both sets use the same axes, so the sense of
// the angles does not matter.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>

#include "ibvs/angle.hpp"
#include "ibvs/types.hpp"

namespace ibvs::vision {

/// z ≈ a·w + b in complex notation (w the reference, z the current points).
template <class S> struct Similarity {
  std::complex<S> a{S(1), S(0)};
  std::complex<S> b{S(0), S(0)};
  S rms_residual = S(0);  ///< RMS of |a·w + b − z| [pixel]
  S scale = S(0);         ///< RMS distance of the current points from their centroid [pixel]
  bool valid = false;     ///< false for fewer than two distinct reference points

  Vec2<S> apply(const Vec2<S>& w) const {
    const std::complex<S> z = a * std::complex<S>(w.x(), w.y()) + b;
    return {z.real(), z.imag()};
  }
};

/// Least-squares similarity from reference[i] to current[i] over the i with use[i].
template <class S, std::size_t N>
Similarity<S> fit_similarity(const std::array<Vec2<S>, N>& reference,
                             const std::array<Vec2<S>, N>& current,
                             const std::array<bool, N>& use) {
  Similarity<S> sim;
  std::complex<S> wm(0, 0), zm(0, 0);
  int n = 0;
  for (std::size_t i = 0; i < N; ++i)
    if (use[i]) {
      wm += std::complex<S>(reference[i].x(), reference[i].y());
      zm += std::complex<S>(current[i].x(), current[i].y());
      ++n;
    }
  if (n < 2) return sim;
  wm /= S(n);
  zm /= S(n);
  std::complex<S> num(0, 0);
  S den = 0, zz = 0;
  for (std::size_t i = 0; i < N; ++i)
    if (use[i]) {
      const std::complex<S> w = std::complex<S>(reference[i].x(), reference[i].y()) - wm;
      const std::complex<S> z = std::complex<S>(current[i].x(), current[i].y()) - zm;
      num += z * std::conj(w);
      den += std::norm(w);
      zz += std::norm(z);
    }
  if (!(den > S(1e-9))) return sim;
  sim.a = num / den;
  sim.b = zm - sim.a * wm;
  S res = 0;
  for (std::size_t i = 0; i < N; ++i)
    if (use[i]) {
      const Vec2<S> p = sim.apply(reference[i]);
      res += (p - current[i]).squaredNorm();
    }
  sim.rms_residual = std::sqrt(res / S(n));
  sim.scale = std::sqrt(zz / S(n));
  sim.valid = true;
  return sim;
}

/// order[j] = the index in `points` of the dot that plays desired feature j: both sets sorted by
/// angle about their centroids, then the cyclic shift with the smallest mean squared rotation
/// between paired angles. Assumes the image is rotated by less than half the angular spacing
/// of the dots from the desired configuration (45° for a square), and that no reflection
/// happens (a camera does not mirror).
template <class S, std::size_t N>
std::array<int, N> order_by_angle(const std::array<Vec2<S>, N>& points,
                                  const std::array<Vec2<S>, N>& desired) {
  const auto angles = [](const std::array<Vec2<S>, N>& p, std::array<S, N>& a,
                         std::array<int, N>& idx) {
    Vec2<S> c = Vec2<S>::Zero();
    for (const auto& q : p) c += q;
    c /= S(N);
    for (std::size_t i = 0; i < N; ++i) {
      a[i] = std::atan2(p[i].y() - c.y(), p[i].x() - c.x());
      idx[i] = int(i);
    }
    std::sort(idx.begin(), idx.end(),
              [&](int l, int r) { return a[std::size_t(l)] < a[std::size_t(r)]; });
  };
  std::array<S, N> ap{}, ad{};
  std::array<int, N> ip{}, id{};
  angles(points, ap, ip);
  angles(desired, ad, id);
  std::size_t best_shift = 0;
  S best_cost = S(1e30);
  for (std::size_t k = 0; k < N; ++k) {
    // A common rotation: the circular mean of the paired differences, then the spread about it.
    S sx = 0, sy = 0;
    for (std::size_t j = 0; j < N; ++j) {
      const S d = ap[std::size_t(ip[(j + k) % N])] - ad[std::size_t(id[j])];
      sx += std::cos(d);
      sy += std::sin(d);
    }
    const S rot = std::atan2(sy, sx);
    S cost = S(N) * rot * rot;
    for (std::size_t j = 0; j < N; ++j) {
      const S d = wrap_angle<S>(ap[std::size_t(ip[(j + k) % N])] - ad[std::size_t(id[j])] - rot);
      cost += d * d;
    }
    if (cost < best_cost) {
      best_cost = cost;
      best_shift = k;
    }
  }
  std::array<int, N> order{};
  for (std::size_t j = 0; j < N; ++j) order[std::size_t(id[j])] = ip[(j + best_shift) % N];
  return order;
}

}  // namespace ibvs::vision
