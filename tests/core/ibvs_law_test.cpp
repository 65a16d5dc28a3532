// IbvsLaw: each interaction model equals the free law recomputed by hand, bad input stops the
// robot with its named status, and a step allocates nothing.
#include <ibvs/ibvs.hpp>
#include <iterator>
#include <limits>
#include <type_traits>

#include "allocation_counter.hpp"
#include "wall_scene.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using support::WallScene;

template <class S> class IbvsLawTest : public ::testing::Test {
 protected:
  WallScene<S> scene;
  Pose2<S> goal{};
  Pose2<S> start{S(-0.4), S(0.12), S(0.08)};
  Features<S, 4> s_star = scene.features(goal);
  Depths<S, 4> Z_star = scene.depths(goal);

  IbvsLaw<S, 4> make(const LawOptions<S>& options = {}) const {
    return IbvsLaw<S, 4>(scene.robot, scene.mount, s_star, Z_star, options);
  }
};
TYPED_TEST_SUITE(IbvsLawTest, Scalars);

TYPED_TEST(IbvsLawTest, EveryModeEqualsTheFreeLawRecomputed) {
  using S = TypeParam;
  const Features<S, 4> s = this->scene.features(this->start);
  const Depths<S, 4> Z = this->scene.depths(this->start);
  const Interaction<S, 4> L_star = stacked_interaction<S, 4>(this->s_star, this->Z_star);
  const Interaction<S, 4> L_now = stacked_interaction<S, 4>(s, Z);
  const Mat6<S> cVe = this->scene.mount.robot_to_camera_twist();
  const RobotJacobian<S> J = this->scene.robot.body_jacobian();
  const double tol = sizeof(S) == 4 ? 1e-4 : 1e-11;
  for (Inversion inv : {Inversion::joint, Inversion::factored}) {
    for (InteractionModel model :
         {InteractionModel::desired, InteractionModel::current, InteractionModel::mean}) {
      LawOptions<S> o;
      o.inversion = inv;
      o.interaction = model;
      o.gain = Gain<S>::constant(S(0.8));
      IbvsLaw<S, 4> law = this->make(o);
      ASSERT_EQ(law.configuration_problem(), Status::ok);
      const Interaction<S, 4> L = model == InteractionModel::desired ? L_star
                                  : model == InteractionModel::current
                                      ? L_now
                                      : Interaction<S, 4>((L_now + L_star) / S(2));
      const WheelSpeeds<S> expected =
          wheel_speeds<S, 4>(L, cVe, J, Features<S, 4>(s - this->s_star), S(0.8), inv);
      // Repeated steps: the desired model's constant matrix gives what recomputing gives.
      for (int k = 0; k < 3; ++k) {
        const Command<S> c = law.step(s, Z);
        ASSERT_EQ(c.status, Status::ok);
        EXPECT_TRUE(near(c.wheels, expected, tol)) << to_string(inv) << " " << to_string(model);
        EXPECT_FALSE(c.limited);
      }
    }
  }
}

TYPED_TEST(IbvsLawTest, DesiredModeIsOneConstantMatrix) {
  using S = TypeParam;
  LawOptions<S> o;
  o.gain = Gain<S>::constant(S(0.5));
  IbvsLaw<S, 4> law = this->make(o);
  const ControlGain<S, 4> M = law.desired_task_inverse();
  for (const Pose2<S>& p :
       {this->start, Pose2<S>{S(-0.2), S(-0.1), S(0.2)}, Pose2<S>{S(-1), S(0), S(0)}}) {
    const Features<S, 4> s = this->scene.features(p);
    EXPECT_TRUE(near(law.step(s).wheels, (-S(0.5) * M * law.error(s)).eval(), tolerance<S>()));
  }
}

TYPED_TEST(IbvsLawTest, AdaptiveGainUsesTheInfinityNormOfTheError) {
  using S = TypeParam;
  LawOptions<S> o;
  o.gain = Gain<S>::adaptive(S(2), S(0.4), S(30));
  IbvsLaw<S, 4> law = this->make(o);
  const Features<S, 4> s = this->scene.features(this->start);
  const Features<S, 4> e = s - this->s_star;
  const S lambda = o.gain(e.template lpNorm<Eigen::Infinity>());
  EXPECT_TRUE(
      near(law.step(s).wheels, (-lambda * law.desired_task_inverse() * e).eval(), tolerance<S>()));
}

