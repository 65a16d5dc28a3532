// Moore-Penrose pseudo-inverse of a fixed-size matrix through its SVD, with the rank test that
// the law uses to refuse a degenerate task.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "ibvs/types.hpp"

namespace ibvs {

template <class S, int Rows, int Cols> struct PseudoInverse {
  Eigen::Matrix<S, Cols, Rows> matrix;  ///< A⁺
  int rank = 0;                         ///< singular values kept
  S conditioning = S(0);  ///< σ_min / σ_max over all min(Rows, Cols) values; 0 if A = 0
};

namespace detail {

/// The QR preconditioner of the SVD that pseudo_inverse() runs. Named so that a build can compile
/// that SVD once and declare it elsewhere (tests/support/svd_instances.hpp) without restating it.
inline constexpr int kPseudoInverseSvdPreconditioner = Eigen::ColPivHouseholderQRPreconditioner;

/// The relative size under which a singular value counts as zero: the caller's threshold, but
/// never below what the precision resolves (16·max(rows, cols)·ε, about 7.6e-6 for a float 8×2
/// matrix: float SVDs measured on ARM return σ_min/σ_max ≈ 1.1e-6 for an exactly rank-1 one).
template <class S, int Rows, int Cols> S rank_cutoff(S relative_threshold) {
  constexpr int larger = Rows > Cols ? Rows : Cols;
  return std::max(relative_threshold, S(16 * larger) * Eigen::NumTraits<S>::epsilon());
}

/// The two-column case (the joint task L·V·J and the robot Jacobian J are 2N×2 and 6×2) without
/// an SVD: A = QR by Gram-Schmidt with one reorthogonalization, which keeps Q orthogonal to
/// working precision ("twice is enough"), the singular values of the 2×2 triangular R in closed
/// form, and A⁺ = R⁻¹Qᵀ. False when A is not of full column rank under rank_cutoff(); the caller
/// then takes the SVD path, so a rank-deficient result is exactly the SVD's.
template <class S, int Rows> bool pseudo_inverse_two_columns(const Eigen::Matrix<S, Rows, 2>& a,
                                                             S relative_threshold,
                                                             PseudoInverse<S, Rows, 2>& out) {
  using Column = Eigen::Matrix<S, Rows, 1>;
  const S r00 = a.col(0).norm();
  if (!(r00 > S(0))) return false;
  const Column q0 = a.col(0) / r00;
  S r01 = q0.dot(a.col(1));
  Column rest = a.col(1) - r01 * q0;
  const S again = q0.dot(rest);
  rest -= again * q0;
  r01 += again;
  const S r11 = rest.norm();
  // R = [r00 r01; 0 r11], scaled by its largest entry: σ_max = (√((a+d)² + b²) + √((a−d)² + b²))/2
  // and σ_min = a·d/σ_max.
  const S scale = std::max(std::max(r00, r11), std::abs(r01));
  const S ra = r00 / scale, rb = r01 / scale, rd = r11 / scale;
  const S largest =
      (std::sqrt((ra + rd) * (ra + rd) + rb * rb) + std::sqrt((ra - rd) * (ra - rd) + rb * rb)) /
      S(2);
  const S conditioning = ra * rd / largest / largest;
  if (!(conditioning > rank_cutoff<S, Rows, 2>(relative_threshold))) return false;
  const Column q1 = rest / r11;
  out.matrix.row(1) = q1.transpose() / r11;  // R⁻¹ = [1/r00, −r01/(r00·r11); 0, 1/r11]
  out.matrix.row(0) = q0.transpose() / r00 - (r01 / r00) * out.matrix.row(1);
  out.rank = 2;
  out.conditioning = conditioning;
  return true;
}

}  // namespace detail

/// A⁺ = V Σ⁺ Uᵀ, where singular values below `relative_threshold`·σ_max count as zero (ViSP's
/// vpMatrix::pseudoInverse uses 1e-6 the same way; in float the floor of detail::rank_cutoff
/// applies). Fixed-size: no heap allocation. Matrices of
/// two full-rank columns take a QR shortcut with the same result and none of the SVD's cost.
template <class S, int Rows, int Cols>
PseudoInverse<S, Rows, Cols> pseudo_inverse(const Eigen::Matrix<S, Rows, Cols>& a,
                                            S relative_threshold = S(1e-6)) {
  if constexpr (Cols == 2 && Rows >= 2) {
    PseudoInverse<S, Rows, Cols> fast;
    if (detail::pseudo_inverse_two_columns<S, Rows>(a, relative_threshold, fast)) return fast;
  }
  using Matrix = Eigen::Matrix<S, Rows, Cols>;
  const Eigen::JacobiSVD<Matrix, detail::kPseudoInverseSvdPreconditioner> svd(
      a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();
  constexpr int K = Rows < Cols ? Rows : Cols;
  PseudoInverse<S, Rows, Cols> out;
  out.matrix.setZero();
  const S largest = sigma(0);
  if (!(largest > S(0))) return out;
  const S cutoff = detail::rank_cutoff<S, Rows, Cols>(relative_threshold) * largest;
  for (int i = 0; i < K; ++i) {
    if (!(sigma(i) > cutoff)) break;  // singular values are sorted, largest first
    out.matrix.noalias() += (svd.matrixV().col(i) / sigma(i)) * svd.matrixU().col(i).transpose();
    ++out.rank;
  }
  out.conditioning = sigma(K - 1) / largest;
  return out;
}

}  // namespace ibvs
