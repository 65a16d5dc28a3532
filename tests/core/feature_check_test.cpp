// The feature check and its coincident-point test: the O(N) grid gives exactly the all-pairs
// answer (random points, many pairs at the separation's boundary, clusters in one cell, points on
// cell borders, extreme separations), check_features gives the verdicts of the straightforward
// implementation it replaced, and neither allocates.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <ibvs/ibvs.hpp>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

/// The implementation check_features had before the grid and the sqrt-free line test, kept
/// here as the reference for its verdicts, with the line test's two later corrections: the
/// points relative to the first one (equal points: an exact zero scatter, not their mean's
/// rounding error) and r = hypot(h, b) (h² and b² of a tiny scatter are subnormal).
template <class S, int N>
Status reference_check_features(const Features<S, N>& s, const FeatureCheckOptions<S>& options) {
  if (!s.allFinite()) return Status::non_finite_input;
  if (!(s.cwiseAbs().maxCoeff() <= options.max_coordinate)) return Status::feature_out_of_range;
  const S min_d2 = options.min_separation * options.min_separation;
  for (int i = 0; i < N; ++i)
    for (int j = i + 1; j < N; ++j)
      if ((s.template segment<2>(2 * i) - s.template segment<2>(2 * j)).squaredNorm() < min_d2)
        return Status::coincident_points;
  if constexpr (N >= 3) {
    const Vec2<S> first = s.template segment<2>(0);
    Vec2<S> mean = Vec2<S>::Zero();
    for (int i = 0; i < N; ++i) mean += s.template segment<2>(2 * i) - first;
    mean /= S(N);
    Mat2<S> scatter = Mat2<S>::Zero();
    for (int i = 0; i < N; ++i) {
      const Vec2<S> d = s.template segment<2>(2 * i) - first - mean;
      scatter.noalias() += d * d.transpose();
    }
    const S m = (scatter(0, 0) + scatter(1, 1)) / S(2);
    const S h = (scatter(0, 0) - scatter(1, 1)) / S(2);
    const S r = std::hypot(h, scatter(0, 1));
    if (!(std::sqrt(std::max(m - r, S(0)) / (m + r)) >= options.collinearity_tolerance))
      return Status::collinear_points;
  }
  return Status::ok;
}

/// Whether λ_min/λ_max of the points' scatter, computed in long double, is within 64 ε of t²:
/// there the old formula's own verdict was decided by rounding (m − r cancels for points near
/// a line), so either verdict is right.
template <class S, int N> bool ratio_within_rounding_of_tolerance(const Features<S, N>& s, S tolerance) {
  if (N < 3 || !(tolerance > S(0)) || !std::isfinite(double(tolerance))) return false;  // no line test below 3
  long double mx = 0, my = 0;
  for (int i = 0; i < N; ++i) {
    mx += s[2 * i];
    my += s[2 * i + 1];
  }
  mx /= N;
  my /= N;
  long double a = 0, b = 0, c = 0;
  for (int i = 0; i < N; ++i) {
    const long double dx = s[2 * i] - mx, dy = s[2 * i + 1] - my;
    a += dx * dx;
    b += dx * dy;
    c += dy * dy;
  }
  const long double m = (a + c) / 2;
  const long double h = (a - c) / 2;
  const long double r = std::sqrt(h * h + b * b);
  if (!(m + r > 0)) return false;
  const long double ratio = (a * c - b * b) / ((m + r) * (m + r));  // λ_min/λ_max without m − r
  const long double t2 = static_cast<long double>(tolerance) * tolerance;
  return std::abs(ratio - t2) <= 64 * static_cast<long double>(std::numeric_limits<S>::epsilon()) * (1 + t2);
}

template <class S, int N> PointCoordinates<S, N> coordinates_of(const Features<S, N>& s) {
  PointCoordinates<S, N> p;
  for (int i = 0; i < N; ++i) {
    p.xs[i] = s[2 * i];
    p.ys[i] = s[2 * i + 1];
  }
  return p;
}

