// Angles reduced to one turn.
#pragma once

#include <cmath>
#include <numbers>

namespace ibvs {

/// a wrapped to [−π, π).
template <class S> S wrap_angle(S a) {
  const S two_pi = S(2) * std::numbers::pi_v<S>;
  a = std::fmod(a + std::numbers::pi_v<S>, two_pi);
  if (a < S(0)) a += two_pi;
  return a - std::numbers::pi_v<S>;
}

}  // namespace ibvs
