// The feature check and its coincident-point test: pairs at the separation's boundary and extreme
// separations by the definition d² < min_separation², check_features gives the verdicts of the
// straightforward implementation it replaced, and neither allocates.
#include <algorithm>
#include <array>
#include <cmath>
#include <ibvs/ibvs.hpp>
#include <limits>
#include <string>
#include <utility>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

/// The implementation check_features had before the sqrt-free line test, kept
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
template <class S, int N>
bool ratio_within_rounding_of_tolerance(const Features<S, N>& s, S tolerance) {
  if (N < 3 || !(tolerance > S(0)) || !std::isfinite(double(tolerance)))
    return false;  // no line test below 3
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
  return std::abs(ratio - t2) <=
         64 * static_cast<long double>(std::numeric_limits<S>::epsilon()) * (1 + t2);
}

/// A separation: usually log-uniform over [1e-6, 0.1], sometimes an edge case.
template <class S> S draw_separation() {
  switch (*rc::gen::inRange(0, 16)) {
    case 0: return S(0);
    case 1: return -S(*real(1e-5, 1e-2));  // only its square counts
    case 2:
      return std::sqrt(std::numeric_limits<S>::min()) *
             S(*real(0.5, 2));  // square near the smallest normal
    case 3:
      return std::sqrt(std::numeric_limits<S>::max()) * S(*real(0.5, 2));  // square near overflow
    case 4: return S(*real(1, 30));  // larger than the whole set
    default: return S(std::pow(10.0, *real(-6, -1)));
  }
}

/// N points built to put pairs at the edge of the separation: uniform scatter, copies of earlier
/// points, points at sep·(1 ± δ) from an earlier one for δ down to a few ulps, and axis-aligned
/// pairs near the separation.
template <class S, int N> PointCoordinates<S, N> draw_points(S sep) {
  const double spread = std::pow(10.0, *real(-4, 1));  // the scatter's half-width
  const bool usable = std::abs(double(sep)) > 0 && std::isfinite(double(sep));
  const double sep_d = usable ? std::abs(double(sep)) : 1e-4;
  PointCoordinates<S, N> p;
  for (int i = 0; i < N; ++i) {
    double x = 0;
    double y = 0;
    const int kind = i == 0 ? 0 : *rc::gen::inRange(0, 4);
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
        const double sign = *rc::gen::arbitrary<bool>() ? 1 : -1;
        const double delta = std::pow(10.0, *real(-7, -1)) * sign;
        const double ulps = *rc::gen::inRange(-4, 5) * double(std::numeric_limits<S>::epsilon());
        const double d = sep_d * (1 + (*rc::gen::arbitrary<bool>() ? delta : ulps));
        x = double(p.xs[j]) + d * std::cos(angle);
        y = double(p.ys[j]) + d * std::sin(angle);
        break;
      }
      default: {  // axis-aligned near the separation
        const double sign = *rc::gen::arbitrary<bool>() ? 1 : -1;
        x = double(p.xs[j]) + sep_d * *real(0.9, 1.1) * sign;
        y = double(p.ys[j]);
        break;
      }
    }
    p.xs[i] = S(x);
    p.ys[i] = S(y);
  }
  return p;
}

template <class S> class FeatureCheck : public ::testing::Test {};
TYPED_TEST_SUITE(FeatureCheck, Scalars);

/// N points on a circle of radius 0.5 but for point N − 1, placed `gap` to the right of point 0.
template <class S, int N> PointCoordinates<S, N> circle_with_a_pair(S x0, S gap) {
  PointCoordinates<S, N> p;
  for (int i = 0; i < N; ++i) {
    const double angle = 6.283185307179586 * (i + 0.5) / N;
    p.xs[i] = S(0.5 * std::cos(angle));
    p.ys[i] = S(0.5 * std::sin(angle));
  }
  p.xs[0] = x0;
  p.ys[0] = S(0.3);
  p.xs[N - 1] = x0 + gap;
  p.ys[N - 1] = S(0.3);
  return p;
}

template <class S, int N> Features<S, N> features_of(const PointCoordinates<S, N>& p) {
  Features<S, N> s;
  for (int i = 0; i < N; ++i) {
    s[2 * i] = p.xs[i];
    s[2 * i + 1] = p.ys[i];
  }
  return s;
}

/// Two points at exactly d² = min_separation² are apart, at a separation one ulp larger they are
/// one point: d² < min_separation² is strict. The pair sits at several offsets from the origin.
template <class S, int N> void expect_boundary_pair_verdicts() {
  for (int at = 0; at < 8; ++at) {
    const S x0 = S(0.25) + S(at) * S(1e-4) / S(3);
    const PointCoordinates<S, N> p = circle_with_a_pair<S, N>(x0, S(1e-4));
    const S gap = p.xs[N - 1] - p.xs[0];  // exact (Sterbenz): the pair's d² is fl(gap²)
    FeatureCheckOptions<S> o;
    o.min_separation = gap;
    EXPECT_FALSE((any_pair_closer<S, N>(p, gap))) << at;
    EXPECT_EQ((check_features<S, N>(features_of<S, N>(p), o)), Status::ok) << at;
    const S above = std::nextafter(gap, S(1));
    const bool closer = gap * gap < above * above;  // the squares may round to one value
    EXPECT_EQ((any_pair_closer<S, N>(p, above)), closer) << at;
    o.min_separation = S(2) * gap;
    EXPECT_TRUE((any_pair_closer<S, N>(p, S(2) * gap))) << at;
    EXPECT_EQ((check_features<S, N>(features_of<S, N>(p), o)), Status::coincident_points) << at;
  }
}

