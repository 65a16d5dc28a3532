// The pose filter: its prediction is the odometry of eq 11-13, a fused measurement sharpens the
// estimate, the gates reject what the prediction cannot explain, and over a simulated drive the
// normalized estimation error stays within its chi-square bounds.
#include <cmath>
#include <limits>
#include <ibvs/pose/pose_filter.hpp>
#include <ibvs/sim/target.hpp>
#include <random>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using pose::PlanarPoseEstimate;
using pose::PoseFilter;
using pose::PoseUpdate;

template <class S> PlanarPoseEstimate<S> measurement(const Pose2<S>& p, S sigma) {
  PlanarPoseEstimate<S> m;
  m.pose = p;
  m.covariance = Mat3<S>::Identity() * sigma * sigma;
  m.rms = S(0.1);
  m.status = Status::ok;
  return m;
}

// A measurement that started or was fused is in the state; a rejected one is not.
static_assert(pose::measurement_used(PoseUpdate::started));
static_assert(pose::measurement_used(PoseUpdate::accepted));
static_assert(!pose::measurement_used(PoseUpdate::rejected_fit));
static_assert(!pose::measurement_used(PoseUpdate::rejected_innovation));

template <class S> class PoseFilterTest : public ::testing::Test {};
TYPED_TEST_SUITE(PoseFilterTest, Scalars);

// The heading difference is wrapped: headings either side of ±π are close, and the
// Mahalanobis² of a difference d under Σ = diag(σ²) is Σ dᵢ²/σᵢ², +∞ under a NaN or an
// indefinite covariance.
TYPED_TEST(PoseFilterTest, PoseDifferenceWrapsTheHeading) {
  using S = TypeParam;
  const S pi = S(3.14159265358979);
  const Pose2<S> a{S(1), S(2), pi - S(0.1)};
  const Pose2<S> b{S(0.5), S(2.5), -pi + S(0.1)};
  const Vec3<S> d = pose::pose_difference(a, b);
  EXPECT_NEAR(d(0), S(0.5), tolerance<S>());
  EXPECT_NEAR(d(1), S(-0.5), tolerance<S>());
  EXPECT_NEAR(d(2), S(-0.2), S(100) * tolerance<S>());
  const Mat3<S> sigma = Vec3<S>(S(0.25), S(1), S(0.04)).asDiagonal();
  EXPECT_NEAR(pose::mahalanobis_squared(a, b, sigma), S(1 + 0.25 + 1), S(100) * tolerance<S>());
  Mat3<S> bad = sigma;
  bad(1, 1) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(pose::mahalanobis_squared(a, b, bad), std::numeric_limits<S>::infinity());
  bad = -sigma;
  EXPECT_EQ(pose::mahalanobis_squared(a, b, bad), std::numeric_limits<S>::infinity());
}

TYPED_TEST(PoseFilterTest, PredictionIsTheOdometryArc) {
  using S = TypeParam;
  const DiffDrive<S> robot{S(0.03), S(0.2)};
  PoseFilter<S> f(robot);
  EXPECT_EQ(f.update(measurement<S>({S(-1), S(0.2), S(0.1)}, S(0.01))), PoseUpdate::started);
  const WheelSpeeds<S> w(S(5), S(3));
  const Vec2<S> u = robot.unicycle_from_wheels(w);
  const Pose2<S> expected = odometry_step<S>({S(-1), S(0.2), S(0.1)}, u(0), u(1), S(0.5));
  const Mat3<S> before = f.covariance();
  f.predict(w, S(0.5));
  EXPECT_NEAR(f.pose().x, expected.x, tolerance<S>());
  EXPECT_NEAR(f.pose().y, expected.y, tolerance<S>());
  EXPECT_NEAR(f.pose().theta, expected.theta, tolerance<S>());
  // Driving adds uncertainty in every direction.
  EXPECT_GT(f.covariance().determinant(), before.determinant());
  EXPECT_GT(f.covariance().trace(), before.trace());
}