/// A separation: usually log-uniform over [1e-6, 0.1], sometimes an edge case.
template <class S> S draw_separation() {
  switch (*rc::gen::inRange(0, 16)) {
    case 0: return S(0);
    case 1: return -S(*real(1e-5, 1e-2));  // only its square counts
    case 2: return std::sqrt(std::numeric_limits<S>::min()) * S(*real(0.5, 2));  // square near the smallest normal
    case 3: return std::sqrt(std::numeric_limits<S>::max()) * S(*real(0.5, 2));  // square near overflow
    case 4: return S(*real(1, 30));                                            // larger than the whole set
    default: return S(std::pow(10.0, *real(-6, -1)));
  }
}

/// N points built to put pairs at the edge of the separation and of the grid's cells: uniform
/// scatter, copies of earlier points, points at sep·(1 ± δ) from an earlier one for δ down to a
/// few ulps, clusters inside one cell, and points on cell borders (the cell is the grid's, a
/// power of two ≥ 2.5·|sep|, or a multiple of it).
template <class S, int N> PointCoordinates<S, N> draw_points(S sep) {
  const double spread = std::pow(10.0, *real(-4, 1));  // the scatter's half-width
  const double sep_d = std::abs(double(sep)) > 0 && std::isfinite(double(sep)) ? std::abs(double(sep)) : 1e-4;
  const double cell = double(detail::power_of_two_at_least<S>(S(2.5 * std::min(sep_d, 1e30)))[0]) *
                      std::pow(2.0, *rc::gen::inRange(0, 3));
  PointCoordinates<S, N> p;
  for (int i = 0; i < N; ++i) {
    double x = 0, y = 0;
    const int kind = i == 0 ? 0 : *rc::gen::inRange(0, 6);
    const int j = i == 0 ? 0 : *rc::gen::inRange(0, i);
    switch (kind) {
      case 0:  // uniform
        x = *real(-spread, spread);
        y = *real(-spread, spread);
        break;
      case 1:  // a copy
        x = double(p.xs[j]);
        y = double(p.ys[j]);
        break;
      case 2: {  // at the separation from an earlier point, just inside or outside
        const double angle = *real(0, 6.283185307179586);
        const double delta = std::pow(10.0, *real(-7, -1)) * (*rc::gen::arbitrary<bool>() ? 1 : -1);
        const double ulps = *rc::gen::inRange(-4, 5) * double(std::numeric_limits<S>::epsilon());
        const double d = sep_d * (1 + (*rc::gen::arbitrary<bool>() ? delta : ulps));
        x = double(p.xs[j]) + d * std::cos(angle);
        y = double(p.ys[j]) + d * std::sin(angle);
        break;
      }
      case 3: {  // in the cell of an earlier point
        x = (std::floor(double(p.xs[j]) / cell) + *real(0, 1)) * cell;
        y = (std::floor(double(p.ys[j]) / cell) + *real(0, 1)) * cell;
        break;
      }
      case 4: {  // on a cell border, a few ulps either side, near an earlier point
        const double bx = std::round(double(p.xs[j]) / cell) * cell;
        x = bx + *rc::gen::inRange(-3, 4) * std::max(std::abs(bx), cell) * double(std::numeric_limits<S>::epsilon());
        y = double(p.ys[j]) + *real(-1.5, 1.5) * sep_d;
        break;
      }
      default: {  // axis-aligned at the separation: the pair straddles a border in one coordinate
        x = double(p.xs[j]) + sep_d * *real(0.9, 1.1) * (*rc::gen::arbitrary<bool>() ? 1 : -1);
        y = double(p.ys[j]);
        break;
      }
    }
    p.xs[i] = S(x);
    p.ys[i] = S(y);
  }
  return p;
}

struct Outcomes {
  int closer = 0, apart = 0;
};