TYPED_TEST(IbvsLawTest, SmoothStartBeginsAtRestAndFades) {
  using S = TypeParam;
  LawOptions<S> plain_options;
  LawOptions<S> smooth_options;
  smooth_options.smooth_start = S(4);
  IbvsLaw<S, 4> plain = this->make(plain_options);
  IbvsLaw<S, 4> smooth = this->make(smooth_options);
  const Features<S, 4> s = this->scene.features(this->start);
  const WheelSpeeds<S> full = plain.step(s).wheels;
  EXPECT_TRUE(smooth.step(s).wheels.isZero());
  WheelSpeeds<S> w;
  for (int k = 1; k < 90; ++k) w = smooth.step(s).wheels;  // 3 s at 30 Hz: exp(−4·2.97) ≈ 7e-6
  EXPECT_TRUE(near(w, full, 1e-4));
  // A stop restarts it.
  EXPECT_EQ(smooth.step(Features<S, 4>::Constant(std::numeric_limits<S>::quiet_NaN())).status,
            Status::non_finite_input);
  EXPECT_TRUE(smooth.step(s).wheels.isZero());
}

TYPED_TEST(IbvsLawTest, LimitsBoundTheCommandAndKeepItsCurvature) {
  using S = TypeParam;
  LawOptions<S> o;
  o.gain = Gain<S>::constant(S(5));
  o.limits.max_speed = S(1);
  o.limits.max_acceleration = S(3);  // 0.1 rad/s per step at 30 Hz
  IbvsLaw<S, 4> law = this->make(o);
  LawOptions<S> free_options = o;
  free_options.limits = {};
  IbvsLaw<S, 4> unlimited = this->make(free_options);
  const Features<S, 4> s = this->scene.features(this->start);
  const WheelSpeeds<S> wanted = unlimited.step(s).wheels;
  WheelSpeeds<S> last = WheelSpeeds<S>::Zero();
  for (int k = 0; k < 20; ++k) {
    const Command<S> c = law.step(s);
    ASSERT_TRUE(c.ok());
    EXPECT_TRUE(c.limited);
    EXPECT_LE(c.wheels.cwiseAbs().maxCoeff(), S(1) + tolerance<S>());
    EXPECT_LE((c.wheels - last).cwiseAbs().maxCoeff(), S(0.1) + S(10) * tolerance<S>());
    EXPECT_NEAR(c.wheels(0) * wanted(1) - c.wheels(1) * wanted(0), S(0),
                S(1e-4) * wanted.squaredNorm());
    last = c.wheels;
  }
  EXPECT_NEAR(last.cwiseAbs().maxCoeff(), S(1), tolerance<S>());  // reached the speed bound
}

// ---- bad input: a named status and a stop ----

TYPED_TEST(IbvsLawTest, BadFeaturesAndDepthsStopTheRobot) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  LawOptions<S> o;
  o.interaction = InteractionModel::current;
  IbvsLaw<S, 4> law = this->make(o);
  const Features<S, 4> good = this->scene.features(this->start);
  const Depths<S, 4> Z = this->scene.depths(this->start);
  ASSERT_TRUE(law.step(good, Z).ok());

  const auto expect_stop = [&](const Features<S, 4>& s, const Depths<S, 4>& z, Status why) {
    const Command<S> c = law.step(s, z);
    EXPECT_EQ(c.status, why) << to_string(c.status);
    EXPECT_TRUE(c.wheels.isZero());
    EXPECT_TRUE(c.wheels.allFinite());
  };
  Features<S, 4> s = good;
  s(3) = nan;
  expect_stop(s, Z, Status::non_finite_input);
  s(3) = inf;
  expect_stop(s, Z, Status::non_finite_input);
  s(3) = S(50);
  expect_stop(s, Z, Status::feature_out_of_range);
  Depths<S, 4> z = Z;
  z(2) = S(0);
  expect_stop(good, z, Status::non_positive_depth);
  z(2) = S(-1);
  expect_stop(good, z, Status::non_positive_depth);
  z(2) = nan;
  expect_stop(good, z, Status::non_finite_input);
  s = good;
  s.template segment<2>(4) = s.template segment<2>(2);  // two dots on one blob
  expect_stop(s, Z, Status::coincident_points);
  Features<S, 4> line;
  line << S(-0.2), S(-0.1), S(-0.05), S(-0.025), S(0.1), S(0.05), S(0.3), S(0.15);
  expect_stop(line, Z, Status::collinear_points);
  s.setConstant(S(0.1));
  expect_stop(s, Z, Status::coincident_points);
  // And it recovers, from rest, on the next good image.
  EXPECT_TRUE(law.step(good, Z).ok());
}