TYPED_TEST(FeatureCheck, BoundaryDistanceIsNotCoincident) {
  using S = TypeParam;
  expect_boundary_pair_verdicts<S, 2>();
  expect_boundary_pair_verdicts<S, 4>();
  expect_boundary_pair_verdicts<S, 8>();
}

TYPED_TEST(FeatureCheck, EdgeCaseSeparations) {
  using S = TypeParam;
  constexpr int N = 8;
  PointCoordinates<S, N> p = circle_with_a_pair<S, N>(S(0.1), S(0.05));
  p.xs[7] = p.xs[3];  // two identical points
  p.ys[7] = p.ys[3];
  // min_separation = 0: d² < 0 never holds, identical points included; NaN compares false.
  EXPECT_FALSE((any_pair_closer<S, N>(p, S(0))));
  EXPECT_FALSE((any_pair_closer<S, N>(p, std::numeric_limits<S>::quiet_NaN())));
  EXPECT_TRUE((any_pair_closer<S, N>(p, S(-1e-4))));  // only its square counts
  EXPECT_TRUE((any_pair_closer<S, N>(p, S(1e-6))));
  // A separation whose square is subnormal: still above the identical pair's d² = 0.
  EXPECT_TRUE((any_pair_closer<S, N>(p, std::sqrt(std::numeric_limits<S>::min()) / S(4))));
  // One whose square underflows to 0: nothing is closer.
  EXPECT_FALSE((any_pair_closer<S, N>(p, std::numeric_limits<S>::denorm_min())));
  // Infinite, or a square that overflows: every finite pair is closer.
  EXPECT_TRUE((any_pair_closer<S, N>(p, std::numeric_limits<S>::infinity())));
  EXPECT_TRUE((any_pair_closer<S, N>(p, std::sqrt(std::numeric_limits<S>::max()) * S(2))));
  // Separated again: a separation larger than the whole set finds a pair, a tiny one none.
  p.xs[7] += S(0.05);
  EXPECT_TRUE((any_pair_closer<S, N>(p, S(10))));
  EXPECT_FALSE((any_pair_closer<S, N>(p, S(1e-12))));
  // A NaN coordinate: its pairs compare false, the others still count.
  PointCoordinates<S, N> q = p;
  q.xs[5] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_FALSE((any_pair_closer<S, N>(q, S(1e-4))));
  q.xs[6] = q.xs[1];
  q.ys[6] = q.ys[1];
  EXPECT_TRUE((any_pair_closer<S, N>(q, S(1e-4))));
}

/// Random features for check_features: scattered, near a line, with coincident pairs, out of
/// range or non-finite, and random options, including degenerate ones.
template <class S, int N> [[nodiscard]] bool check_features_keeps_its_verdicts() {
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
    if (*rc::gen::inRange(0, 3) ==
        0) {  // near a line: a direction, positions along it, a little off it
      const double a = *real(0, 3.14159), spread_off = std::pow(10.0, *real(-8, -1));
      for (int i = 0; i < N; ++i) {
        const double t = *real(-0.5, 0.5), off = *real(-1, 1) * spread_off;
        s[2 * i] = S(t * std::cos(a) - off * std::sin(a));
        s[2 * i + 1] = S(t * std::sin(a) + off * std::cos(a));
      }
    }
    if (*rc::gen::inRange(0, 8) == 0)
      s[*rc::gen::inRange(0, 2 * N)] = S(*real(-40, 40));  // maybe out of range
    if (*rc::gen::inRange(0, 12) == 0)
      s[*rc::gen::inRange(0, 2 * N)] = *rc::gen::arbitrary<bool>()
                                           ? std::numeric_limits<S>::quiet_NaN()
                                           : -std::numeric_limits<S>::infinity();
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
  EXPECT_EQ((check_features<S, 4>(same, no_separation)),
            Status::ok);  // three distinct points span the plane
  Features<S, 4> all_same = Features<S, 4>::Constant(S(0.1));
  EXPECT_EQ((check_features<S, 4>(all_same, no_separation)),
            Status::collinear_points);  // λ_max = 0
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
  static_assert(
      noexcept(any_pair_closer<S, 32>(std::declval<const PointCoordinates<S, 32>&>(), S(1))));
  static_assert(
      noexcept(points_are_collinear<S, 32>(std::declval<const PointCoordinates<S, 32>&>(), S(1))));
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
