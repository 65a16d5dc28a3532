// Depths Z the robot can estimate on its own for the current and mean interaction models.
#pragma once

#include <cmath>
#include <cstdint>

#include "ibvs/types.hpp"

namespace ibvs::sim {

/// Which depths the law is given with the current features (the desired model ignores them).
enum class DepthSource : std::uint8_t {
  apparent_size,  ///< Z = Z̄*·spread(s*)/spread(s): from the target's apparent size (default)
  true_depth,     ///< the simulator's true depths: an oracle no robot has, for comparison
  desired,        ///< Z*, the depths at the goal, at every step
};

constexpr const char* to_string(DepthSource d) {
  switch (d) {
    case DepthSource::apparent_size: return "apparent-size";
    case DepthSource::true_depth: return "true";
    case DepthSource::desired: return "desired";
  }
  return "unknown";
}

/// RMS distance of the N image points from their centroid (normalized units).
template <class S, int N> S feature_spread(const Features<S, N>& s) {
  Vec2<S> mean = Vec2<S>::Zero();
  for (int i = 0; i < N; ++i) mean += s.template segment<2>(2 * i);
  mean /= S(N);
  S sum = S(0);
  for (int i = 0; i < N; ++i) sum += (s.template segment<2>(2 * i) - mean).squaredNorm();
  return std::sqrt(sum / S(N));
}

/// One depth for all points from the image size: a planar target seen head-on at depth Z has an
/// image whose size scales as 1/Z, so Z ≈ mean(Z*)·spread(s*)/spread(s). Exact for a
/// fronto-parallel target; for a slanted view it is the depth of the target's centre to first
/// order. Returns a non-positive depth (which the law rejects) when the spread is zero.
template <class S, int N> Depths<S, N> apparent_size_depths(const Features<S, N>& s,
                                                            const Features<S, N>& s_star,
                                                            const Depths<S, N>& Z_star) {
  const S spread = feature_spread<S, N>(s);
  const S z = spread > S(0) ? Z_star.mean() * feature_spread<S, N>(s_star) / spread : S(0);
  return Depths<S, N>::Constant(z);
}

}  // namespace ibvs::sim
