// Gain, wheel limits and the Lyapunov monitor on constructed inputs.
#include <cmath>
#include <limits>

#include <ibvs/gain.hpp>
#include <ibvs/ibvs_law.hpp>
#include <ibvs/limits.hpp>
#include <ibvs/monitor.hpp>

#include "test_support.hpp"

namespace ibvs::test {
namespace {

template <class S> class ControlParts : public ::testing::Test {};
TYPED_TEST_SUITE(ControlParts, Scalars);

// ---- gain ----

TYPED_TEST(ControlParts, ConstantGainIsConstant) {
  using S = TypeParam;
  const Gain<S> g = Gain<S>::constant(S(0.4));
  EXPECT_TRUE(g.is_constant());
  for (S x : {S(0), S(0.1), S(100)}) EXPECT_EQ(g(x), S(0.4));
}

TYPED_TEST(ControlParts, AdaptiveGainHasItsEndsAndSlope) {
  using S = TypeParam;
  const Gain<S> g = Gain<S>::adaptive(S(4), S(0.4), S(30));
  EXPECT_NEAR(g(S(0)), S(4), tolerance<S>());
  EXPECT_NEAR(g(S(10)), S(0.4), S(1e-4));
  const S h = sizeof(S) == 4 ? S(1e-3) : S(1e-7);
  EXPECT_NEAR((g(h) - g(S(0))) / h, S(-30), sizeof(S) == 4 ? S(0.5) : S(1e-4));  // dλ/dx(0) = −λ'0
  for (S x = S(0); x < S(1); x += S(0.01)) EXPECT_GE(g(x), g(x + S(0.01)));      // monotone
  EXPECT_FALSE(Gain<S>::constant(std::numeric_limits<S>::quiet_NaN()).valid());
  EXPECT_FALSE(Gain<S>::adaptive(S(1), S(-1), S(1)).valid());
  // λ0 < λ∞ with a slope: the formula falls below zero instead of rising to λ∞.
  const Gain<S> rising = Gain<S>::adaptive(S(0.1), S(1), S(1));
  EXPECT_LT(rising(S(5)), S(0));
  EXPECT_FALSE(rising.valid());
  EXPECT_TRUE(Gain<S>::adaptive(S(0.1), S(1), S(0)).valid()) << "no slope: the constant λ0";
  EXPECT_TRUE(rc::check("a valid gain stays between λ∞ and λ0", [] {
    const S a = S(*real(0, 5)), b = S(*real(0, 5)), slope = S(*real(0, 50));
    const Gain<S> falling = Gain<S>::adaptive(std::max(a, b), std::min(a, b), slope);
    RC_ASSERT(falling.valid());
    const S x = S(*real(0, 100));
    RC_ASSERT(falling(x) >= std::min(a, b) * (S(1) - tolerance<S>()) - tolerance<S>());
    RC_ASSERT(falling(x) <= std::max(a, b) * (S(1) + tolerance<S>()) + tolerance<S>());
  }));
}

// ---- limits ----

TYPED_TEST(ControlParts, SpeedLimitScalesBothWheels) {
  using S = TypeParam;
  WheelLimits<S> limits;
  limits.max_speed = S(2);
  const WheelSpeeds<S> out = limits.apply({S(8), S(-4)}, WheelSpeeds<S>::Zero(), S(0.1));
  EXPECT_TRUE(near(out, WheelSpeeds<S>(S(2), S(-1)), tolerance<S>()));
  EXPECT_TRUE(near(limits.apply({S(1), S(0.5)}, WheelSpeeds<S>::Zero(), S(0.1)),
                   WheelSpeeds<S>(S(1), S(0.5)), tolerance<S>()));
  EXPECT_FALSE((WheelLimits<S>{S(0), S(1)}.valid()));
}

TYPED_TEST(ControlParts, AccelerationLimitWhenTheCurvatureCannotBeKept) {
  using S = TypeParam;
  WheelLimits<S> limits;
  limits.max_acceleration = S(1);  // 0.1 rad/s per 0.1 s step
  // Spinning in place, asked to drive straight: no single factor works; the change is scaled.
  const WheelSpeeds<S> out = limits.apply({S(1), S(1)}, {S(0.5), S(-0.5)}, S(0.1));
  EXPECT_LE((out - WheelSpeeds<S>(S(0.5), S(-0.5))).cwiseAbs().maxCoeff(), S(0.1) + tolerance<S>());
  EXPECT_GT(out(1), S(-0.5));  // moving towards the wanted command
}

TEST(ControlPartsProperty, LimitsNeverExceedTheirBoundsAndKeepCurvatureWhenTheyCan) {
  EXPECT_TRUE(rc::check("random wanted and previous commands", [] {
    const double max_speed = *real(0.1, 20), max_acc = *real(0.1, 100), dt = *real(0.001, 0.2);
    const WheelSpeeds<double> wanted = *vector_in<2>(-50, 50);
    WheelSpeeds<double> previous = *vector_in<2>(-1, 1) * max_speed;
    const bool same_line = *rc::gen::arbitrary<bool>();
    if (same_line)
      previous = wanted.normalized() * *real(0, max_speed);  // reachable with one factor
    for (int variant = 0; variant < 2; ++variant) {
      WheelLimits<double> limits{max_speed, max_acc};
      const WheelSpeeds<double> out = limits.apply(wanted, previous, dt);
      RC_ASSERT(out.allFinite());
      RC_ASSERT(out.cwiseAbs().maxCoeff() <= max_speed * (1 + 1e-12));
      RC_ASSERT((out - previous).cwiseAbs().maxCoeff() <= max_acc * dt * (1 + 1e-9) + 1e-12);
      if (same_line)
        RC_ASSERT(std::abs(out(0) * wanted(1) - out(1) * wanted(0)) <= 1e-9 * wanted.squaredNorm());
      // float gives the same within its precision
      WheelLimits<float> lf{float(max_speed), float(max_acc)};
      const WheelSpeeds<float> of =
          lf.apply(wanted.cast<float>(), previous.cast<float>(), float(dt));
      RC_ASSERT(of.cwiseAbs().maxCoeff() <= float(max_speed) * (1 + 1e-5f));
      RC_ASSERT((of - previous.cast<float>()).cwiseAbs().maxCoeff() <=
                float(max_acc * dt) * (1 + 1e-4f) + 1e-5f);
    }
  }));
}

// ---- monitor (eq 38-39) ----

template <class S> Convergence run(LyapunovMonitor<S>& m, int steps, S (*V)(int)) {
  Convergence c = Convergence::converging;
  for (int k = 0; k < steps; ++k) c = m.update(V(k), S(1) / S(30));
  return c;
}

// A program reads its options in double and runs the loop in LoopScalar: cast() keeps every field.
TYPED_TEST(ControlParts, LawOptionsCastKeepsEveryField) {
  using S = TypeParam;
  LawOptions<double> d;
  d.interaction = InteractionModel::mean;
  d.inversion = Inversion::factored;
  d.gain = Gain<double>::adaptive(2.0, 0.25, 7.5);
  d.limits = {10.5, 40.25};
  d.period = 0.0625;
  d.smooth_start = 3.5;
  d.rank_threshold = 1e-5;
  d.feature_check = {9.5, 2.5e-4, 4e-3};
  const LawOptions<S> o = d.cast<S>();
  EXPECT_EQ(o.interaction, InteractionModel::mean);
  EXPECT_EQ(o.inversion, Inversion::factored);
  EXPECT_EQ(o.gain.at_zero, S(2.0));
  EXPECT_EQ(o.gain.at_infinity, S(0.25));
  EXPECT_EQ(o.gain.slope_at_zero, S(7.5));
  EXPECT_EQ(o.limits.max_speed, S(10.5));
  EXPECT_EQ(o.limits.max_acceleration, S(40.25));
  EXPECT_EQ(o.period, S(0.0625));
  EXPECT_EQ(o.smooth_start, S(3.5));
  EXPECT_EQ(o.rank_threshold, S(1e-5));
  EXPECT_EQ(o.feature_check.max_coordinate, S(9.5));
  EXPECT_EQ(o.feature_check.min_separation, S(2.5e-4));
  EXPECT_EQ(o.feature_check.collinearity_tolerance, S(4e-3));
}

TYPED_TEST(ControlParts, MonitorNamesEachRegime) {
  using S = TypeParam;
  MonitorOptions<S> o;
  o.tolerance = S(1e-3);
  o.window = 30;
  {
    LyapunovMonitor<S> m(o);
    EXPECT_EQ(run<S>(m, 60, [](int k) { return S(0.04) * std::exp(-S(k) / S(15)); }),
              Convergence::converging);
    EXPECT_LT(m.rate(), S(0));
    EXPECT_EQ(run<S>(m, 200, [](int k) { return S(0.04) * std::exp(-S(k + 60) / S(15)); }),
              Convergence::converged);
  }
  {
    LyapunovMonitor<S> m(
        o);  // a plateau well above the tolerance: the factored law's local minimum
    EXPECT_EQ(run<S>(m, 90, [](int k) { return S(0.09) + S(1e-5) * std::exp(-S(k)); }),
              Convergence::stalled);
  }
  {
    LyapunovMonitor<S> m(o);
    EXPECT_EQ(run<S>(m, 61, [](int k) { return S(0.01) * std::exp(S(k) / S(20)); }),
              Convergence::diverging);
  }
  {
    LyapunovMonitor<S> m(o);
    EXPECT_EQ(m.update(std::numeric_limits<S>::quiet_NaN(), S(0.1)), Convergence::diverging);
  }
  {
    LyapunovMonitor<S> m(o);  // V̇ of eq 39 from the last two values
    m.update(S(1), S(0.5));
    m.update(S(0.5), S(0.5));
    EXPECT_NEAR(m.rate(), S(-1), tolerance<S>());
    EXPECT_EQ(m.value(), S(0.5));
  }
}

}  // namespace
}  // namespace ibvs::test
