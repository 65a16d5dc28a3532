// The parking law: refused configurations and input stop the wheels with a named status, the
// mode logic (wait, reverse first when too near, settle, parked, the field-of-view guard, with
// and without an estimate), the focal length re-estimated driving and at rest, and
// the closed loop in the simulator judged on the true pose: random starts park, never bring a
// dot within 10 px of the border, and never step a wheel beyond the acceleration limit. As the
// servo loop's law it parks through servo_step and restarts from rest after a stop.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>

#include <ibvs/loop/parking_servo_law.hpp>
#include <ibvs/loop/servo_step.hpp>
#include <ibvs/park/parking.hpp>
#include <ibvs/sim/run.hpp>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using park::ParkLaw;
using park::ParkMode;
using park::ParkOutcome;
using park::PoseBelief;

template <class S> pose::TargetLayout<S, 4> paper_layout() {
  return {sim::Target<S, 4>::four_dot_square(S(1.1), S(0.2), S(0.2)).points};
}

template <class S> ParkLaw<S, 4> paper_law(park::ParkOptions<S> o = {}) {
  return {{S(0.03), S(0.2)},
          CameraMount<S>::forward_looking({S(0.1), S(0), S(0.2)}),
          {S(600), S(600), S(320), S(240)},
          paper_layout<S>(),
          {S(0), S(0), S(0)},
          o};
}

template <class S> PoseBelief<S> sharp_belief(const Pose2<S>& p) {
  return {p, Mat3<S>::Identity() * S(1e-8), true, 0};
}

template <class S> class ParkTest : public ::testing::Test {};
TYPED_TEST_SUITE(ParkTest, Scalars);

TYPED_TEST(ParkTest, RefusedConfigurationsStopWithTheirStatus) {
  using S = TypeParam;
  const auto mount = CameraMount<S>::forward_looking({S(0.1), S(0), S(0.2)});
  const Intrinsics<S> camera{S(600), S(600), S(320), S(240)};
  auto layout = paper_layout<S>();
  const ParkLaw<S, 4> no_robot({S(0), S(0.2)}, mount, camera, layout, {});
  EXPECT_EQ(no_robot.configuration_problem(), Status::invalid_robot);
  park::ParkOptions<S> o;
  o.limits.max_speed = S(-1);
  EXPECT_EQ(paper_law<S>(o).configuration_problem(), Status::invalid_wheel_limits);
  o = {};
  o.line_gain = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(paper_law<S>(o).configuration_problem(), Status::invalid_configuration);
  layout.points.row(2).setConstant(S(0.2));  // a line
  auto law = ParkLaw<S, 4>({S(0.03), S(0.2)}, mount, camera, layout, {});
  EXPECT_EQ(law.configuration_problem(), Status::invalid_layout);
  const auto c = law.step(sharp_belief<S>({S(-1), S(0), S(0)}), nullptr, nullptr);
  EXPECT_EQ(c.command.status, Status::invalid_layout);
  EXPECT_TRUE(c.command.wheels.isZero());
}

TYPED_TEST(ParkTest, NonFiniteInputStopsTheWheels) {
  using S = TypeParam;
  auto law = paper_law<S>();
  const S nan = std::numeric_limits<S>::quiet_NaN();
  auto c = law.step(sharp_belief<S>({S(-1), nan, S(0)}), nullptr, nullptr);
  EXPECT_EQ(c.command.status, Status::non_finite_input);
  EXPECT_TRUE(c.command.wheels.isZero());
  Features<S, 4> pixels = Features<S, 4>::Constant(S(200));
  pixels(5) = nan;
  c = law.step(sharp_belief<S>({S(-1), S(0), S(0)}), &pixels, nullptr);
  EXPECT_EQ(c.command.status, Status::non_finite_input);
  EXPECT_TRUE(c.command.wheels.isZero());
}

