// Not library code: two measurements that size the gaps to the targets
// (docs/performance.md discusses them).
//
// 1. check_features, most of the desired-mode step: the library's, next to a copy whose only
//    change is sqrt(a² + b²) for std::hypot in the collinearity test (the values are O(1)
//    normalized coordinates, so hypot's overflow protection buys nothing there).
//
// 2. Measures how much of the current/mean-mode step the general-purpose
// pseudo-inverse costs, against a pseudo-inverse written for the law's one tall shape, 2N×2
// (the joint task L·V·J has two columns, one per wheel). It sizes the gap to the issue's
// "current mode ≥ 20× ViSP" target; docs/performance.md discusses it.
//
// Both compute A⁺ of a 2N×2 A with the same rank rule (σ₂ > 1e-6·σ₁), no heap:
//  - library: ibvs::pseudo_inverse (JacobiSVD, column-pivoting QR preconditioner, full U of
//    2N×2N and V);
//  - two_column: modified Gram-Schmidt A = Q·R (Q 2N×2, R upper-triangular 2×2), σ of R in
//    closed form, A⁺ = R⁻¹·Qᵀ. It agrees with the library to the counter "max_diff".
#include <algorithm>
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "scenario.hpp"

namespace ibvs::bench {
namespace {

template <class S, int N> Status check_features_without_hypot(const Features<S, N>& s,
                                                           const FeatureCheckOptions<S>& options = {}) {
  if (!s.allFinite()) return Status::non_finite_input;
  if (!(s.cwiseAbs().maxCoeff() <= options.max_coordinate)) return Status::feature_out_of_range;
  const S min_d2 = options.min_separation * options.min_separation;
  for (int i = 0; i < N; ++i)
    for (int j = i + 1; j < N; ++j)
      if ((s.template segment<2>(2 * i) - s.template segment<2>(2 * j)).squaredNorm() < min_d2)
        return Status::coincident_points;
  Vec2<S> mean = Vec2<S>::Zero();
  for (int i = 0; i < N; ++i) mean += s.template segment<2>(2 * i);
  mean /= S(N);
  Mat2<S> scatter = Mat2<S>::Zero();
  for (int i = 0; i < N; ++i) {
    const Vec2<S> d = s.template segment<2>(2 * i) - mean;
    scatter.noalias() += d * d.transpose();
  }
  const S m = (scatter(0, 0) + scatter(1, 1)) / S(2);
  const S h = (scatter(0, 0) - scatter(1, 1)) / S(2);
  const S r = std::sqrt(h * h + scatter(0, 1) * scatter(0, 1));  // the one change
  if (!(std::sqrt(std::max(m - r, S(0)) / (m + r)) >= options.collinearity_tolerance))
    return Status::collinear_points;
  return Status::ok;
}

template <class S, int N> void check_features_without_hypot_bench(benchmark::State& state) {
  const Scenario<S, N> sc;
  for (int k = 0; k < kViews; ++k)
    if (check_features_without_hypot<S, N>(sc.views[k]) != check_features<S, N>(sc.views[k])) {
      state.SkipWithError("verdict differs from the library's check_features");
      return;
    }
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const Status s = check_features_without_hypot<S, N>(sc.views[k]);
    benchmark::DoNotOptimize(s);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

template <class S, int Rows> struct TwoColumnPinv {
  Eigen::Matrix<S, 2, Rows> matrix;
  bool full_rank;
};

template <class S, int Rows>
TwoColumnPinv<S, Rows> two_column_pseudo_inverse(const Eigen::Matrix<S, Rows, 2>& a, S threshold = S(1e-6)) {
  TwoColumnPinv<S, Rows> out{Eigen::Matrix<S, 2, Rows>::Zero(), false};
  const S r11 = a.col(0).norm();
  if (!(r11 > S(0))) return out;
  const Eigen::Matrix<S, Rows, 1> q1 = a.col(0) / r11;
  const S r12 = q1.dot(a.col(1));
  const Eigen::Matrix<S, Rows, 1> w = a.col(1) - r12 * q1;
  const S r22 = w.norm();
  // Singular values of R = [r11 r12; 0 r22]: σ₁σ₂ = r11·r22, σ₁² + σ₂² = ‖R‖²_F.
  const S f2 = r11 * r11 + r12 * r12 + r22 * r22;
  const S p = r11 * r22;
  const S s1 = std::sqrt((f2 + std::sqrt(std::max(f2 * f2 - S(4) * p * p, S(0)))) / S(2));
  const S s2 = s1 > S(0) ? p / s1 : S(0);
  if (!(s2 > threshold * s1)) return out;
  const Eigen::Matrix<S, Rows, 1> q2 = w / r22;
  // R⁻¹ = [1/r11, −r12/(r11·r22); 0, 1/r22]; A⁺ = R⁻¹·Qᵀ.
  out.matrix.row(0) = q1.transpose() / r11 - (r12 / (r11 * r22)) * q2.transpose();
  out.matrix.row(1) = q2.transpose() / r22;
  out.full_rank = true;
  return out;
}

template <class S, int N> struct Tasks {
  std::array<Eigen::Matrix<S, 2 * N, 2>, kViews> task;
  Tasks() {
    const Scenario<S, N> sc;
    const Mat6<S> cVe = sc.mount.robot_to_camera_twist();
    const RobotJacobian<S> J = sc.robot.body_jacobian();
    for (int k = 0; k < kViews; ++k) task[k] = stacked_interaction<S, N>(sc.views[k], sc.depths[k]) * cVe * J;
  }
};

template <class S, int N> const Tasks<S, N>& tasks() {
  static const Tasks<S, N> instance;
  return instance;
}

template <class S, int N> void two_column_bench(benchmark::State& state) {
  const Tasks<S, N>& t = tasks<S, N>();
  double max_diff = 0;
  for (int k = 0; k < kViews; ++k) {
    const auto ours = two_column_pseudo_inverse<S, 2 * N>(t.task[k]);
    const auto library = pseudo_inverse<S, 2 * N, 2>(t.task[k]);
    if (!ours.full_rank || library.rank != 2) {
      state.SkipWithError("rank differs from the library's");
      return;
    }
    const double scale = std::max<double>(1, library.matrix.cwiseAbs().maxCoeff());
    max_diff = std::max(max_diff, double((ours.matrix - library.matrix).cwiseAbs().maxCoeff()) / scale);
  }
  state.counters["max_diff"] = max_diff;
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    auto p = two_column_pseudo_inverse<S, 2 * N>(t.task[k]);
    benchmark::DoNotOptimize(p);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

template <class S, int N> void register_size() {
  const std::string name = std::string("experiment/") + scalar_name<S>() + "/two_column_pinv/" +
                           std::to_string(2 * N) + "x2";
  benchmark::RegisterBenchmark(name.c_str(), two_column_bench<S, N>);
  benchmark::RegisterBenchmark((std::string("experiment/") + scalar_name<S>() + "/check_features_without_hypot/N" +
                                std::to_string(N)).c_str(),
                               check_features_without_hypot_bench<S, N>);
}

const bool registered = [] {
  register_size<float, 4>();
  register_size<float, 32>();
  register_size<double, 4>();
  register_size<double, 32>();
  return true;
}();

}  // namespace
}  // namespace ibvs::bench
