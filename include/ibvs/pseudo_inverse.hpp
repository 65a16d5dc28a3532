// Moore-Penrose pseudo-inverse of a fixed-size matrix through its SVD, with the rank test that
// the law uses to refuse a degenerate task.
#pragma once

#include <Eigen/SVD>

#include "ibvs/types.hpp"

namespace ibvs {

template <class S, int Rows, int Cols> struct PseudoInverse {
  Eigen::Matrix<S, Cols, Rows> matrix;  ///< A⁺
  int rank = 0;                         ///< singular values kept
  S conditioning = S(0);                ///< σ_min / σ_max over all min(Rows, Cols) values; 0 if A = 0
};

/// A⁺ = V Σ⁺ Uᵀ, where singular values below `relative_threshold`·σ_max count as zero (ViSP's
/// vpMatrix::pseudoInverse uses 1e-6 the same way). Fixed-size: no heap allocation.
template <class S, int Rows, int Cols>
PseudoInverse<S, Rows, Cols> pseudo_inverse(const Eigen::Matrix<S, Rows, Cols>& a,
                                            S relative_threshold = S(1e-6)) {
  using Matrix = Eigen::Matrix<S, Rows, Cols>;
  const Eigen::JacobiSVD<Matrix, Eigen::ColPivHouseholderQRPreconditioner> svd(
      a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto& sigma = svd.singularValues();
  constexpr int K = Rows < Cols ? Rows : Cols;
  PseudoInverse<S, Rows, Cols> out;
  out.matrix.setZero();
  const S largest = sigma(0);
  if (!(largest > S(0))) return out;
  const S cutoff = relative_threshold * largest;
  for (int i = 0; i < K; ++i) {
    if (!(sigma(i) > cutoff)) break;  // singular values are sorted, largest first
    out.matrix.noalias() += (svd.matrixV().col(i) / sigma(i)) * svd.matrixU().col(i).transpose();
    ++out.rank;
  }
  out.conditioning = sigma(K - 1) / largest;
  return out;
}

}  // namespace ibvs