TYPED_TEST(ParkTest, WithoutAReliableEstimateItWaits) {
  using S = TypeParam;
  auto law = paper_law<S>();
  PoseBelief<S> none;
  auto c = law.step(none, nullptr, nullptr);
  EXPECT_EQ(c.mode, ParkMode::wait);
  EXPECT_EQ(c.outcome, ParkOutcome::pose_unreliable);
  EXPECT_TRUE(c.command.ok());
  EXPECT_TRUE(c.command.wheels.isZero());
  // Too uncertain (1σ of 1 m), or coasting for too long.
  PoseBelief<S> vague = sharp_belief<S>({S(-1), S(0), S(0)});
  vague.covariance(1, 1) = S(1);
  EXPECT_EQ(law.step(vague, nullptr, nullptr).outcome, ParkOutcome::pose_unreliable);
  PoseBelief<S> old = sharp_belief<S>({S(-1), S(0), S(0)});
  old.coasting_frames = 100;
  EXPECT_EQ(law.step(old, nullptr, nullptr).outcome, ParkOutcome::pose_unreliable);
}

TYPED_TEST(ParkTest, ApproachesForwardOrBacksOutFirstWhenTooNear) {
  using S = TypeParam;
  auto far = paper_law<S>();
  auto c = far.step(sharp_belief<S>({S(-1), S(0.05), S(0)}), nullptr, nullptr);
  EXPECT_EQ(c.mode, ParkMode::approach);
  EXPECT_GT(c.command.right() + c.command.left(), S(0));  // forward
  auto near = paper_law<S>();
  c = near.step(sharp_belief<S>({S(-0.05), S(0.3), S(0)}), nullptr, nullptr);
  EXPECT_EQ(c.mode, ParkMode::reverse);
  EXPECT_LT(c.command.right() + c.command.left(), S(0));  // backward
  EXPECT_EQ(c.passes, 1);
}

TYPED_TEST(ParkTest, AtTheGoalItSettlesThenParksAndHolds) {
  using S = TypeParam;
  auto law = paper_law<S>();
  const auto at_goal = sharp_belief<S>({S(0.001), S(-0.001), S(0.001)});
  auto c = law.step(at_goal, nullptr, nullptr);
  EXPECT_EQ(c.mode, ParkMode::settle);
  int steps = 1;
  while (c.outcome != ParkOutcome::parked && steps < 100) {
    c = law.step(at_goal, nullptr, nullptr);
    EXPECT_TRUE(c.command.wheels.isZero());
    ++steps;
  }
  EXPECT_EQ(c.mode, ParkMode::parked);
  // hold_time (0.5 s) at 30 Hz, plus the step that entered settle.
  EXPECT_NEAR(steps, 16, 1);
  EXPECT_EQ(law.step(at_goal, nullptr, nullptr).outcome, ParkOutcome::parked);
}

// Settled 7 mm off the line (tolerance 5 mm): with 1σ = 2 mm the robot may be inside, so it keeps
// gathering frames until max_settle_time before it spends a pass; with 1σ = 0.5 mm it is clearly
// outside and backs out at once. 12 mm is outside 5 + 2·2 mm: it backs out at settle_timeout.
TYPED_TEST(ParkTest, APassWaitsUntilTheEstimateSaysTheRobotIsOutside) {
  using S = TypeParam;
  const auto seconds_to_pass = [](S lateral, S sigma) {
    auto law = paper_law<S>();
    auto c = law.step(sharp_belief<S>({S(0.001), S(0), S(0)}), nullptr, nullptr);
    EXPECT_EQ(c.mode, ParkMode::settle);
    PoseBelief<S> b = sharp_belief<S>({S(0.001), lateral, S(0)});
    b.covariance(1, 1) = sigma * sigma;
    for (int k = 1; k < 900; ++k) {
      c = law.step(b, nullptr, nullptr);
      EXPECT_TRUE(c.command.wheels.isZero());
      if (c.mode == ParkMode::reverse) return S(k) / S(30);
      EXPECT_EQ(c.mode, ParkMode::settle);
    }
    return std::numeric_limits<S>::infinity();
  };
  const park::ParkOptions<S> o;
  EXPECT_NEAR(seconds_to_pass(S(0.007), S(0.002)), o.max_settle_time, S(0.1));
  EXPECT_NEAR(seconds_to_pass(S(0.007), S(0.0005)), S(0), S(0.1));
  EXPECT_NEAR(seconds_to_pass(S(0.012), S(0.002)), o.settle_timeout, S(0.1));
}