// A robot commanded to stand still stays where it is: no uncertainty is added, and n frames
// seen at rest average to the variance of one over n.
TYPED_TEST(PoseFilterTest, StandingStillAddsNoUncertaintySoFramesAverageDown) {
  using S = TypeParam;
  PoseFilter<S> f({S(0.03), S(0.2)});
  ASSERT_EQ(f.update(measurement<S>({S(-1), S(0.2), S(0.1)}, S(0.01))), PoseUpdate::started);
  const Mat3<S> one = f.covariance();
  f.predict(WheelSpeeds<S>::Zero(), S(0.5));
  EXPECT_TRUE(f.covariance() == one);
  EXPECT_EQ(f.pose().x, S(-1));
  for (int i = 1; i < 10; ++i) {
    f.predict(WheelSpeeds<S>::Zero(), S(1) / S(30));
    ASSERT_EQ(f.update(measurement<S>({S(-1), S(0.2), S(0.1)}, S(0.01))), PoseUpdate::accepted);
  }
  // σ² = 1e-4 each: ten frames give 1e-5.
  EXPECT_TRUE(near((f.covariance() * S(1e5)).eval(), Mat3<S>::Identity().eval(),
                   sizeof(S) == 4 ? 1e-4 : 1e-12));
  // One wheel turning, however slowly: its noise floor applies. With the default floor (0.1 rad/s
  // against 0.5·1e-3 from the speed) the covariance grows ~4e4 times more than with a 1e-6 floor.
  const Pose2<S> at = f.pose();
  const Mat3<S> rested = f.covariance();
  const auto growth = [&](S floor) {
    pose::PoseFilterOptions<S> o;
    o.wheel_noise_floor = floor;
    PoseFilter<S> g({S(0.03), S(0.2)}, o);
    PlanarPoseEstimate<S> m = measurement<S>(at, S(0.01));
    m.covariance = rested;
    EXPECT_EQ(g.update(m), PoseUpdate::started);
    g.predict(WheelSpeeds<S>(S(0), S(1e-3)), S(0.5));
    return g.covariance().trace() - rested.trace();
  };
  EXPECT_GT(growth(pose::PoseFilterOptions<S>{}.wheel_noise_floor), S(1000) * growth(S(1e-6)));
  EXPECT_GT(growth(S(1e-6)), S(0));
}

TYPED_TEST(PoseFilterTest, FusionSharpensAndGatesReject) {
  using S = TypeParam;
  PoseFilter<S> f({S(0.03), S(0.2)});
  EXPECT_FALSE(f.started());
  f.predict(WheelSpeeds<S>(S(1), S(1)), S(0.1));  // nothing to predict yet
  EXPECT_FALSE(f.started());
  EXPECT_EQ(f.update(measurement<S>({S(0), S(0), S(0)}, S(0.01))), PoseUpdate::started);
  EXPECT_EQ(f.update(measurement<S>({S(0.005), S(0), S(0)}, S(0.01))), PoseUpdate::accepted);
  // Two equal measurements halve the variance.
  EXPECT_NEAR(f.covariance()(0, 0), S(0.5e-4), S(1e-6));
  EXPECT_NEAR(f.pose().x, S(0.0025), S(1e-5));
  // 30 σ away: the innovation gate.
  EXPECT_EQ(f.update(measurement<S>({S(0.3), S(0), S(0)}, S(0.01))),
            PoseUpdate::rejected_innovation);
  EXPECT_NEAR(f.pose().x, S(0.0025), S(1e-5));
  // A fit that failed or fits badly: the reprojection gate.
  auto bad = measurement<S>({S(0), S(0), S(0)}, S(0.01));
  bad.status = Status::layout_mismatch;
  EXPECT_EQ(f.update(bad), PoseUpdate::rejected_fit);
  bad.status = Status::ok;
  bad.rms = S(5);
  EXPECT_EQ(f.update(bad), PoseUpdate::rejected_fit);
  bad.rms = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(f.update(bad), PoseUpdate::rejected_fit);
  EXPECT_EQ(f.rejections_in_a_row(), 4);
}

TYPED_TEST(PoseFilterTest, RestartsAfterTooManyRejections) {
  using S = TypeParam;
  pose::PoseFilterOptions<S> o;
  o.restart_after = 5;
  PoseFilter<S> f({S(0.03), S(0.2)}, o);
  ASSERT_EQ(f.update(measurement<S>({S(0), S(0), S(0)}, S(0.01))), PoseUpdate::started);
  // The robot was carried away: every frame is far from the prediction.
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(f.update(measurement<S>({S(1), S(0.5), S(0.3)}, S(0.01))),
              PoseUpdate::rejected_innovation);
  EXPECT_EQ(f.update(measurement<S>({S(1), S(0.5), S(0.3)}, S(0.01))), PoseUpdate::started);
  EXPECT_NEAR(f.pose().x, S(1), tolerance<S>());
}