template <class S, int N> bool grid_agrees_with_all_pairs(Outcomes& seen) {
  return rc::check(std::string("grid = all pairs, N = ") + std::to_string(N) + (sizeof(S) == 4 ? " float" : " double"),
                   [&seen] {
                     const S sep = draw_separation<S>();
                     const PointCoordinates<S, N> p = draw_points<S, N>(sep);
                     const bool expected = any_pair_closer_by_all_pairs<S, N>(p, sep);
                     (expected ? seen.closer : seen.apart) += 1;
                     RC_ASSERT((any_pair_closer_by_grid<S, N>(p, sep)) == expected);
                     RC_ASSERT((any_pair_closer<S, N>(p, sep)) == expected);
                     // check_features' entry: finite points and their extent, as it has them.
                     S extent = S(0);
                     bool finite = true;
                     for (int i = 0; i < N; ++i) {
                       finite = finite && std::isfinite(p.xs[i]) && std::isfinite(p.ys[i]);
                       extent = std::max({extent, std::abs(p.xs[i]), std::abs(p.ys[i])});
                     }
                     if (finite) RC_ASSERT((detail::any_pair_closer_of_finite<S, N>(p, sep, extent)) == expected);
                   });
}

template <class S> class FeatureCheck : public ::testing::Test {};
TYPED_TEST_SUITE(FeatureCheck, Scalars);

TYPED_TEST(FeatureCheck, GridGivesTheAllPairsAnswer) {
  using S = TypeParam;
  Outcomes o2, o4, o8, o16, o32, o64;
  EXPECT_TRUE((grid_agrees_with_all_pairs<S, 2>(o2)));
  EXPECT_TRUE((grid_agrees_with_all_pairs<S, 4>(o4)));
  EXPECT_TRUE((grid_agrees_with_all_pairs<S, 8>(o8)));
  EXPECT_TRUE((grid_agrees_with_all_pairs<S, 16>(o16)));
  EXPECT_TRUE((grid_agrees_with_all_pairs<S, 32>(o32)));
  EXPECT_TRUE((grid_agrees_with_all_pairs<S, 64>(o64)));
  // The generator reaches both answers for every N (else the agreement would say little).
  for (const Outcomes& o : {o2, o4, o8, o16, o32, o64}) {
    EXPECT_GT(o.closer, 0);
    EXPECT_GT(o.apart, 0);
  }
}

/// The vector form (any_pair_closer_by_shifts) against the plain loop, for every lane layout: N
/// whole vectors or not, N/2 whole vectors or not (N = 6, 12), too few points for a vector (2, 3).
/// Besides draw_points' sets, a coordinate may be made non-finite or subnormal (NEON flushes
/// subnormals; the verdict must not move).
template <class S, int N> bool shifts_agree_with_all_pairs(Outcomes& seen) {
  return rc::check(std::string("shifts = all pairs, N = ") + std::to_string(N) + (sizeof(S) == 4 ? " float" : " double"),
                   [&seen] {
                     const S sep = draw_separation<S>();
                     PointCoordinates<S, N> p = draw_points<S, N>(sep);
                     const int i = *rc::gen::inRange(0, N);
                     switch (*rc::gen::inRange(0, 8)) {
                       case 0: p.xs[i] = std::numeric_limits<S>::quiet_NaN(); break;
                       case 1: p.ys[i] = -std::numeric_limits<S>::infinity(); break;
                       case 2: p.xs[i] = std::numeric_limits<S>::denorm_min() * S(*rc::gen::inRange(-9, 10)); break;
                       default: break;
                     }
                     const bool expected = any_pair_closer_by_all_pairs<S, N>(p, sep);
                     (expected ? seen.closer : seen.apart) += 1;
                     RC_ASSERT((any_pair_closer_by_shifts<S, N>(p, sep)) == expected);
                   });
}