TYPED_TEST(ParkTest, ADotNearTheBorderTurnsTheTargetBackIntoView) {
  using S = TypeParam;
  auto law = paper_law<S>();
  Features<S, 4> pixels;
  pixels << S(5), S(200), S(60), S(200), S(60), S(260), S(5), S(260);  // at the left border
  const auto c = law.step(sharp_belief<S>({S(-1), S(0), S(0)}), &pixels, nullptr);
  EXPECT_EQ(c.mode, ParkMode::centre);
  EXPECT_EQ(c.outcome, ParkOutcome::fov_guard);
  // A turn in place to the left (counter-clockwise): right wheel forward, left backward.
  EXPECT_GT(c.command.right(), S(0));
  EXPECT_NEAR(c.command.right(), -c.command.left(), tolerance<S>());
}

/// The guard needs no pose: without a reliable estimate a dot within clear_margin of the border
/// still starts a turn, which goes on until the target is centred; then the law waits, stopped.
TYPED_TEST(ParkTest, WithoutAnEstimateADotNearTheBorderIsStillTurnedBackIntoView) {
  using S = TypeParam;
  auto law = paper_law<S>();
  const PoseBelief<S> none;
  Features<S, 4> pixels;
  pixels << S(560), S(200), S(600), S(200), S(600), S(260), S(560), S(260);  // 40 px from the right
  auto c = law.step(none, &pixels, nullptr);
  EXPECT_EQ(c.mode, ParkMode::centre);
  EXPECT_EQ(c.outcome, ParkOutcome::fov_guard);
  EXPECT_LT(c.command.right(), S(0)) << "a turn to the right (clockwise)";
  EXPECT_GT(c.command.left(), S(0));
  pixels << S(360), S(200), S(400), S(200), S(400), S(260), S(360), S(260);  // 200 px inside
  c = law.step(none, &pixels, nullptr);
  EXPECT_EQ(c.outcome, ParkOutcome::fov_guard) << "inside, but not centred yet";
  EXPECT_LT(c.command.right(), S(0));
  pixels << S(300), S(200), S(340), S(200), S(340), S(260), S(300), S(260);  // centred on u0
  for (int k = 0; k < 30 && !c.command.wheels.isZero(); ++k) {
    c = law.step(none, &pixels, nullptr);
    EXPECT_EQ(c.outcome, ParkOutcome::pose_unreliable);
    EXPECT_EQ(c.mode, ParkMode::wait);
  }
  EXPECT_TRUE(c.command.wheels.isZero());
}

/// The closed loop through the simulator: the robot, its wheels' lag and the one-frame delay,
/// the law told only the pixels. Judged on the true pose.
template <class S> sim::SimulationConfig<S, 4> park_scenario(const Pose2<S>& start) {
  auto c = sim::paper_scenario<S>();
  c.law_type = sim::LawType::park;
  c.start = start;
  c.duration = S(30);
  return c;
}

TYPED_TEST(ParkTest, ThePaperStartParksOnTheTruePose) {
  using S = TypeParam;
  const auto r = sim::run<S, 4>(park_scenario<S>({S(-1), S(0.25), S(-0.2)}));
  EXPECT_TRUE(sim::reached_goal(r.summary)) << r.summary.final_pose_error.distance() << " m, "
                                            << r.summary.final_pose_error.heading << " rad";
  EXPECT_EQ(r.summary.final_park_outcome, ParkOutcome::parked);
  EXPECT_GE(r.summary.min_border, S(10));
}