TYPED_TEST(PoseFilterTest, BadConfigurationNeverStarts) {
  using S = TypeParam;
  EXPECT_EQ(PoseFilter<S>({S(0), S(0.2)}).configuration_problem(), Status::invalid_robot);
  pose::PoseFilterOptions<S> o;
  o.innovation_gate = std::numeric_limits<S>::quiet_NaN();
  PoseFilter<S> f({S(0.03), S(0.2)}, o);
  EXPECT_EQ(f.configuration_problem(), Status::invalid_filter_options);
  EXPECT_EQ(f.update(measurement<S>({S(0), S(0), S(0)}, S(0.01))), PoseUpdate::rejected_fit);
  EXPECT_FALSE(f.started());
}

/// A robot drives an arc with noisy wheels (the filter's own noise model) and sees its pose
/// through a measurement of known covariance every frame. The normalized estimation error
/// ε = (x̂ − x)ᵀP⁻¹(x̂ − x), averaged over 50 runs at each of 200 frames, must stay inside the
/// two-sided 99 % interval of χ²(150)/50: [2.28, 3.79].
TYPED_TEST(PoseFilterTest, NormalizedErrorStaysWithinChiSquareBounds) {
  using S = TypeParam;
  const DiffDrive<double> robot{0.03, 0.2};
  pose::PoseFilterOptions<S> o;
  const double dt = 1.0 / 30, sigma_xy = 0.01, sigma_theta = 0.01;
  std::vector<double> mean_nees(200, 0.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (int run = 0; run < 50; ++run) {
    PoseFilter<S> f(robot.cast<S>(), o);
    Pose2<double> truth{-1, 0.2, 0.1};
    for (int k = 0; k < 200; ++k) {
      const WheelSpeeds<double> cmd(4 + 2 * std::sin(0.05 * k), 4 - 2 * std::sin(0.05 * k));
      if (k > 0) {
        // The wheels do the command with the noise the filter assumes.
        WheelSpeeds<double> actual = cmd;
        for (int i = 0; i < 2; ++i)
          actual(i) +=
              n(rng) * (double(o.wheel_noise) * std::abs(cmd(i)) + double(o.wheel_noise_floor));
        const Vec2<double> u = robot.unicycle_from_wheels(actual);
        truth = odometry_step<double>(truth, u(0), u(1), dt);
        f.predict(cmd.cast<S>(), S(dt));
      }
      PlanarPoseEstimate<S> m;
      m.pose = {S(truth.x + sigma_xy * n(rng)), S(truth.y + sigma_xy * n(rng)),
                S(truth.theta + sigma_theta * n(rng))};
      m.covariance =
          Vec3<S>(S(sigma_xy * sigma_xy), S(sigma_xy * sigma_xy), S(sigma_theta * sigma_theta))
              .asDiagonal();
      m.rms = S(0.1);
      m.status = Status::ok;
      EXPECT_NE(f.update(m), PoseUpdate::rejected_fit);
      const Vec3<double> err(double(f.pose().x) - truth.x, double(f.pose().y) - truth.y,
                             wrap_angle<double>(double(f.pose().theta) - truth.theta));
      mean_nees[std::size_t(k)] +=
          err.dot(f.covariance().template cast<double>().inverse() * err) / 50.0;
    }
  }
  int outside = 0;
  for (double e : mean_nees) outside += e < 2.28 || e > 3.79;
  // 1 % of 200 frames may fall outside by chance; allow 3 % for the linearization.
  EXPECT_LE(outside, 6);
}

TYPED_TEST(PoseFilterTest, AllocatesNothing) {
  using S = TypeParam;
  PoseFilter<S> f({S(0.03), S(0.2)});
  const auto m = measurement<S>({S(0), S(0), S(0)}, S(0.01));
  AllocationCounter counter;
  const PoseUpdate first = f.update(m);
  f.predict(WheelSpeeds<S>(S(3), S(2)), S(0.033));
  const PoseUpdate second = f.update(m);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(first, PoseUpdate::started);
  EXPECT_EQ(second, PoseUpdate::accepted);
}

}  // namespace
}  // namespace ibvs::test