TYPED_TEST(FeatureCheck, ShiftsGiveTheAllPairsAnswer) {
  using S = TypeParam;
  std::array<Outcomes, 9> o;
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 2>(o[0])));
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 3>(o[1])));
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 4>(o[2])));
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 6>(o[3])));
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 8>(o[4])));
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 12>(o[5])));
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 16>(o[6])));
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 32>(o[7])));
  EXPECT_TRUE((shifts_agree_with_all_pairs<S, 64>(o[8])));
  for (const Outcomes& each : o) {
    EXPECT_GT(each.closer, 0);
    EXPECT_GT(each.apart, 0);
  }
}

/// Every pair on its own: N points far apart but for one pair 0.5 apart, for every pair. The
/// vector form finds each (a lane left out, a wrong rotation or a shift skipped misses some) and,
/// with a separation below 0.5, none (a point compared with itself would be d² = 0).
template <class S, int N> void expect_every_pair_found() {
  for (int i = 0; i < N; ++i)
    for (int j = i + 1; j < N; ++j) {
      PointCoordinates<S, N> p;
      for (int k = 0; k < N; ++k) {
        p.xs[k] = S(100 * k);
        p.ys[k] = S(-37 * k);
      }
      p.xs[j] = p.xs[i];
      p.ys[j] = p.ys[i] + S(0.5);
      EXPECT_TRUE((any_pair_closer_by_shifts<S, N>(p, S(1)))) << "N = " << N << ", pair " << i << ", " << j;
      EXPECT_FALSE((any_pair_closer_by_shifts<S, N>(p, S(0.4)))) << "N = " << N << ", pair " << i << ", " << j;
    }
}

TYPED_TEST(FeatureCheck, ShiftsFindEveryPairAndNoPointItself) {
  using S = TypeParam;
  expect_every_pair_found<S, 2>();
  expect_every_pair_found<S, 3>();
  expect_every_pair_found<S, 4>();
  expect_every_pair_found<S, 6>();
  expect_every_pair_found<S, 8>();
  expect_every_pair_found<S, 12>();
  expect_every_pair_found<S, 16>();
  expect_every_pair_found<S, 20>();
  expect_every_pair_found<S, 32>();
  expect_every_pair_found<S, 64>();
}

// A pair whose d² is within a flushed subnormal of a separation² of ~2^−104 (found by a review's
// differential under qemu-arm): 32-bit NEON would call it closer without the plain loop below
// 2^−100 (PairLanes<float>::smallest_limit); SSE2 computes it as the plain loop does.
TEST(FeatureCheckFloat, ShiftsKeepTheVerdictWhereNeonWouldFlushASubnormal) {
  const PointCoordinates<float, 4> p{{0x1.042d96p-52f, 0x1.dd3d98p-69f, 1.0f, -1.0f},
                                     {0x1.67e93ep-64f, -0x1.6e9784p-66f, 1.0f, 1.0f}};
  const float separation = 0x1.042caap-52f;
  ASSERT_FALSE((any_pair_closer_by_all_pairs<float, 4>(p, separation)));
  EXPECT_FALSE((any_pair_closer_by_shifts<float, 4>(p, separation)));
}

