// The IBVS law of eq 30/31/36/37 as a free function, in its two inversions.
#pragma once

#include <algorithm>
#include <cstdint>

#include "ibvs/pseudo_inverse.hpp"
#include "ibvs/twist.hpp"
#include "ibvs/types.hpp"

namespace ibvs {

/// How the 2N×2 map from wheel speeds to feature motion, L·V·J, is inverted.
enum class Inversion : std::uint8_t {
  /// J⁺·V⁻¹·L⁺: the paper's eq 31/37, each factor inverted on its own. With 8 features and
  /// 2 wheels this is not the least-squares inverse of L·V·J; it stalls with a lateral offset
  /// left (docs/math.md, docs/results.md).
  factored,
  /// (L·V·J)⁺: the least-squares wheel speeds for ė = −λe, what ViSP's EYEINHAND_L_cVe_eJe
  /// computes.
  joint,
};

constexpr const char* to_string(Inversion i) {
  return i == Inversion::factored ? "factored" : "joint";
}

/// The 2×2N matrix M of ω = −λ·M·e, and how well conditioned the inverted factors were.
template <class S, int N> struct TaskInverse {
  ControlGain<S, N> matrix;
  S conditioning;  ///< smallest σ_min/σ_max among the inverted factors
  bool full_rank;  ///< every inverted factor has full column rank under the threshold
};

/// M = (L·V·J)⁺ (joint) or J⁺·V⁻¹·L⁺ (factored), with V⁻¹ in closed form. `relative_threshold`
/// as in pseudo_inverse(). Full rank means rank 2 of L·V·J (joint), or rank 6 of L and rank 2 of
/// J (factored).
template <class S, int N>
TaskInverse<S, N> task_inverse(const Interaction<S, N>& L, const Mat6<S>& cVe,
                               const RobotJacobian<S>& J, Inversion inversion,
                               S relative_threshold = S(1e-6)) {
  if (inversion == Inversion::joint) {
    const Eigen::Matrix<S, 2 * N, 2> task = L * cVe * J;
    const auto p = pseudo_inverse<S, 2 * N, 2>(task, relative_threshold);
    return {p.matrix, p.conditioning, p.rank == 2};
  }
  const auto pl = pseudo_inverse<S, 2 * N, 6>(L, relative_threshold);
  const auto pj = pseudo_inverse<S, 6, 2>(J, relative_threshold);
  const ControlGain<S, N> m = pj.matrix * inverse_velocity_twist<S>(cVe) * pl.matrix;
  return {m, std::min(pl.conditioning, pj.conditioning), pl.rank == 6 && pj.rank == 2};
}

/// ω = (ω_r, ω_l) = −λ·Ĵ⁺·V⁻¹·L̂⁺·e (factored, eq 37) or −λ·(L̂·V·Ĵ)⁺·e (joint).
/// L: interaction matrix (eq 27 stacked), cVe = V_d^c (eq 32, robot twist → camera twist),
/// J: body-frame robot Jacobian H(0)·T, e = s − s* (eq 18). Rank-deficient factors are inverted
/// with their small singular values dropped, so the result is always finite for finite input;
/// use task_inverse() or IbvsLaw to be told about it.
template <class S, int N> Eigen::Matrix<S, 2, 1> wheel_speeds(const Eigen::Matrix<S, 2 * N, 6>& L,
                                                              const Eigen::Matrix<S, 6, 6>& cVe,
                                                              const Eigen::Matrix<S, 6, 2>& J,
                                                              const Eigen::Matrix<S, 2 * N, 1>& e,
                                                              S lambda, Inversion inv) {
  return -lambda * (task_inverse<S, N>(L, cVe, J, inv).matrix * e);
}

}  // namespace ibvs