/// 16 random starts (a fixed generator: each is a whole 30 s closed-loop run) that see every dot
/// 10 px inside the image at t = 0.
TYPED_TEST(ParkTest, RandomStartsParkWithinTheLimitsAndKeepTheDotsInView) {
  using S = TypeParam;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-2.0, -0.4), y(-0.4, 0.4), th(-0.3, 0.3);
  int runs = 0;
  while (runs < 16) {
    auto c = park_scenario<S>({S(x(rng)), S(y(rng)), S(th(rng))});
    sim::Simulation<S, 4> probe(c);
    if (!(probe.step().border >= S(10))) continue;
    ++runs;
    const auto r = sim::run<S, 4>(c);
    SCOPED_TRACE(testing::Message()
                 << "start " << c.start.x << ", " << c.start.y << ", " << c.start.theta);
    EXPECT_TRUE(sim::reached_goal(r.summary))
        << r.summary.final_pose_error.distance() << " m, " << r.summary.final_pose_error.heading
        << " rad, nearest the border " << r.summary.min_border << " px";
    const S step = c.law.limits.max_acceleration / c.frame_rate * S(1.0001);
    S largest_step = S(0), fastest = S(0);
    for (std::size_t k = 1; k < r.log.size(); ++k)
      largest_step =
          std::max(largest_step, (r.log[k].command - r.log[k - 1].command).cwiseAbs().maxCoeff());
    for (const auto& rec : r.log) fastest = std::max(fastest, rec.command.cwiseAbs().maxCoeff());
    EXPECT_LE(largest_step, step);
    EXPECT_LE(fastest, c.law.limits.max_speed * S(1.0001));
  }
}

TYPED_TEST(ParkTest, ParkingStepAllocatesNothing) {
  using S = TypeParam;
  park::ParkingConfig<S, 4> config;
  config.layout = paper_layout<S>();
  sim::CameraSensor<S, 4> sensor({config.camera, {}, S(0)}, 1);
  const auto goal_frame = sensor.ideal(sim::Target<S, 4>{config.layout.points}, {}, config.mount);
  const auto goal = park::Parking<S, 4>::goal_from_pixels(config, goal_frame.pixels);
  ASSERT_TRUE(goal.ok());
  park::Parking<S, 4> parking(config, goal.pose);
  ASSERT_EQ(parking.configuration_problem(), Status::ok);
  const auto frame =
      sensor.ideal(sim::Target<S, 4>{config.layout.points}, {S(-1), S(0.2), S(-0.1)}, config.mount);
  AllocationCounter counter;
  Status last_seen = Status::ok;
  for (int i = 0; i < 5; ++i) last_seen = parking.step(&frame.pixels).command().status;
  const int coasting = parking.step(nullptr).belief.coasting_frames;
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(last_seen, Status::ok);
  EXPECT_EQ(coasting, 1) << "a frame without dots: the filter coasts";
}

/// The paper's layout seen by an ideal camera with no command delay (the robots below move by
/// each command at once), and the goal taught from its view at (0, 0, 0).
template <class S> struct IdealCameraTask {
  park::ParkingConfig<S, 4> config = [] {
    park::ParkingConfig<S, 4> c;
    c.layout = paper_layout<S>();
    c.command_delay_frames = 0;
    return c;
  }();
  pose::PlanarPoseEstimator<S, 4> camera{config.layout, config.mount, config.camera};
  pose::PlanarPoseEstimate<S> goal =
      park::Parking<S, 4>::goal_from_pixels(config, camera.predicted_pixels({S(0), S(0), S(0)}));
};