/// Two points at exactly d² = min_d2 are apart, one ulp closer they are one point; the rest of
/// the N points far away. Placed at every border offset of the grid's cell.
template <class S, int N> void expect_boundary_pair_verdicts() {
  const S sep = S(1e-4);
  const S cell = detail::power_of_two_at_least<S>(S(2.5) * sep)[0];
  for (int at = 0; at < 8; ++at) {
    PointCoordinates<S, N> p;
    for (int i = 0; i < N; ++i) {
      p.xs[i] = S(-0.9) + S(1.8) * S(i) / S(N);
      p.ys[i] = S(0.5) * S(i % 3);
    }
    // Point 1 at (x0 + sep, y0): d² = fl(sep²) exactly when the difference is exact.
    const S x0 = cell * S(at) / S(4) + S(0.25);
    p.xs[0] = x0;
    p.ys[0] = S(0.3);
    p.xs[N - 1] = x0 + sep;
    p.ys[N - 1] = S(0.3);
    const S dx = p.xs[N - 1] - p.xs[0];
    const S threshold = dx;  // the pair's d² equals threshold² exactly
    EXPECT_FALSE((any_pair_closer_by_grid<S, N>(p, threshold))) << at;
    EXPECT_FALSE((any_pair_closer_by_all_pairs<S, N>(p, threshold))) << at;
    const S above = std::nextafter(threshold, S(1));
    const bool expected = any_pair_closer_by_all_pairs<S, N>(p, above);
    EXPECT_EQ((any_pair_closer_by_grid<S, N>(p, above)), expected) << at;
    // With a separation twice the gap the pair is certainly coincident.
    EXPECT_TRUE((any_pair_closer_by_grid<S, N>(p, S(2) * threshold))) << at;
  }
}

TYPED_TEST(FeatureCheck, BoundaryDistanceIsNotCoincident) {
  using S = TypeParam;
  expect_boundary_pair_verdicts<S, 16>();
  expect_boundary_pair_verdicts<S, 32>();
  expect_boundary_pair_verdicts<S, 64>();
}

TYPED_TEST(FeatureCheck, EdgeCaseSeparations) {
  using S = TypeParam;
  constexpr int N = 32;
  PointCoordinates<S, N> p;
  for (int i = 0; i < N; ++i) {
    p.xs[i] = S(0.1) * std::cos(S(0.2) * S(i));
    p.ys[i] = S(0.1) * std::sin(S(0.2) * S(i)) + S(0.001) * S(i);
  }
  p.xs[7] = p.xs[3];  // two identical points
  p.ys[7] = p.ys[3];
  // min_separation = 0: d² < 0 never holds, identical points included.
  EXPECT_FALSE((any_pair_closer_by_grid<S, N>(p, S(0))));
  EXPECT_FALSE((any_pair_closer_by_grid<S, N>(p, std::numeric_limits<S>::quiet_NaN())));
  EXPECT_TRUE((any_pair_closer_by_grid<S, N>(p, S(-1e-4))));  // only its square counts
  EXPECT_TRUE((any_pair_closer_by_grid<S, N>(p, S(1e-6))));
  // A separation whose square is subnormal or zero, or overflows: the all-pairs answer.
  for (const S sep : {S(1e-30), std::numeric_limits<S>::denorm_min(), S(1e30), std::numeric_limits<S>::infinity(),
                      std::sqrt(std::numeric_limits<S>::max()) * S(2)})
    EXPECT_EQ((any_pair_closer_by_grid<S, N>(p, sep)), (any_pair_closer_by_all_pairs<S, N>(p, sep))) << sep;
  // Separated again: a separation larger than the whole set finds a pair, a tiny one none.
  p.xs[7] += S(0.05);
  EXPECT_TRUE((any_pair_closer_by_grid<S, N>(p, S(10))));
  EXPECT_FALSE((any_pair_closer_by_grid<S, N>(p, S(1e-12))));
  // Huge coordinates with a tiny separation: the cell grows with the extent, the answer holds.
  PointCoordinates<S, N> far = p;
  for (int i = 0; i < N; ++i) far.xs[i] = far.xs[i] * S(1e30);
  for (const S sep : {S(1e-12), S(1e25), S(1e28)})
    EXPECT_EQ((any_pair_closer_by_grid<S, N>(far, sep)), (any_pair_closer_by_all_pairs<S, N>(far, sep))) << sep;
  // Non-finite coordinates (check_features never passes them): the all-pairs answer, no UB.
  for (const S bad : {std::numeric_limits<S>::infinity(), std::numeric_limits<S>::quiet_NaN()}) {
    PointCoordinates<S, N> q = p;
    q.xs[5] = bad;
    EXPECT_EQ((any_pair_closer_by_grid<S, N>(q, S(1e-4))), (any_pair_closer_by_all_pairs<S, N>(q, S(1e-4))));
  }
}

