// The law's invariants, one battery over interaction model × inversion × scalar, the way Sophus's
// LieGroupTests and manif's common tester run one set of properties over every group: no command
// at the goal, a command that moves the robot towards it, wheel limits that keep the path's
// curvature, and degenerate images refused with a named status and zero wheels. Every scene is
// random: robot, camera mount, four dots and the pose.
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <ibvs/ibvs.hpp>
#include <string>

#include "test_support.hpp"

namespace ibvs::test {
namespace {

template <class Scalar, InteractionModel M, Inversion I> struct LawCase {
  using S = Scalar;
  static constexpr InteractionModel model = M;
  static constexpr Inversion inversion = I;
};

/// Every interaction model × inversion, for each scalar in Scalars.
template <class Ss> struct LawCasesOver;
template <class... Ss> struct LawCasesOver<::testing::Types<Ss...>> {
  using type = ::testing::Types<LawCase<Ss, InteractionModel::desired, Inversion::joint>...,
                                LawCase<Ss, InteractionModel::desired, Inversion::factored>...,
                                LawCase<Ss, InteractionModel::current, Inversion::joint>...,
                                LawCase<Ss, InteractionModel::current, Inversion::factored>...,
                                LawCase<Ss, InteractionModel::mean, Inversion::joint>...,
                                LawCase<Ss, InteractionModel::mean, Inversion::factored>...>;
};
using LawCases = LawCasesOver<Scalars>::type;

struct LawCaseName {
  template <class C> static std::string GetName(int) {
    const std::string scalar = sizeof(typename C::S) == sizeof(float) ? "float" : "double";
    return scalar + "_" + to_string(C::model) + "_" + to_string(C::inversion);
  }
};

/// A random task in double: a robot, a camera mount (forward, turned by up to 0.1 rad), and four
/// dots around a square 0.8-2 m ahead of the camera at the goal, the robot's pose (0, 0, 0).
struct Scene {
  DiffDrive<double> robot{};
  CameraMount<double> mount{};
  std::array<Vec3<double>, 4> dots{};

  /// Dot i in the camera frame of a robot at `pose`.
  Vec3<double> in_camera(const Pose2<double>& pose, int i) const {
    const Eigen::Matrix3d wRd =
        Eigen::AngleAxisd(pose.theta, Vec3<double>::UnitZ()).toRotationMatrix();
    const Vec3<double> in_robot = wRd.transpose() * (dots[i] - Vec3<double>(pose.x, pose.y, 0));
    return mount.rotation.transpose() * (in_robot - mount.translation);
  }

  Features<double, 4> features(const Pose2<double>& pose) const {
    Features<double, 4> s;
    for (int i = 0; i < 4; ++i) {
      const Vec3<double> p = in_camera(pose, i);
      s.segment<2>(2 * i) = Vec2<double>(p.x() / p.z(), p.y() / p.z());
    }
    return s;
  }