// Entering settle, the estimate restarts from the frames at rest: stop_frames after the first
// zero command reaches the wheels (the motors' lag), the filter starts again from that frame's
// fit, and then from the fit of the frames' mean.
TYPED_TEST(ParkTest, SettlingRestartsTheEstimateFromTheFramesAtRest) {
  using S = TypeParam;
  IdealCameraTask<S> task;
  ASSERT_TRUE(task.goal.ok());
  auto& [config, camera, goal] = task;
  park::Parking<S, 4> parking(config, goal.pose);
  ASSERT_EQ(parking.configuration_problem(), Status::ok);
  const DiffDrive<double> robot = config.robot.template cast<double>();
  Pose2<double> pose{-0.3, 0.0, 0.0};
  int settled_at = -1, stopped_at = -1, restarted_at = -1;
  for (int k = 0; k < 30 * 30 && restarted_at < 0; ++k) {
    const Features<S, 4> pixels = camera.predicted_pixels({S(pose.x), S(pose.y), S(pose.theta)});
    const auto step = parking.step(&pixels);
    if (settled_at >= 0 && step.update == pose::PoseUpdate::started) restarted_at = k;
    if (settled_at < 0 && step.park.mode == ParkMode::settle) settled_at = k;
    if (settled_at >= 0 && stopped_at < 0 && step.command().wheels.isZero()) stopped_at = k;
    const Vec2<double> u =
        robot.unicycle_from_wheels(step.command().wheels.template cast<double>());
    pose = odometry_step(pose, u(0), u(1), double(config.law.period));
  }
  ASSERT_GE(settled_at, 0) << "never settled";
  ASSERT_GE(stopped_at, settled_at);
  EXPECT_EQ(restarted_at, stopped_at + config.command_delay_frames + config.stop_frames + 1);

  // At rest the estimate is the fit of the mean pixels: after 4 frames, 1/4 of one's covariance.
  const Features<S, 4> pixels = camera.predicted_pixels({S(pose.x), S(pose.y), S(pose.theta)});
  const auto first = parking.filter().covariance();
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(parking.step(&pixels).command().wheels.isZero()) << k;
  EXPECT_TRUE(near(Mat3<S>(parking.filter().covariance() * S(4)), first,
                   double(first.norm()) * (sizeof(S) == 4 ? 1e-3 : 1e-9)));

  for (const int stop_frames : {-1, park::Parking<S, 4>::max_stop_frames + 1}) {
    config.stop_frames = stop_frames;
    EXPECT_EQ((park::Parking<S, 4>(config, goal.pose).configuration_problem()),
              Status::invalid_configuration)
        << stop_frames;
  }
}

// While the focal length is unlearned the robot stays at rest until the first view of a rest has
// been searched (FocalScaleSearch, focal_fits_per_frame fits a frame, about 27 in all); taking
// the focal lengths as given, it drives at once.
TYPED_TEST(ParkTest, TheFirstViewOfTheFocalLengthIsSearchedAtRest) {
  using S = TypeParam;
  IdealCameraTask<S> task;
  ASSERT_TRUE(task.goal.ok());
  const auto first_drive = [&](S focal_sigma) {
    park::ParkingConfig<S, 4> config = task.config;
    config.focal_sigma = focal_sigma;
    park::Parking<S, 4> parking(config, task.goal.pose);
    const Features<S, 4> pixels = task.camera.predicted_pixels({S(-1), S(0.25), S(-0.2)});
    for (int k = 0; k < 30; ++k)
      if (!parking.step(&pixels).command().wheels.isZero()) return k;
    return -1;
  };
  const int trusted = first_drive(S(0));
  const int learning = first_drive(S(0.2));
  ASSERT_GE(trusted, 0);
  EXPECT_LE(trusted, 1);
  const int search_frames = learning - trusted;
  constexpr int fits = park::Parking<S, 4>::focal_fits_per_frame;
  EXPECT_GE(search_frames, 20 / fits) << learning;
  EXPECT_LE(search_frames, 40 / fits) << learning;
}

// Far to the side, the view from the other side of the target's normal explains the pixels
// nearly as well (0.125 px RMS, exact pixels; planar_pose_test). Told that the noise is 0.5 px,
// the start waits at rest, ambiguous_pose and zero wheels, until the mean of the frames tells
// the two apart (2N·rms²/σ² = 0.5 per frame, against min_flip_margin 9: the 18th frame), and
// then starts on the true side.
TYPED_TEST(ParkTest, AStartThatTheFlippedViewExplainsAlikeWaits) {
  using S = TypeParam;
  IdealCameraTask<S> task;
  ASSERT_TRUE(task.goal.ok());
  task.config.pose.pixel_sigma = S(0.5);
  park::Parking<S, 4> parking(task.config, task.goal.pose);
  const Features<S, 4> pixels = task.camera.predicted_pixels({S(-2), S(-0.4), S(-0.19)});
  int started_at = -1;
  for (int k = 0; k < 40 && started_at < 0; ++k) {
    const auto step = parking.step(&pixels);
    if (step.belief.started) {
      started_at = k;
      EXPECT_NEAR(double(step.belief.pose.y), -0.4, 0.01) << "on the true side";
    } else {
      EXPECT_EQ(step.measurement.status, Status::ambiguous_pose) << k;
      EXPECT_TRUE(step.command().wheels.isZero()) << k;
      EXPECT_EQ(step.park.mode, ParkMode::wait) << k;
    }
  }
  EXPECT_NEAR(started_at, 17, 2);
}