TYPED_TEST(FeatureCheck, PowerOfTwoAtLeastIsExact) {
  using S = TypeParam;
  for (const S v : {S(2.5e-4), S(1), S(0.75), S(1024), S(1e-20), S(3e20), S(1.5)}) {
    const auto [c, inverse] = detail::power_of_two_at_least<S>(v);
    EXPECT_GE(c, v);
    EXPECT_LT(c / S(2), v);
    int e = 0;
    EXPECT_EQ(std::frexp(c, &e), S(0.5)) << v;  // a power of two
    EXPECT_EQ(c * inverse, S(1)) << v;
  }
}

/// Random features for check_features: scattered, near a line, with coincident pairs, out of
/// range or non-finite, and random options, including degenerate ones.
template <class S, int N> bool check_features_keeps_its_verdicts() {
  return rc::check(std::string("check_features = reference, N = ") + std::to_string(N), [] {
    FeatureCheckOptions<S> o;
    switch (*rc::gen::inRange(0, 10)) {
      case 0: o.collinearity_tolerance = S(0); break;
      case 1: o.collinearity_tolerance = S(-1); break;
      case 2: o.collinearity_tolerance = S(*real(0.5, 1.5)); break;
      case 3: o.collinearity_tolerance = std::numeric_limits<S>::quiet_NaN(); break;
      case 4: o.min_separation = S(0); break;
      case 5: o.max_coordinate = std::numeric_limits<S>::infinity(); break;
      case 6: o.max_coordinate = std::numeric_limits<S>::quiet_NaN(); break;
      default: o.collinearity_tolerance = S(std::pow(10.0, *real(-5, -1)));
    }
    const S sep = o.min_separation;
    Features<S, N> s;
    const PointCoordinates<S, N> p = draw_points<S, N>(sep);
    for (int i = 0; i < N; ++i) {
      s[2 * i] = p.xs[i];
      s[2 * i + 1] = p.ys[i];
    }
    if (*rc::gen::inRange(0, 3) == 0) {  // near a line: a direction, positions along it, a little off it
      const double a = *real(0, 3.14159), spread_off = std::pow(10.0, *real(-8, -1));
      for (int i = 0; i < N; ++i) {
        const double t = *real(-0.5, 0.5), off = *real(-1, 1) * spread_off;
        s[2 * i] = S(t * std::cos(a) - off * std::sin(a));
        s[2 * i + 1] = S(t * std::sin(a) + off * std::cos(a));
      }
    }
    if (*rc::gen::inRange(0, 8) == 0) s[*rc::gen::inRange(0, 2 * N)] = S(*real(-40, 40));  // maybe out of range
    if (*rc::gen::inRange(0, 12) == 0)
      s[*rc::gen::inRange(0, 2 * N)] =
          *rc::gen::arbitrary<bool>() ? std::numeric_limits<S>::quiet_NaN() : -std::numeric_limits<S>::infinity();
    const Status expected = reference_check_features<S, N>(s, o);
    const Status got = check_features<S, N>(s, o);
    if ((expected == Status::ok || expected == Status::collinear_points) &&
        ratio_within_rounding_of_tolerance<S, N>(s, o.collinearity_tolerance)) {
      RC_TAG("line test within rounding of the tolerance");
      RC_ASSERT(got == Status::ok || got == Status::collinear_points);
      return;
    }
    RC_ASSERT(std::string(to_string(got)) == std::string(to_string(expected)));
  });
}