  Depths<double, 4> depths(const Pose2<double>& pose) const {
    Depths<double, 4> z;
    for (int i = 0; i < 4; ++i) z(i) = in_camera(pose, i).z();
    return z;
  }
};

Scene draw_scene() {
  Scene sc;
  sc.robot = {*real(0.02, 0.06), *real(0.12, 0.4)};
  const Vec3<double> at(*real(0, 0.15), *real(-0.03, 0.03), *real(0.1, 0.3));
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(*real(-0.1, 0.1), Vec3<double>::UnitZ()) *
                                Eigen::AngleAxisd(*real(-0.1, 0.1), Vec3<double>::UnitY()))
                                   .toRotationMatrix();
  sc.mount = {turn * CameraMount<double>::forward_looking(at).rotation, at};
  const double distance = *real(0.8, 2.0);
  const double half = *real(0.08, 0.2);
  const double ys[4] = {half, -half, -half, half};
  const double zs[4] = {half, half, -half, -half};
  for (int i = 0; i < 4; ++i) {
    const Vec3<double> jitter = *vector_in<3>(-0.3 * half, 0.3 * half);
    sc.dots[i] = at + Vec3<double>(distance, ys[i], zs[i]) + jitter;
  }
  return sc;
}

/// A pose near the goal that the robot reaches from it along one arc (eq 11-13) of length `d`
/// turning by `turn`: an error the two wheels can remove, with no lateral offset to first order.
Pose2<double> draw_pose_on_an_arc() {
  const double d = *real(-0.02, 0.02);
  const double turn = *real(-0.02, 0.02);
  RC_PRE(std::abs(d) > 0.001 || std::abs(turn) > 0.001);
  return odometry_step<double>(Pose2<double>{}, d, turn, 1.0);
}

/// Any pose near the goal, lateral offsets included.
Pose2<double> draw_pose_near_the_goal() {
  return {*real(-0.2, 0.2), *real(-0.08, 0.08), *real(-0.15, 0.15)};
}

/// A status as its name, so that a failed RC_ASSERT prints it.
std::string named(Status s) { return to_string(s); }

template <class S> Gain<S> draw_gain() {
  if (*rc::gen::arbitrary<bool>()) return Gain<S>::constant(S(*real(0.1, 2)));
  return Gain<S>::adaptive(S(*real(0.5, 3)), S(*real(0.1, 0.5)), S(*real(0, 30)));
}

template <class C> class LawInvariants : public ::testing::Test {
 protected:
  using Scalar = typename C::S;

  static LawOptions<Scalar> options() {
    LawOptions<Scalar> o;
    o.interaction = C::model;
    o.inversion = C::inversion;
    return o;
  }

  static IbvsLaw<Scalar, 4> make_law(const Scene& sc, const LawOptions<Scalar>& o) {
    const Pose2<double> goal{};
    return IbvsLaw<Scalar, 4>(sc.robot.cast<Scalar>(), sc.mount.cast<Scalar>(),
                              sc.features(goal).cast<Scalar>(), sc.depths(goal).cast<Scalar>(), o);
  }

  /// The law's command for a robot at `pose` (true depths for current and mean).
  static Command<Scalar> step(IbvsLaw<Scalar, 4>& law, const Scene& sc, const Pose2<double>& pose) {
    return law.step(sc.features(pose).cast<Scalar>(), sc.depths(pose).cast<Scalar>());
  }

  static std::string name(const char* property) {
    return std::string(property) + ", " + LawCaseName::GetName<C>(0);
  }
};
TYPED_TEST_SUITE(LawInvariants, LawCases, LawCaseName);

// step(s*) = 0: at the desired features e = 0 and so is every term of ω = −λ·M·e. Exactly zero,
// on a fresh law with any gain, limits and smooth start, and after any motion when no
// acceleration limit or smooth start remembers the commands before.
TYPED_TEST(LawInvariants, NoCommandAtTheGoal) {
  using S = typename TypeParam::S;
  EXPECT_TRUE(rc::check(TestFixture::name("step(s*) = 0"), [] {
    const Scene sc = draw_scene();
    LawOptions<S> o = TestFixture::options();
    o.gain = draw_gain<S>();
    if (*rc::gen::arbitrary<bool>()) o.limits = {S(*real(0.5, 20)), S(*real(1, 100))};
    if (*rc::gen::arbitrary<bool>()) o.smooth_start = S(*real(0.5, 5));
    IbvsLaw<S, 4> fresh = TestFixture::make_law(sc, o);
    RC_ASSERT(named(fresh.configuration_problem()) == named(Status::ok));
    const Command<S> at_goal = TestFixture::step(fresh, sc, Pose2<double>{});
    RC_ASSERT(named(at_goal.status) == named(Status::ok));
    RC_ASSERT(at_goal.wheels == WheelSpeeds<S>::Zero());
    RC_ASSERT(!at_goal.limited);

    o.limits.max_acceleration = std::numeric_limits<S>::infinity();
    o.smooth_start = S(0);
    IbvsLaw<S, 4> moved = TestFixture::make_law(sc, o);
    const int steps = *rc::gen::inRange(1, 4);
    for (int k = 0; k < steps; ++k) {
      RC_ASSERT(TestFixture::step(moved, sc, draw_pose_near_the_goal()).ok());
    }
    RC_ASSERT(TestFixture::step(moved, sc, Pose2<double>{}).wheels == WheelSpeeds<S>::Zero());
  }));
}

// The robot moves towards the target: from a pose one arc away from the goal, the command makes
// d(eᵀe)/dt < 0 (eq 39), with ė measured on the scene's own geometry (a central difference of e
// along the arc the commanded (v, ω) drives, eq 11-13), not through the law's L.
TYPED_TEST(LawInvariants, CommandReducesTheError) {
  using S = typename TypeParam::S;
  EXPECT_TRUE(rc::check(TestFixture::name("d(eᵀe)/dt < 0"), [] {
    const Scene sc = draw_scene();
    LawOptions<S> o = TestFixture::options();
    o.gain = draw_gain<S>();
    IbvsLaw<S, 4> law = TestFixture::make_law(sc, o);
    const Pose2<double> pose = draw_pose_on_an_arc();
    const Command<S> c = TestFixture::step(law, sc, pose);
    RC_ASSERT(named(c.status) == named(Status::ok));
    const Vec2<double> u = sc.robot.unicycle_from_wheels(c.wheels.template cast<double>());
    const Features<double, 4> s_star = sc.features(Pose2<double>{});
    const Features<double, 4> e = sc.features(pose) - s_star;
    const double h = 1e-6;
    const Features<double, 4> ahead = sc.features(odometry_step(pose, u(0), u(1), h));
    const Features<double, 4> behind = sc.features(odometry_step(pose, u(0), u(1), -h));
    const Features<double, 4> e_rate = (ahead - behind) / (2 * h);
    RC_ASSERT(e.dot(e_rate) < 0.0);
  }));
}

// Limits keep the curvature: with any speed and acceleration bounds, every step of a robot that
// sees the same image is k·ω of the unlimited command ω, 0 ≤ k ≤ 1 (ω_r/ω_l kept), within both
// bounds, and flagged as limited when the bound acted.
TYPED_TEST(LawInvariants, LimitsKeepTheCurvature) {
  using S = typename TypeParam::S;
  EXPECT_TRUE(rc::check(TestFixture::name("limited = k·free"), [] {
    const Scene sc = draw_scene();
    LawOptions<S> o = TestFixture::options();
    o.gain = draw_gain<S>();
    const Pose2<double> pose = draw_pose_near_the_goal();
    IbvsLaw<S, 4> free_law = TestFixture::make_law(sc, o);
    const WheelSpeeds<S> w = TestFixture::step(free_law, sc, pose).wheels;
    const S top = w.cwiseAbs().maxCoeff();
    RC_PRE(top > S(1e-6));
    o.limits.max_speed = top * S(*real(0.1, 1.5));
    if (*rc::gen::arbitrary<bool>()) o.limits.max_acceleration = top * S(*real(0.5, 30));
    IbvsLaw<S, 4> limited_law = TestFixture::make_law(sc, o);
    const S step_bound = o.limits.max_acceleration * o.period;
    const S eps = S(16) * Eigen::NumTraits<S>::epsilon();
    WheelSpeeds<S> previous = WheelSpeeds<S>::Zero();
    for (int k = 0; k < 5; ++k) {
      const Command<S> c = TestFixture::step(limited_law, sc, pose);
      RC_ASSERT(c.ok());
      RC_ASSERT(std::abs(c.right() * w(1) - c.left() * w(0)) <= eps * w.squaredNorm());
      RC_ASSERT(c.wheels.dot(w) >= S(0));
      RC_ASSERT(c.wheels.squaredNorm() <= w.squaredNorm() * (S(1) + eps));
      RC_ASSERT(c.wheels.cwiseAbs().maxCoeff() <= o.limits.max_speed * (S(1) + eps));
      RC_ASSERT((c.wheels - previous).cwiseAbs().maxCoeff() <= step_bound * (S(1) + eps));
      if (top > o.limits.max_speed) RC_ASSERT(c.limited);
      previous = c.wheels;
    }
  }));
}

// Degenerate images are refused with a named status and zero wheels, even right after a moving
// step. With the default checks: two points on one blob, four on one line or on one point. With
// the checks off, what only the rank test sees: points at 10^8 m, which no translation moves
// (L·V·J of rank 1, L of rank 3), and for the factored law two points each seen twice (L of
// rank 4), as desired features (refused at construction and at every step) or as current ones.
TYPED_TEST(LawInvariants, DegenerateImagesAreRefused) {
  using S = typename TypeParam::S;
  EXPECT_TRUE(rc::check(TestFixture::name("degenerate → named status, zero wheels"), [] {
    const Scene sc = draw_scene();
    LawOptions<S> o = TestFixture::options();
    o.gain = draw_gain<S>();
    IbvsLaw<S, 4> law = TestFixture::make_law(sc, o);
    const Pose2<double> pose = draw_pose_near_the_goal();
    const Features<S, 4> seen = sc.features(pose).template cast<S>();
    const Depths<S, 4> Z = sc.depths(pose).template cast<S>();
    const auto refused = [&](IbvsLaw<S, 4>& l, const Features<S, 4>& s, const Depths<S, 4>& z,
                             Status why) {
      RC_ASSERT(l.step(seen, Z).ok());
      const Command<S> c = l.step(s, z);
      RC_ASSERT(named(c.status) == named(why));
      RC_ASSERT(c.wheels == WheelSpeeds<S>::Zero());
    };

    Features<S, 4> s = seen;
    const int i = *rc::gen::inRange(0, 4);
    const int j = (i + *rc::gen::inRange(1, 4)) % 4;
    Status expected = Status::coincident_points;
    switch (*rc::gen::inRange(0, 3)) {
      case 0: {  // two points closer than the separation
        const S angle = S(*real(0, 6.283185307179586));
        const S gap = o.feature_check.min_separation * S(*real(0, 0.9));
        s.template segment<2>(2 * j) =
            s.template segment<2>(2 * i) + gap * Vec2<S>(std::cos(angle), std::sin(angle));
        break;
      }
      case 1: {  // on one line, at least 0.02 apart
        const S angle = S(*real(0, 3.14159));
        const Vec2<S> origin = s.template segment<2>(0);
        for (int k = 0; k < 4; ++k) {
          const S t = S(0.05) * S(k - 1) + S(*real(0, 0.03));
          s.template segment<2>(2 * k) = origin + t * Vec2<S>(std::cos(angle), std::sin(angle));
        }
        expected = Status::collinear_points;
        break;
      }
      default:  // all on one point
        for (int k = 1; k < 4; ++k) s.template segment<2>(2 * k) = s.template segment<2>(0);
    }
    refused(law, s, Z, expected);

    LawOptions<S> unchecked = o;
    unchecked.feature_check.min_separation = S(0);
    unchecked.feature_check.collinearity_tolerance = S(0);
    const Depths<S, 4> far = Depths<S, 4>::Constant(S(1e8));
    // (p, p, q, q), each pair one point: the same depth (at two depths, parallax would tell them
    // apart).
    Features<S, 4> pairs = seen;
    pairs.template segment<2>(2) = pairs.template segment<2>(0);
    pairs.template segment<2>(6) = pairs.template segment<2>(4);
    Depths<S, 4> pair_depths = Z;
    pair_depths(1) = pair_depths(0);
    pair_depths(3) = pair_depths(2);
    const Features<S, 4> s_star = sc.features(Pose2<double>{}).template cast<S>();
    const auto refused_at_construction = [&](const Features<S, 4>& desired, const Depths<S, 4>& z) {
      IbvsLaw<S, 4> l(sc.robot.cast<S>(), sc.mount.cast<S>(), desired, z, unchecked);
      RC_ASSERT(named(l.configuration_problem()) == named(Status::rank_deficient));
      const Command<S> c = l.step(seen, Z);
      RC_ASSERT(named(c.status) == named(Status::rank_deficient));
      RC_ASSERT(c.wheels == WheelSpeeds<S>::Zero());
    };
    refused_at_construction(s_star, far);
    if (TypeParam::inversion == Inversion::factored) refused_at_construction(pairs, pair_depths);
    if (TypeParam::model == InteractionModel::current) {
      IbvsLaw<S, 4> l = TestFixture::make_law(sc, unchecked);
      refused(l, seen, far, Status::rank_deficient);
      if (TypeParam::inversion == Inversion::factored) {
        refused(l, pairs, pair_depths, Status::rank_deficient);
      }
    }
  }));
}

}  // namespace
}  // namespace ibvs::test