// At rest, a frame with a non-finite pixel or a dot 20 px off (a misdetection) stays out of the
// mean: the next frame's estimate is the same. Three frames of another view in a row start a
// new mean there.
TYPED_TEST(ParkTest, AFrameAtRestThatIsNotTheViewStaysOutOfTheMean) {
  using S = TypeParam;
  IdealCameraTask<S> task;
  ASSERT_TRUE(task.goal.ok());
  task.config.law.max_settle_time = S(100);
  park::Parking<S, 4> parking(task.config, task.goal.pose);
  const Pose2<S> at{S(-0.001), S(0.003), S(0)};  // within the tolerance: it settles and parks
  const Features<S, 4> pixels = task.camera.predicted_pixels(at);
  for (int k = 0; k < 10; ++k) {
    const auto step = parking.step(&pixels);
    ASSERT_TRUE(step.command().wheels.isZero()) << k;
  }
  const Pose2<S> before = parking.filter().pose();
  const auto same_estimate = [&] {
    const auto step = parking.step(&pixels);
    EXPECT_TRUE(step.measurement.ok());
    return std::abs(double(parking.filter().pose().y - before.y)) < 1e-6 &&
           std::abs(double(parking.filter().pose().theta - before.theta)) < 1e-6;
  };
  Features<S, 4> bad = pixels;
  bad(3) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(parking.step(&bad).measurement.status, Status::non_finite_input);
  EXPECT_TRUE(same_estimate()) << "after a NaN frame";
  bad = pixels;
  bad(2) += S(20);
  EXPECT_FALSE(parking.step(&bad).measurement.ok());
  EXPECT_TRUE(same_estimate()) << "after a misdetection";
  // The view changed: a new mean after three frames.
  const Pose2<S> moved{S(-0.05), S(0.004), S(0.02)};
  const Features<S, 4> other = task.camera.predicted_pixels(moved);
  pose::PlanarPoseEstimate<S> last;
  for (int k = 0; k < 3; ++k) last = parking.step(&other).measurement;
  ASSERT_TRUE(last.ok());
  EXPECT_NEAR(double(last.pose.x), -0.05, 1e-3);
  EXPECT_NEAR(double(last.pose.theta), 0.02, 1e-3);
}

// The focal length re-estimated at rest (focal_scale.hpp): the model's is 480 px, the camera's
// 600 px, and the goal is taught where the view is oblique (the paper's start), so that one frame
// there tells the scale. The robot stands at the goal, parked, the wheels still.
template <class S> struct ShortFocalTask {
  park::ParkingConfig<S, 4> config = [] {
    park::ParkingConfig<S, 4> c;
    c.layout = paper_layout<S>();
    c.camera = {S(480), S(480), S(320), S(240)};
    c.pose.pixel_sigma = S(0.05);
    c.command_delay_frames = 0;
    return c;
  }();
  Pose2<S> goal{S(-1), S(0.25), S(-0.2)};
  Features<S, 4> seen(const Pose2<S>& pose, S focal = S(600)) const {
    return pose::PlanarPoseEstimator<S, 4>(config.layout, config.mount,
                                           {focal, focal, S(320), S(240)})
        .predicted_pixels(pose);
  }
};

