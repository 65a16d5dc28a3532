// Lens distortion (lens_distortion.hpp) as math: the models' equations by hand, the Jacobian
// against finite differences, undistort() ∘ distort() = identity over random lenses and points
// for float and double, and named statuses where the model has no inverse.
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <ibvs/lens_distortion.hpp>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace {

using namespace ibvs;
using ibvs::test::Scalars;

template <class S> class Lens : public ::testing::Test {};
TYPED_TEST_SUITE(Lens, Scalars);

template <class S> LensDistortion<S> brown(double k1, double k2, double p1, double p2, double k3) {
  return {DistortionModel::brown_conrady, {S(k1), S(k2), S(p1), S(p2), S(k3)}};
}
template <class S> LensDistortion<S> fisheye(double k1, double k2, double k3, double k4) {
  return {DistortionModel::equidistant, {S(k1), S(k2), S(k3), S(k4), S(0)}};
}

/// Inverse accuracy of undistort() in normalized units.
template <class S> constexpr double inverse_tolerance() {
  return std::is_same_v<S, float> ? 5e-6 : 1e-11;
}

TYPED_TEST(Lens, BrownConradyIsTheEquationByHand) {
  using S = TypeParam;
  const auto lens = brown<S>(-0.3, 0.1, 0.001, -0.002, 0.01);
  const double x = 0.3, y = -0.2, r2 = 0.13;
  const double radial = 1 - 0.3 * r2 + 0.1 * r2 * r2 + 0.01 * r2 * r2 * r2;
  const Vec2<double> expected(x * radial + 2 * 0.001 * x * y + -0.002 * (r2 + 2 * x * x),
                              y * radial + 0.001 * (r2 + 2 * y * y) + 2 * -0.002 * x * y);
  EXPECT_TRUE(test::near(lens.distort(Vec2<S>(S(x), S(y))), expected, test::tolerance<S>()));
}

TYPED_TEST(Lens, EquidistantIsTheEquationByHand) {
  using S = TypeParam;
  const auto lens = fisheye<S>(0.05, -0.01, 0.002, -0.0005);
  const double x = 0.8, y = 0.6, r = 1.0, t = std::atan(r);
  const double td = t * (1 + 0.05 * t * t - 0.01 * std::pow(t, 4) + 0.002 * std::pow(t, 6) -
                         0.0005 * std::pow(t, 8));
  EXPECT_TRUE(test::near(lens.distort(Vec2<S>(S(x), S(y))), Vec2<double>(x * td / r, y * td / r),
                         test::tolerance<S>()));
  EXPECT_EQ(lens.distort(Vec2<S>::Zero()), Vec2<S>::Zero()) << "the optical axis stays";
}

TYPED_TEST(Lens, NoDistortionIsTheIdentity) {
  using S = TypeParam;
  const LensDistortion<S> none;
  const Vec2<S> p(S(0.4), S(-0.7));
  EXPECT_EQ(none.distort(p), p);
  const Undistorted<S> u = none.undistort(p);
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u.point, p);
  EXPECT_TRUE(brown<S>(0, 0, 0, 0, 0).undistort(p).ok());
  EXPECT_TRUE(test::near(brown<S>(0, 0, 0, 0, 0).undistort(p).point, p, 1e-6));
}

TYPED_TEST(Lens, BrownConradyJacobianMatchesFiniteDifferences) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check([] {
    const auto lens =
        brown<double>(*test::real(-0.5, 0.3), *test::real(-0.2, 0.2), *test::real(-0.01, 0.01),
                      *test::real(-0.01, 0.01), *test::real(-0.05, 0.05));
    const Vec2<double> p = *test::vector_in<2>(-0.6, 0.6);
    Mat2<double> numeric;
    const double h = 1e-6;
    for (int j = 0; j < 2; ++j) {
      const Vec2<double> dp = Vec2<double>::Unit(j) * h;
      numeric.col(j) = (lens.distort(p + dp) - lens.distort(p - dp)) / (2 * h);
    }
    RC_ASSERT(test::near(lens.brown_conrady_jacobian(p), numeric, 1e-7));
    // The same Jacobian in S.
    const auto lens_s = lens.template cast<S>();
    RC_ASSERT(test::near(lens_s.brown_conrady_jacobian(p.cast<S>()), numeric,
                         100 * test::tolerance<S>()));
  }));
}

// Webcam-like lenses over the whole image of a 640×480, f = 600 px camera (|x| ≤ 0.54,
// |y| ≤ 0.4), where these models are one-to-one.
TYPED_TEST(Lens, BrownConradyUndistortInvertsDistort) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check([] {
    const auto lens =
        brown<S>(*test::real(-0.4, 0.3), *test::real(-0.1, 0.1), *test::real(-0.005, 0.005),
                 *test::real(-0.005, 0.005), *test::real(-0.02, 0.02));
    const Vec2<S> p(S(*test::real(-0.54, 0.54)), S(*test::real(-0.4, 0.4)));
    const Undistorted<S> u = lens.undistort(lens.distort(p));
    RC_ASSERT(u.ok());
    RC_ASSERT(test::near(u.point, p, inverse_tolerance<S>()));
  }));
}