TYPED_TEST(IbvsLawTest, DesiredModeIgnoresCurrentDepthsButChecksFeatures) {
  using S = TypeParam;
  IbvsLaw<S, 4> law = this->make();
  const Features<S, 4> good = this->scene.features(this->start);
  EXPECT_TRUE(law.step(good, Depths<S, 4>::Constant(S(-1))).ok());
  Features<S, 4> s = good;
  s(0) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(law.step(s).status, Status::non_finite_input);
}

TYPED_TEST(IbvsLawTest, BadConfigurationIsNamedAtEveryStep) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const Features<S, 4> s = this->scene.features(this->start);
  const auto expect_refused = [&](const IbvsLaw<S, 4>& configured, Status problem) {
    IbvsLaw<S, 4> law = configured;
    EXPECT_EQ(law.configuration_problem(), problem) << to_string(law.configuration_problem());
    for (int k = 0; k < 2; ++k) {
      const Command<S> c = law.step(s);
      EXPECT_EQ(c.status, problem) << to_string(c.status);
      EXPECT_TRUE(c.wheels.isZero());
    }
  };
  const auto& sc = this->scene;
  const auto with_robot = [&](S radius, S separation) {
    return IbvsLaw<S, 4>(DiffDrive<S>{radius, separation}, sc.mount, this->s_star, this->Z_star);
  };
  expect_refused(with_robot(S(0), S(0.2)), Status::invalid_robot);
  expect_refused(with_robot(S(0.03), -S(0.2)), Status::invalid_robot);
  expect_refused(with_robot(inf, S(0.2)), Status::invalid_robot);
  expect_refused(with_robot(S(0.03), nan), Status::invalid_robot);
  CameraMount<S> squashed = sc.mount;
  squashed.rotation *= S(2);
  expect_refused(IbvsLaw<S, 4>(sc.robot, squashed, this->s_star, this->Z_star),
                 Status::invalid_camera_mount);
  CameraMount<S> nowhere = sc.mount;
  nowhere.translation.x() = nan;
  expect_refused(IbvsLaw<S, 4>(sc.robot, nowhere, this->s_star, this->Z_star),
                 Status::invalid_camera_mount);
  const auto with = [&](auto change, Status problem) {
    LawOptions<S> o;
    change(o);
    expect_refused(this->make(o), problem);
  };
  with([](LawOptions<S>& o) { o.period = S(0); }, Status::invalid_period);
  with([&](LawOptions<S>& o) { o.period = inf; }, Status::invalid_period);
  with([](LawOptions<S>& o) { o.smooth_start = -S(1); }, Status::invalid_smooth_start);
  with([&](LawOptions<S>& o) { o.smooth_start = nan; }, Status::invalid_smooth_start);
  with([](LawOptions<S>& o) { o.gain = Gain<S>::constant(-S(1)); }, Status::invalid_gain);
  with([&](LawOptions<S>& o) { o.gain.slope_at_zero = inf; }, Status::invalid_gain);
  with([&](LawOptions<S>& o) { o.limits.max_speed = nan; }, Status::invalid_wheel_limits);
  with([](LawOptions<S>& o) { o.limits.max_acceleration = S(0); }, Status::invalid_wheel_limits);
  with([](LawOptions<S>& o) { o.rank_threshold = -S(1e-6); }, Status::invalid_rank_threshold);
  with([&](LawOptions<S>& o) { o.rank_threshold = nan; }, Status::invalid_rank_threshold);
  // The first problem found: the robot before the options.
  LawOptions<S> all_bad;
  all_bad.period = S(0);
  all_bad.gain = Gain<S>::constant(-S(1));
  expect_refused(
      IbvsLaw<S, 4>(DiffDrive<S>{S(0), S(0.2)}, sc.mount, this->s_star, this->Z_star, all_bad),
      Status::invalid_robot);
  expect_refused(this->make(all_bad), Status::invalid_period);
  // Bad desired features or depths: their own status.
  Depths<S, 4> z = this->Z_star;
  z(0) = S(0);
  expect_refused(IbvsLaw<S, 4>(sc.robot, sc.mount, this->s_star, z), Status::non_positive_depth);
  Features<S, 4> line;
  line << S(-0.2), S(-0.1), S(-0.05), S(-0.025), S(0.1), S(0.05), S(0.3), S(0.15);
  expect_refused(IbvsLaw<S, 4>(sc.robot, sc.mount, line, this->Z_star), Status::collinear_points);
}