/// One view is not enough (a principal point's error bends the focal scale alike); a second view,
/// 0.4° turned, that agrees sets it, and the taught goal moves to where the true camera put it.
TYPED_TEST(ParkTest, AFocalLengthThatTwoViewsAgreeOnIsUsed) {
  using S = TypeParam;
  const ShortFocalTask<S> task;
  park::Parking<S, 4> parking(task.config, task.seen(task.goal));
  ASSERT_EQ(parking.configuration_problem(), Status::ok);
  EXPECT_GT(std::abs(double(parking.law().goal().x) + 1), 0.1) << "480 px puts the goal off";
  const Features<S, 4> first = task.seen(task.goal);
  for (int k = 0; k < 16; ++k) ASSERT_TRUE(parking.step(&first).command().wheels.isZero()) << k;
  EXPECT_EQ(parking.focal_scale().scale, S(1)) << "one view";
  const Features<S, 4> second = task.seen({task.goal.x, task.goal.y, task.goal.theta + S(0.007)});
  for (int k = 0; k < 16; ++k) ASSERT_TRUE(parking.step(&second).command().wheels.isZero()) << k;
  const double sigma = std::sqrt(double(parking.focal_scale().variance));
  EXPECT_LT(sigma, 0.02);
  EXPECT_NEAR(double(parking.focal_scale().scale), 1.25, 3 * sigma);
  const Pose2<S>& goal = parking.law().goal();
  EXPECT_NEAR(double(goal.x), -1.0, 0.02);
  EXPECT_NEAR(double(goal.y), 0.25, 0.01);
  EXPECT_NEAR(double(goal.theta), -0.2, 0.01);
  EXPECT_EQ(parking.estimator().camera().px, parking.focal_scale().scale * S(480));
}

/// A second view that sees the model's focal length (a model error a focal scale does not
/// explain) leaves the configured focal lengths in use, and later views change nothing.
TYPED_TEST(ParkTest, ViewsThatDisagreeOnTheFocalLengthLeaveTheConfiguredOne) {
  using S = TypeParam;
  const ShortFocalTask<S> task;
  park::Parking<S, 4> parking(task.config, task.seen(task.goal));
  const Pose2<S> turned{task.goal.x, task.goal.y, task.goal.theta + S(0.007)};
  const Features<S, 4> views[] = {task.seen(task.goal), task.seen(turned, S(480)),
                                  task.seen(task.goal), task.seen(turned)};
  for (const auto& view : views)
    for (int k = 0; k < 16; ++k) EXPECT_EQ(parking.step(&view).command().status, Status::ok);
  EXPECT_EQ(parking.focal_scale().scale, S(1));
  EXPECT_EQ(parking.estimator().camera().px, S(480));
  // Without the disagreement the same views would have set it (the test above).
  park::ParkingConfig<S, 4> trusted = task.config;
  trusted.focal_sigma = S(0);
  park::Parking<S, 4> fixed(trusted, task.seen(task.goal));
  for (const auto& view : {views[0], views[3]})
    for (int k = 0; k < 16; ++k) EXPECT_EQ(fixed.step(&view).command().status, Status::ok);
  EXPECT_EQ(fixed.focal_scale().scale, S(1)) << "focal_sigma = 0 takes the focal lengths as given";
  trusted.focal_sigma = S(-1);
  EXPECT_EQ((park::Parking<S, 4>(trusted, task.goal).configuration_problem()),
            Status::invalid_configuration);
}

/// The closed loop with the model's focal length 20 % short (480 px for 600): the robot learns it
/// from a frame driving and one at rest, and parks on the true pose, every dot kept 10 px inside.
/// With the focal length taken as given (focal_sigma = 0) the same starts lose the dots.
TYPED_TEST(ParkTest, ParksWithTheFocalLengthTwentyPercentShort) {
  using S = TypeParam;
  for (const Pose2<S> start : {Pose2<S>{S(-1), S(0), S(-0.3)}, Pose2<S>{S(-1.4), S(0.1), S(0)}}) {
    auto c = park_scenario<S>(start);
    c.assumed.intrinsics.px *= S(0.8);
    c.assumed.intrinsics.py *= S(0.8);
    const auto r = sim::run<S, 4>(c);
    EXPECT_TRUE(sim::reached_goal(r.summary))
        << r.summary.final_pose_error.distance() << " m, " << r.summary.final_pose_error.heading
        << " rad, " << r.summary.min_border << " px";
    EXPECT_NEAR(double(r.log.back().focal_scale), 1.25, 5e-3);
    const auto learned = std::find_if(r.log.begin(), r.log.end(),
                                      [](const auto& row) { return row.focal_scale != S(1); });
    ASSERT_NE(learned, r.log.end());
    EXPECT_LT(learned->t, S(2)) << "learned within the first two seconds";
    c.parking.focal_sigma = S(0);
    const auto fixed = sim::run<S, 4>(c);
    EXPECT_FALSE(sim::reached_goal(fixed.summary));
    EXPECT_LT(fixed.summary.min_border, S(10));
  }
}