TYPED_TEST(FeatureCheck, VerdictsOfTheStraightforwardImplementation) {
  using S = TypeParam;
  EXPECT_TRUE((check_features_keeps_its_verdicts<S, 2>()));
  EXPECT_TRUE((check_features_keeps_its_verdicts<S, 3>()));
  EXPECT_TRUE((check_features_keeps_its_verdicts<S, 4>()));
  EXPECT_TRUE((check_features_keeps_its_verdicts<S, 8>()));
  EXPECT_TRUE((check_features_keeps_its_verdicts<S, 16>()));
  EXPECT_TRUE((check_features_keeps_its_verdicts<S, 32>()));
}

TYPED_TEST(FeatureCheck, NamedVerdicts) {
  using S = TypeParam;
  Features<S, 4> s;
  s << S(-0.1), S(-0.1), S(0.1), S(-0.1), S(0.1), S(0.1), S(-0.1), S(0.1);
  EXPECT_EQ((check_features<S, 4>(s)), Status::ok);
  Features<S, 4> line;
  line << S(-0.2), S(0), S(-0.1), S(0), S(0.1), S(0), S(0.2), S(1e-5);
  EXPECT_EQ((check_features<S, 4>(line)), Status::collinear_points);
  Features<S, 4> close = s;
  close.template segment<2>(6) = close.template segment<2>(0) + Vec2<S>(S(5e-5), S(0));
  EXPECT_EQ((check_features<S, 4>(close)), Status::coincident_points);
  Features<S, 4> same = s;
  same.template segment<2>(6) = same.template segment<2>(0);
  FeatureCheckOptions<S> no_separation;
  no_separation.min_separation = S(0);
  EXPECT_EQ((check_features<S, 4>(same, no_separation)), Status::ok);  // three distinct points span the plane
  Features<S, 4> all_same = Features<S, 4>::Constant(S(0.1));
  EXPECT_EQ((check_features<S, 4>(all_same, no_separation)), Status::collinear_points);  // λ_max = 0
  Features<S, 4> far = s;
  far[3] = S(10.5);
  EXPECT_EQ((check_features<S, 4>(far)), Status::feature_out_of_range);
  far[5] = std::numeric_limits<S>::infinity();
  EXPECT_EQ((check_features<S, 4>(far)), Status::non_finite_input);  // before the range test
}

TYPED_TEST(FeatureCheck, EqualPointsAreCollinearWhereverTheirMeanRounds) {
  // Three equal points whose float or double mean is not exactly them (3x/3 ≠ x for about one
  // x in seven here): the scatter about the rounded mean was a tiny rank-1 matrix whose h² was
  // subnormal, and the line test called it two-dimensional. Found on ARM by the property below.
  using S = TypeParam;
  FeatureCheckOptions<S> no_separation;
  no_separation.min_separation = S(0);
  for (int i = 0; i < 2000; ++i) {
    const S x = S(-1e-4 + 2e-11 * i), y = S(-1e-4);
    Features<S, 3> same;
    same << x, y, x, y, x, y;
    ASSERT_EQ((check_features<S, 3>(same, no_separation)), Status::collinear_points) << x;
  }
}

TYPED_TEST(FeatureCheck, AllocatesNothing) {
  using S = TypeParam;
  static_assert(noexcept(any_pair_closer<S, 32>(std::declval<const PointCoordinates<S, 32>&>(), S(1))));
  static_assert(noexcept(points_are_collinear<S, 32>(std::declval<const PointCoordinates<S, 32>&>(), S(1))));
  Features<S, 32> s;
  for (int i = 0; i < 32; ++i) {
    s[2 * i] = S(0.2) * std::cos(S(0.19) * S(i));
    s[2 * i + 1] = S(0.15) * std::sin(S(0.19) * S(i));
  }
  int ok = 0;
  std::size_t allocations = 0;
  {
    AllocationCounter counter;
    ok += check_features<S, 32>(s) == Status::ok;
    ok += check_features<S, 4>(s.template head<8>()) == Status::ok;
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(ok, 2);
}

}  // namespace
}  // namespace ibvs::test