TEST(IbvsLawStatus, EveryStatusHasItsOwnName) {
  const Status all[] = {Status::ok,
                        Status::invalid_configuration,
                        Status::non_finite_input,
                        Status::non_positive_depth,
                        Status::feature_out_of_range,
                        Status::coincident_points,
                        Status::collinear_points,
                        Status::rank_deficient,
                        Status::numerical_failure,
                        Status::invalid_robot,
                        Status::invalid_camera_mount,
                        Status::invalid_gain,
                        Status::invalid_wheel_limits,
                        Status::invalid_period,
                        Status::invalid_smooth_start,
                        Status::invalid_rank_threshold,
                        Status::invalid_layout,
                        Status::layout_mismatch,
                        Status::no_convergence,
                        Status::no_planar_solution,
                        Status::invalid_filter_options,
                        Status::ambiguous_pose};
  const char* names[] = {"ok",
                         "invalid_configuration",
                         "non_finite_input",
                         "non_positive_depth",
                         "feature_out_of_range",
                         "coincident_points",
                         "collinear_points",
                         "rank_deficient",
                         "numerical_failure",
                         "invalid_robot",
                         "invalid_camera_mount",
                         "invalid_gain",
                         "invalid_wheel_limits",
                         "invalid_period",
                         "invalid_smooth_start",
                         "invalid_rank_threshold",
                         "invalid_layout",
                         "layout_mismatch",
                         "no_convergence",
                         "no_planar_solution",
                         "invalid_filter_options",
                         "ambiguous_pose"};
  static_assert(std::size(all) == std::size(names));
  for (std::size_t i = 0; i < std::size(all); ++i) {
    EXPECT_STREQ(to_string(all[i]), names[i]);
    EXPECT_EQ(static_cast<std::size_t>(all[i]), i);  // the enum's order, no value skipped
  }
  EXPECT_STREQ(to_string(static_cast<Status>(std::size(all))), "unknown");
}

// ---- the API a program meets ----

TYPED_TEST(IbvsLawTest, CommandNamesItsWheels) {
  using S = TypeParam;
  IbvsLaw<S, 4> law = this->make();
  // Target to the left: turn left, the right wheel faster (docs/math.md: right wheel first).
  const Command<S> c = law.step(this->scene.features({S(0), S(0), S(-0.1)}));
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.right(), c.wheels(0));
  EXPECT_EQ(c.left(), c.wheels(1));
  EXPECT_GT(c.right(), c.left());
}

TYPED_TEST(IbvsLawTest, LawFromPixelsIsTheLawOfTheirNormalizedFeatures) {
  using S = TypeParam;
  const Intrinsics<S> camera{S(600), S(610), S(320), S(240)};
  Features<S, 4> desired_pixels;
  desired_pixels << S(260), S(180), S(380), S(182), S(378), S(300), S(262), S(298);
  Features<S, 4> seen_pixels;
  seen_pixels << S(250), S(195), S(340), S(195), S(340), S(285), S(250), S(285);
  LawOptions<S> o;
  o.interaction = InteractionModel::mean;
  const Depths<S, 4> depths(S(0.9), S(1), S(1.1), S(1.2));
  const auto& sc = this->scene;
  auto from_pixels = law_from_pixels(sc.robot, sc.mount, camera, desired_pixels, depths, o);
  static_assert(std::is_same_v<decltype(from_pixels), IbvsLaw<S, 4>>);
  auto one_depth = law_from_pixels(sc.robot, sc.mount, camera, desired_pixels, S(1), o);
  IbvsLaw<S, 4> by_hand(sc.robot, sc.mount, camera.template normalized_features<4>(desired_pixels),
                        depths, o);
  IbvsLaw<S, 4> one_by_hand(sc.robot, sc.mount, camera.normalized_features(desired_pixels),
                            Depths<S, 4>::Ones(), o);
  ASSERT_EQ(from_pixels.configuration_problem(), Status::ok);
  EXPECT_EQ(from_pixels.desired_features(), by_hand.desired_features());
  EXPECT_EQ(from_pixels.desired_depths(), depths);
  EXPECT_EQ(one_depth.desired_depths(), (Depths<S, 4>::Ones()));
  const Features<S, 4> s = camera.normalized_features(seen_pixels);
  EXPECT_EQ(from_pixels.step(s, depths).wheels, by_hand.step(s, depths).wheels);
  EXPECT_EQ(one_depth.step(s).wheels, one_by_hand.step(s).wheels);
  // N from the pixels' type: three dots.
  const Eigen::Matrix<S, 6, 1> three = desired_pixels.template head<6>();
  const auto law3 = law_from_pixels(sc.robot, sc.mount, camera, three, S(1));
  static_assert(std::is_same_v<decltype(law3), const IbvsLaw<S, 3>>);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(law3.desired_features().template segment<2>(2 * i),
              camera.normalized(three.template segment<2>(2 * i)));
  }
}