TYPED_TEST(Lens, EquidistantUndistortInvertsDistortUpTo80Degrees) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check([] {
    const auto lens = fisheye<S>(*test::real(-0.05, 0.1), *test::real(-0.02, 0.02),
                                 *test::real(-0.005, 0.005), *test::real(-0.001, 0.001));
    const double angle = *test::real(0.0, 80.0) * M_PI / 180, phi = *test::real(-M_PI, M_PI);
    const double r = std::tan(angle);
    const Vec2<S> p(S(r * std::cos(phi)), S(r * std::sin(phi)));
    const Undistorted<S> u = lens.undistort(lens.distort(p));
    RC_ASSERT(u.ok());
    // tan θ magnifies an error in θ by 1/cos²θ (33× at 80°).
    RC_ASSERT(test::near(u.point, p, inverse_tolerance<S>() * (1 + r * r)));
  }));
}

TYPED_TEST(Lens, NonFinitePointsAndFoldsAreNamed) {
  using S = TypeParam;
  const auto lens = brown<S>(-0.4, 0, 0, 0, 0);
  EXPECT_EQ(lens.undistort(Vec2<S>(S(NAN), S(0))).status, UndistortStatus::invalid_point);
  EXPECT_EQ(lens.undistort(Vec2<S>(S(INFINITY), S(0))).status, UndistortStatus::invalid_point);
  // r (1 − 0.4 r²) is largest at r = 0.913, where it is 0.609: a distorted radius beyond that is
  // the image of no point.
  const Undistorted<S> beyond = lens.undistort(Vec2<S>(S(0.65), S(0)));
  EXPECT_EQ(beyond.status, UndistortStatus::not_converged);
  EXPECT_EQ(beyond.point, Vec2<S>::Zero());
  const Undistorted<S> inside = lens.undistort(Vec2<S>(S(0.55), S(0)));
  ASSERT_TRUE(inside.ok());
  EXPECT_LT(inside.point.x(), S(0.913)) << "the inverse on the unfolded side";
}

TYPED_TEST(Lens, ValidityNamesBadCoefficients) {
  using S = TypeParam;
  EXPECT_TRUE(LensDistortion<S>{}.valid());
  EXPECT_TRUE(brown<S>(-0.3, 0.1, 0, 0, 0.01).valid());
  EXPECT_FALSE(brown<S>(NAN, 0, 0, 0, 0).valid());
  EXPECT_FALSE((LensDistortion<S>{DistortionModel::none, {S(0.1)}}.valid()));
  EXPECT_FALSE((LensDistortion<S>{DistortionModel::equidistant, {0, 0, 0, 0, S(0.1)}}.valid()));
}

TYPED_TEST(Lens, FeaturesAreUndistortedThenNormalized) {
  using S = TypeParam;
  const Intrinsics<S> K{S(600), S(610), S(320), S(240)};
  const auto lens = brown<S>(-0.25, 0.05, 0.001, 0.0005, 0);
  Features<S, 4> ideal, pixels;
  ideal << S(-0.3), S(-0.2), S(0.3), S(-0.2), S(0.3), S(0.2), S(-0.3), S(0.2);
  for (int i = 0; i < 4; ++i)
    pixels.template segment<2>(2 * i) = K.pixel(lens.distort(ideal.template segment<2>(2 * i)));
  Features<S, 4> out;
  ASSERT_EQ((undistorted_features<S, 4>(pixels, K, lens, out)), UndistortStatus::ok);
  EXPECT_TRUE(test::near(out, ideal, 10 * inverse_tolerance<S>()));
  // Both models, allocation-free as the control path must be.
  const LensDistortion<S> wide = fisheye<S>(0.05, -0.01, 0, 0);
  Features<S, 4> wide_out;
  UndistortStatus brown_status = UndistortStatus::invalid_point, wide_status = brown_status;
  {
    ibvs::test::AllocationCounter counter;
    brown_status = undistorted_features<S, 4>(pixels, K, lens, out);
    wide_status = undistorted_features<S, 4>(pixels, K, wide, wide_out);
    EXPECT_EQ(counter.count(), 0u);
  }
  EXPECT_EQ(brown_status, UndistortStatus::ok);
  EXPECT_EQ(wide_status, UndistortStatus::ok);
  pixels(5) = S(NAN);
  EXPECT_EQ((undistorted_features<S, 4>(pixels, K, lens, out)), UndistortStatus::invalid_point);
  EXPECT_EQ(out, (Features<S, 4>::Zero()));
}

}  // namespace
