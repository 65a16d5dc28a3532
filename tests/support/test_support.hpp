// Helpers shared by the test binaries: the scalar list every typed test runs over, per-scalar
// tolerances, and RapidCheck generators for the geometry the library works with.
#pragma once

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include "ibvs/types.hpp"

namespace ibvs::test {

/// The scalars the typed tests run over: float and double. A build that defines
/// IBVS_TEST_FLOAT_ONLY runs them in float alone: the bbb preset, whose board runs the loop in
/// float and whose suites run 10-30 times slower under qemu-arm, and the sanitize preset, which
/// compiles them a second time (dev runs both scalars). instantiation.cpp still compiles every
/// public template for both there.
#ifdef IBVS_TEST_FLOAT_ONLY
using Scalars = ::testing::Types<float>;
#else
using Scalars = ::testing::Types<float, double>;
#endif

/// A relative tolerance for results of a few dozen operations on O(1) values.
template <class S> constexpr S tolerance() {
  if constexpr (sizeof(S) == sizeof(float))
    return S(2e-4);
  else
    return S(1e-10);
}

/// A uniformly drawn real in [lo, hi], resolved to 1e-7 of the range.
inline rc::Gen<double> real(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange<int>(0, 10000001),
                      [lo, hi](int i) { return lo + (hi - lo) * (double(i) / 1e7); });
}

template <int N> rc::Gen<Eigen::Matrix<double, N, 1>> vector_in(double lo, double hi) {
  return rc::gen::map(
      rc::gen::container<std::vector<double>>(N, real(lo, hi)), [](const std::vector<double>& v) {
        return Eigen::Matrix<double, N, 1>(Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data()));
      });
}

/// A rotation drawn from a random unit quaternion.
inline rc::Gen<Eigen::Matrix3d> rotation() {
  return rc::gen::map(vector_in<4>(-1.0, 1.0), [](const Eigen::Vector4d& q) {
    Eigen::Vector4d u =
        q.norm() > 1e-3 ? Eigen::Vector4d(q.normalized()) : Eigen::Vector4d(1, 0, 0, 0);
    return Eigen::Quaterniond(u(0), u(1), u(2), u(3)).toRotationMatrix();
  });
}

/// |a − b|∞ ≤ tol·max(1, |b|∞): how these tests compare matrices.
template <class A, class B> bool near(const A& a, const B& b, double tol) {
  const auto ad = a.template cast<double>().eval();
  const auto bd = b.template cast<double>().eval();
  const double scale = std::max(1.0, bd.template lpNorm<Eigen::Infinity>());
  return (ad - bd).template lpNorm<Eigen::Infinity>() <= tol * scale;
}

}  // namespace ibvs::test
