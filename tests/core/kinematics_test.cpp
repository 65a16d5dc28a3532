// Differential-drive kinematics against the paper's §II-A written out by hand, the closed-form
// circle, and numerical derivatives of the odometry.
#include <cmath>

#include <ibvs/kinematics.hpp>

#include "test_support.hpp"

namespace ibvs::test {
namespace {

template <class S> class Kinematics : public ::testing::Test {};
TYPED_TEST_SUITE(Kinematics, Scalars);

TYPED_TEST(Kinematics, TMatchesEquation9) {
  using S = TypeParam;
  const DiffDrive<S> robot{S(0.035), S(0.24)};
  const Mat2<S> t = robot.T();
  EXPECT_EQ(t(0, 0), S(0.035) / S(2));
  EXPECT_EQ(t(0, 1), S(0.035) / S(2));
  EXPECT_EQ(t(1, 0), S(0.035) / S(0.24));
  EXPECT_EQ(t(1, 1), -S(0.035) / S(0.24));
  EXPECT_TRUE(near(robot.T_inverse() * t, Mat2<S>::Identity(), tolerance<S>()));
}

TYPED_TEST(Kinematics, WheelSpeedsToUnicycleFollowsEquations5And8) {
  using S = TypeParam;
  const S r = S(0.03), L = S(0.2);
  const DiffDrive<S> robot{r, L};
  const S wr = S(3.5), wl = S(-1.25);
  const Vec2<S> u = robot.unicycle_from_wheels({wr, wl});
  EXPECT_NEAR(u(0), (wr * r + wl * r) / S(2), tolerance<S>());  // eq 5
  EXPECT_NEAR(u(1), (wr * r - wl * r) / L, tolerance<S>());     // eq 8
  EXPECT_TRUE(near(robot.wheels_from_unicycle(u(0), u(1)), Vec2<S>(wr, wl), tolerance<S>()));
}

TYPED_TEST(Kinematics, TurningRadiusOfEquation7) {
  using S = TypeParam;
  const DiffDrive<S> robot{S(0.03), S(0.2)};
  const S wr = S(4), wl = S(2);
  const Vec2<S> u = robot.unicycle_from_wheels({wr, wl});
  const S vr = wr * robot.wheel_radius, vl = wl * robot.wheel_radius;
  const S R = robot.wheel_separation / S(2) * (vl + vr) / (vr - vl);            // eq 7
  EXPECT_NEAR(u(0), u(1) * R, tolerance<S>());                                  // eq 3
  EXPECT_NEAR(u(1) * (R + robot.wheel_separation / S(2)), vr, tolerance<S>());  // eq 1
  EXPECT_NEAR(u(1) * (R - robot.wheel_separation / S(2)), vl, tolerance<S>());  // eq 2
}

TYPED_TEST(Kinematics, HAndJMatchEquations14To17) {
  using S = TypeParam;
  const DiffDrive<S> robot{S(0.03), S(0.2)};
  const S theta = S(0.7);
  const Eigen::Matrix<S, 6, 2> h = DiffDrive<S>::H(theta);
  Eigen::Matrix<S, 6, 2> expected = Eigen::Matrix<S, 6, 2>::Zero();
  expected(0, 0) = std::cos(theta);
  expected(1, 0) = std::sin(theta);
  expected(5, 1) = S(1);
  EXPECT_TRUE(near(h, expected, tolerance<S>()));
  EXPECT_TRUE(near(robot.J(theta), expected * robot.T(), tolerance<S>()));
  EXPECT_TRUE(near(robot.body_jacobian(), DiffDrive<S>::H(S(0)) * robot.T(), tolerance<S>()));
  // In its own frame the robot only moves along x and turns about z.
  const Twist<S> body = robot.body_jacobian() * WheelSpeeds<S>(S(2), S(1));
  EXPECT_EQ(body(1), S(0));
  EXPECT_EQ(body(2), S(0));
  EXPECT_EQ(body(3), S(0));
  EXPECT_EQ(body(4), S(0));
}

template <class S> Pose2<S> circle_end(const Pose2<S>& p, S v, S w, S t) {
  const S R = v / w;  // centre on the left of the heading for w > 0
  const S cx = p.x - R * std::sin(p.theta), cy = p.y + R * std::cos(p.theta);
  const S th = p.theta + w * t;
  return {cx + R * std::sin(th), cy - R * std::cos(th), th};
}

TYPED_TEST(Kinematics, OdometryFollowsTheCircleExactlyWhateverTheStep) {
  using S = TypeParam;
  const Pose2<S> start{S(0.3), S(-0.2), S(0.4)};
  const S v = S(0.25), w = S(0.8), t = S(3);
  const Pose2<S> truth = circle_end(start, v, w, t);
  for (int steps : {1, 7, 300}) {
    Pose2<S> p = start;
    for (int i = 0; i < steps; ++i) p = odometry_step(p, v, w, t / S(steps));
    const S tol = S(steps) * S(10) * tolerance<S>();
    EXPECT_NEAR(p.x, truth.x, tol) << steps;
    EXPECT_NEAR(p.y, truth.y, tol) << steps;
    EXPECT_NEAR(p.theta, truth.theta, tol) << steps;
  }
}

TYPED_TEST(Kinematics, OdometryIsContinuousThroughTinyTurns) {
  using S = TypeParam;
  const Pose2<S> start{S(0), S(0), S(1)};
  const Pose2<S> straight = odometry_step(start, S(0.5), S(0), S(2));
  EXPECT_NEAR(straight.x, S(2) * S(0.5) * std::cos(S(1)), tolerance<S>());
  EXPECT_NEAR(straight.y, S(2) * S(0.5) * std::sin(S(1)), tolerance<S>());
  // Either side of the series threshold of sinc, and far below it.
  for (S w : {S(1e-12), S(1e-6), S(1e-4), S(1e-3), S(2e-2)}) {
    const Pose2<S> p = odometry_step(start, S(0.5), w, S(2));
    const Pose2<S> exact = circle_end(start, S(0.5), w, S(2));
    const S tol = w > S(1e-4) ? S(20) * tolerance<S>() : S(4) * tolerance<S>();
    if (w > S(1e-4)) {  // the closed form itself loses precision below
      EXPECT_NEAR(p.x, exact.x, tol) << w;
      EXPECT_NEAR(p.y, exact.y, tol) << w;
    }
    EXPECT_NEAR(p.x, straight.x, S(2) * w + tol) << w;
    EXPECT_NEAR(p.y, straight.y, S(2) * w + tol) << w;
  }
}

TYPED_TEST(Kinematics, JacobiansAreTheDerivativeOfOdometry) {
  using S = TypeParam;
  const DiffDrive<S> robot{S(0.03), S(0.2)};
  const WheelSpeeds<S> wheels(S(5), S(3));
  const Vec2<S> u = robot.unicycle_from_wheels(wheels);
  const S dt = sizeof(S) == 4 ? S(1e-3) : S(1e-6);
  for (S theta : {S(0), S(0.9), S(-2.5)}) {
    const Pose2<S> p{S(1), S(2), theta};
    const Pose2<S> ahead = odometry_step(p, u(0), u(1), dt);
    const Pose2<S> behind = odometry_step(p, u(0), u(1), -dt);
    const Vec3<S> rate((ahead.x - behind.x) / (S(2) * dt), (ahead.y - behind.y) / (S(2) * dt),
                       (ahead.theta - behind.theta) / (S(2) * dt));
    const Twist<S> model = robot.J(theta) * wheels;
    const S tol = sizeof(S) == 4 ? S(2e-3) : S(1e-8);
    EXPECT_NEAR(rate(0), model(0), tol);
    EXPECT_NEAR(rate(1), model(1), tol);
    EXPECT_NEAR(rate(2), model(5), tol);
    if (theta == S(0)) {
      const Twist<S> body = robot.body_jacobian() * wheels;
      EXPECT_NEAR(rate(0), body(0), tol);
      EXPECT_NEAR(rate(1), body(1), tol);
      EXPECT_NEAR(rate(2), body(5), tol);
    }
  }
}

TEST(KinematicsProperty, UnicycleRoundTripOverRandomRobots) {
  EXPECT_TRUE(rc::check("wheels → (v, ω) → wheels is the identity", [] {
    const double r = *real(0.005, 0.5), L = *real(0.05, 2.0);
    const double wr = *real(-50, 50), wl = *real(-50, 50);
    const DiffDrive<double> robot{r, L};
    const Vec2<double> u = robot.unicycle_from_wheels({wr, wl});
    const Vec2<double> back = robot.wheels_from_unicycle(u(0), u(1));
    RC_ASSERT(near(back, Vec2<double>(wr, wl), 1e-10));
    const DiffDrive<float> robot_f = robot.cast<float>();
    const Vec2<float> uf = robot_f.unicycle_from_wheels({float(wr), float(wl)});
    RC_ASSERT(near(uf, u, 1e-5));
  }));
}

}  // namespace
}  // namespace ibvs::test
