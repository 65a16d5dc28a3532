// Force-included after eigen_checked.hpp in every test translation unit (see tests/CMakeLists.txt).
// The law's pseudo-inverse (pseudo_inverse.hpp) runs a JacobiSVD on L (2N×6) and on the 2N×2 and
// 6×2 matrices of the two-column path. Each of these six instances for N = 4 is slow to compile
// and many test files run the law, so they are compiled once, in svd_instances.cpp, and only
// declared here: the same code, built once. The
// preconditioner is the library's own constant, so the declarations follow it if it changes.
#pragma once

#include "ibvs/pseudo_inverse.hpp"

#define IBVS_TEST_LAW_SVDS(PREFIX)                                              \
  PREFIX class Eigen::JacobiSVD<Eigen::Matrix<float, 8, 6>,                     \
                                ibvs::detail::kPseudoInverseSvdPreconditioner>; \
  PREFIX class Eigen::JacobiSVD<Eigen::Matrix<float, 8, 2>,                     \
                                ibvs::detail::kPseudoInverseSvdPreconditioner>; \
  PREFIX class Eigen::JacobiSVD<Eigen::Matrix<float, 6, 2>,                     \
                                ibvs::detail::kPseudoInverseSvdPreconditioner>; \
  PREFIX class Eigen::JacobiSVD<Eigen::Matrix<double, 8, 6>,                    \
                                ibvs::detail::kPseudoInverseSvdPreconditioner>; \
  PREFIX class Eigen::JacobiSVD<Eigen::Matrix<double, 8, 2>,                    \
                                ibvs::detail::kPseudoInverseSvdPreconditioner>; \
  PREFIX class Eigen::JacobiSVD<Eigen::Matrix<double, 6, 2>,                    \
                                ibvs::detail::kPseudoInverseSvdPreconditioner>;

IBVS_TEST_LAW_SVDS(extern template)