/// One camera frame a step; the dots are seen as an ideal camera at `pose` would see them, unless
/// the frame number is in `hidden`.
template <class S> struct ProjectingWorld {
  const pose::PlanarPoseEstimator<S, 4>* camera;
  Intrinsics<S> intrinsics;
  Pose2<double> pose;
  std::uint32_t frame = 0;
  std::uint32_t hidden = ~0u;
  std::array<std::uint8_t, 4> pixels{};
  hal::IoStatus next_frame(std::chrono::nanoseconds, hal::CameraFrame& f) {
    f = {vision::GrayImageView(pixels.data(), 2, 2), std::chrono::milliseconds(33) * frame, frame};
    ++frame;
    return hal::IoStatus::ok;
  }
  bool operator()(const hal::CameraFrame& f, Features<S, 4>& s) const {
    if (f.sequence == hidden) return false;
    const Pose2<S> p{S(pose.x), S(pose.y), S(pose.theta)};
    s = intrinsics.template normalized_features<4>(camera->predicted_pixels(p));
    return true;
  }
};

// Parking as the servo loop's law: it parks through servo_step, and a frame without the dots
// (which servo_step answers with a stop) keeps the estimate and restarts from rest.
TYPED_TEST(ParkTest, AsAServoLawItParksAndRestartsFromRestAfterAStop) {
  using S = TypeParam;
  IdealCameraTask<S> task;
  ASSERT_TRUE(task.goal.ok());
  const auto& [config, camera, goal] = task;
  loop::ParkingServoLaw<S, 4> law(config, goal.pose);
  static_assert(loop::ServoLaw<loop::ParkingServoLaw<S, 4>>);
  // Taught by its image instead, it parks at the same goal.
  const loop::ParkingServoLaw<S, 4> taught(config, camera.predicted_pixels({S(0), S(0), S(0)}));
  ASSERT_EQ(taught.configuration_problem(), Status::ok);
  EXPECT_EQ(taught.parking().law().goal().x, goal.pose.x);
  EXPECT_EQ(taught.parking().law().goal().y, goal.pose.y);
  EXPECT_EQ(taught.parking().law().goal().theta, goal.pose.theta);
  ProjectingWorld<S> world{&camera, config.camera, {-0.9, 0.2, -0.1}};
  world.hidden = 45;
  loop::NoWheels<S> wheels;
  const S period = config.law.period;
  const DiffDrive<double> robot = config.robot.template cast<double>();
  WheelSpeeds<S> before = WheelSpeeds<S>::Zero();
  int k = 0;
  for (; k < 30 * 30 && !law.at_goal(); ++k) {
    const auto r = loop::servo_step(world, world, law, wheels, std::chrono::milliseconds(100));
    if (k == 45) {
      EXPECT_EQ(r.outcome, loop::StepOutcome::dots_lost);
      EXPECT_TRUE(wheels.last.isZero());
      EXPECT_GT(before.cwiseAbs().maxCoeff(), S(1)) << "it was driving";
    } else {
      ASSERT_EQ(r.outcome, loop::StepOutcome::driving) << "step " << k;
    }
    if (k == 46) {
      EXPECT_TRUE(law.last().belief.started) << "the estimate was kept";
      EXPECT_NE(law.last().park.mode, ParkMode::wait);
      EXPECT_LE((wheels.last - before).cwiseAbs().maxCoeff(),
                config.law.limits.max_acceleration * period * S(1.0001))
          << "restarted from rest within the acceleration limit";
    }
    before = wheels.last;
    const Vec2<double> u = robot.unicycle_from_wheels(wheels.last.template cast<double>());
    world.pose = odometry_step(world.pose, u(0), u(1), double(period));
  }
  EXPECT_TRUE(law.at_goal()) << "not parked after " << k << " steps";
  EXPECT_LT(std::hypot(world.pose.x, world.pose.y), 0.01);
  EXPECT_LT(std::abs(world.pose.theta), 0.01745);
}

}  // namespace
}  // namespace ibvs::test