TYPED_TEST(IbvsLawTest, RankDeficientTaskIsNamed) {
  // Three points of an N = 3 task on a vertical line through the centre are collinear; with the
  // feature check relaxed, the rank test of the factored law still refuses them.
  using S = TypeParam;
  Features<S, 3> on_a_line;
  on_a_line << S(0), S(-0.1), S(0), S(0), S(0), S(0.1);
  LawOptions<S> o;
  o.inversion = Inversion::factored;
  o.feature_check.collinearity_tolerance = S(0);
  IbvsLaw<S, 3> law(this->scene.robot, this->scene.mount, on_a_line, Depths<S, 3>::Ones(), o);
  EXPECT_EQ(law.configuration_problem(), Status::rank_deficient);
}

TYPED_TEST(IbvsLawTest, OverflowBecomesANamedStop) {
  using S = TypeParam;
  LawOptions<S> o;
  o.interaction = InteractionModel::current;
  IbvsLaw<S, 4> law = this->make(o);
  const Command<S> c = law.step(this->scene.features(this->start),
                                Depths<S, 4>::Constant(std::numeric_limits<S>::denorm_min()));
  EXPECT_NE(c.status, Status::ok);
  EXPECT_TRUE(c.wheels.isZero());
}

// ---- the control path allocates nothing ----

template <class S> void expect_no_allocation(InteractionModel model, Inversion inv) {
  const WallScene<S> scene;
  LawOptions<S> o;
  o.interaction = model;
  o.inversion = inv;
  o.gain = Gain<S>::adaptive(S(1), S(0.3), S(20));
  o.limits.max_speed = S(2);
  o.limits.max_acceleration = S(5);
  o.smooth_start = S(2);
  IbvsLaw<S, 4> law(scene.robot, scene.mount, scene.features({}), scene.depths({}), o);
  LyapunovMonitor<S> monitor;
  const Features<S, 4> s = scene.features({S(-0.3), S(0.1), S(0.1)});
  const Depths<S, 4> Z = scene.depths({S(-0.3), S(0.1), S(0.1)});
  Features<S, 4> bad = s;
  bad(0) = std::numeric_limits<S>::quiet_NaN();
  S sink = 0;
  AllocationCounter counter;
  for (int k = 0; k < 10; ++k) {
    const Command<S> c = law.step(k == 5 ? bad : s, Z);
    sink += c.wheels.sum();
    monitor.update(law.error(s).squaredNorm(), o.period);
  }
  EXPECT_EQ(counter.count(), 0u) << to_string(model) << " " << to_string(inv);
  EXPECT_TRUE(std::isfinite(sink));
}

TYPED_TEST(IbvsLawTest, StepsAllocateNothing) {
  using S = TypeParam;
  for (InteractionModel m :
       {InteractionModel::desired, InteractionModel::current, InteractionModel::mean})
    for (Inversion inv : {Inversion::joint, Inversion::factored}) expect_no_allocation<S>(m, inv);
}

TEST(AllocationCounterSelfTest, SeesOperatorNewAndEigenHeap) {
  std::size_t after_new = 0;
  std::size_t after_eigen = 0;
  {
    AllocationCounter counter;
    void* p = ::operator new(16);  // a call, not a new-expression: never elided by the optimizer
    ::operator delete(p);
    after_new = counter.count();
    Eigen::MatrixXd dynamic(20, 20);  // Eigen's heap, not operator new
    dynamic.setZero();
    after_eigen = counter.count();
  }  // read before asserting: a failing EXPECT allocates its message
  EXPECT_EQ(after_new, 1u);
  EXPECT_EQ(after_eigen, 2u);
}

}  // namespace
}  // namespace ibvs::test
