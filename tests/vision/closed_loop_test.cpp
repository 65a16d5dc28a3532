// The closed loop run from rendered frames through the tracker instead of ideal projections, on
// the paper-like scenario of the simulator (four dots at the corners of a 0.2 m square on the
// wall x = 1.1 m at the camera's height, goal facing the wall 1 m away, start 1 m farther back,
// 0.25 m to the left, turned 0.2 rad right). Built from the core only (law, kinematics, camera
// mount) and the renderer, so it does not depend on the simulator's own types.
#include <array>
#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

#include <ibvs/ibvs_law.hpp>
#include <ibvs/kinematics.hpp>
#include <ibvs/park/parking.hpp>
#include <ibvs/sim/dot_renderer.hpp>
#include <ibvs/sim/simulated_camera.hpp>
#include <ibvs/twist.hpp>
#include <ibvs/vision/dot_tracker.hpp>

#include "vision_test_support.hpp"

namespace ibvs::test {
namespace {

struct Scenario {
  DiffDrive<double> robot{0.03, 0.20};
  CameraMount<double> mount = CameraMount<double>::forward_looking(Eigen::Vector3d(0.1, 0, 0.2));
  std::array<sim::Disc<double>, 4> discs{{{{1.1, 0.1, 0.3}, 0.02},
                                          {{1.1, -0.1, 0.3}, 0.02},
                                          {{1.1, -0.1, 0.1}, 0.02},
                                          {{1.1, 0.1, 0.1}, 0.02}}};
  Pose2<double> start{-1, 0.25, -0.2};
  Pose2<double> goal{0, 0, 0};
  double rate = 30;
};

sim::CameraPose<double> camera_in_world(const Scenario& sc, const Pose2<double>& p) {
  return sim::camera_pose_in_world(p, sc.mount);
}

struct LoopResult {
  Pose2<double> final_pose;
  double first_error = NAN;  ///< ‖s − s*‖ in normalized coordinates, from the measured features
  double final_error = NAN;
  int frames_incomplete = 0;
  int steps = 0;
};

/// The loops' camera: the renderer (noise σ = 2, blur 0.4 px), its frame, and the true
/// projections of the disc centres of the last shot.
struct RenderedCamera {
  sim::DotRenderer<double> renderer{options(), 5};
  vision::GrayImage frame{640, 480};
  std::array<sim::DotTruth<double>, 4> truth{};

  static sim::DotRenderOptions<double> options() {
    sim::DotRenderOptions<double> o;
    o.background = 205;
    o.dot = 35;
    o.noise_sigma = 2.0;
    o.blur_sigma = 0.4;
    return o;
  }

  /// Renders the view from `pose` (into a 1×1 image when only the truth is wanted) and returns
  /// the true centres in S.
  template <class S> std::array<Vec2<S>, 4> shoot(const Scenario& sc, const Pose2<double>& pose,
                                                  vision::GrayImage* into = nullptr) {
    vision::GrayImage& image = into ? *into : frame;
    EXPECT_EQ(renderer.render(image.mutable_view(), vga_intrinsics(), camera_in_world(sc, pose),
                              Eigen::Vector3d::UnitX(), sc.discs, truth),
              sim::RenderStatus::ok);
    std::array<Vec2<S>, 4> centres{};
    for (std::size_t i = 0; i < 4; ++i) centres[i] = truth[i].projected_centre.cast<S>();
    return centres;
  }
};

/// Runs 20 s of the loop. from_frames: features from the rendered frame through the tracker
/// (in S); otherwise the exact projections of the disc centres.
template <class S> LoopResult run_loop(const Scenario& sc, bool from_frames) {
  const Intrinsics<double>& K = vga_intrinsics();
  RenderedCamera camera;
  vision::GrayImage& frame = camera.frame;
  // Teach by showing: the desired features are measured the same way at the goal.
  const std::array<Vec2<S>, 4> ideal_goal = camera.shoot<S>(sc, sc.goal);
  vision::DotTracker<S, 4> tracker({}, {.max_width = 640});
  Features<S, 4> pixels_star;
  if (from_frames) {
    EXPECT_EQ(tracker.initialise(frame.view(), ideal_goal), vision::InitStatus::ok);
    pixels_star = tracker.pixels();
  } else {
    for (int i = 0; i < 4; ++i) pixels_star.template segment<2>(2 * i) = ideal_goal[std::size_t(i)];
  }
  const Intrinsics<S> Ks = K.cast<S>();
  const Features<S, 4> s_star = Ks.template normalized_features<4>(pixels_star);
  Depths<S, 4> Z_star;
  for (int i = 0; i < 4; ++i) Z_star(i) = S(1.0);  // the camera is 1 m from the wall at the goal

  LawOptions<S> lo;
  lo.inversion = Inversion::joint;
  lo.gain = Gain<S>::constant(S(0.5));
  lo.limits.max_speed = S(10);
  lo.limits.max_acceleration = S(20);
  lo.period = S(1.0 / sc.rate);
  IbvsLaw<S, 4> law(sc.robot.cast<S>(), sc.mount.cast<S>(), s_star, Z_star, lo);
  EXPECT_EQ(law.configuration_problem(), Status::ok);

  camera.shoot<S>(sc, sc.start);
  if (from_frames) {
    std::array<Vec2<S>, 4> desired_order{};
    for (std::size_t i = 0; i < 4; ++i) desired_order[i] = ideal_goal[i];
    EXPECT_EQ(tracker.initialise(frame.view(), desired_order), vision::InitStatus::ok);
  }

  LoopResult r;
  Pose2<double> pose = sc.start;
  const double dt = 1.0 / sc.rate;
  vision::GrayImage tiny(1, 1);  // the ideal loop needs the truth only, not the pixels
  for (int k = 0; k < int(20 * sc.rate); ++k) {
    const std::array<Vec2<S>, 4> centres = camera.shoot<S>(sc, pose, from_frames ? nullptr : &tiny);
    Features<S, 4> pixels;
    if (from_frames) {
      if (tracker.track(frame.view()) != vision::TrackingStatus::all_tracked) {
        ++r.frames_incomplete;
        continue;  // no complete features: the robot stands still this period
      }
      pixels = tracker.pixels();
    } else {
      for (int i = 0; i < 4; ++i) pixels.template segment<2>(2 * i) = centres[std::size_t(i)];
    }
    const Features<S, 4> s = Ks.template normalized_features<4>(pixels);
    const Command<S> cmd = law.step(s);
    EXPECT_EQ(cmd.status, Status::ok) << "step " << k;
    const Vec2<double> u = sc.robot.unicycle_from_wheels(cmd.wheels.template cast<double>());
    pose = odometry_step(pose, u(0), u(1), dt);
    r.final_error = double((s - s_star).norm());
    if (r.steps == 0) r.first_error = r.final_error;
    ++r.steps;
  }
  r.final_pose = pose;
  return r;
}

/// The parking law on the same rendered frames and tracker: taught at the goal, then run until it
/// has been parked for a second (at most 30 s). Returns the true final pose.
template <class S> Pose2<double> run_parking(const Scenario& sc, int& frames_incomplete) {
  const Intrinsics<double>& K = vga_intrinsics();
  RenderedCamera camera;
  const vision::GrayImage& frame = camera.frame;
  const std::array<Vec2<S>, 4> ideal_goal = camera.shoot<S>(sc, sc.goal);
  vision::DotTracker<S, 4> tracker({}, {.max_width = 640});
  EXPECT_EQ(tracker.initialise(frame.view(), ideal_goal), vision::InitStatus::ok);

  park::ParkingConfig<S, 4> config;
  for (int i = 0; i < 4; ++i)
    config.layout.points.col(i) = sc.discs[std::size_t(i)].centre.cast<S>();
  config.robot = sc.robot.cast<S>();
  config.mount = sc.mount.cast<S>();
  config.camera = K.cast<S>();
  config.pose.pixel_sigma = S(0.05);
  config.law.period = S(1.0 / sc.rate);
  config.command_delay_frames = 0;  // this loop applies each command at once
  const auto goal = park::Parking<S, 4>::goal_from_pixels(config, tracker.pixels());
  EXPECT_EQ(goal.status, Status::ok);
  park::Parking<S, 4> parking(config, goal.pose);

  camera.shoot<S>(sc, sc.start);
  EXPECT_EQ(tracker.initialise(frame.view(), ideal_goal), vision::InitStatus::ok);
  Pose2<double> pose = sc.start;
  int parked_frames = 0;
  for (int k = 0; k < int(30 * sc.rate) && parked_frames < int(sc.rate); ++k) {
    camera.shoot<S>(sc, pose);
    const bool seen = tracker.track(frame.view()) == vision::TrackingStatus::all_tracked;
    frames_incomplete += !seen;
    const Features<S, 4> pixels = tracker.pixels();
    const auto step = parking.step(seen ? &pixels : nullptr);
    EXPECT_EQ(step.command().status, Status::ok) << "step " << k;
    parked_frames = step.park.outcome == park::ParkOutcome::parked ? parked_frames + 1 : 0;
    const Vec2<double> u =
        sc.robot.unicycle_from_wheels(step.command().wheels.template cast<double>());
    pose = odometry_step(pose, u(0), u(1), 1.0 / sc.rate);
  }
  EXPECT_EQ(parked_frames, int(sc.rate)) << "not parked within 30 s";
  return pose;
}

template <class S> class ClosedLoop : public ::testing::Test {};
TYPED_TEST_SUITE(ClosedLoop, Scalars);

TYPED_TEST(ClosedLoop, RenderedFramesThroughTheTrackerConvergeLikeIdealProjections) {
  using S = TypeParam;
  const Scenario sc;
  const LoopResult ideal = run_loop<S>(sc, false);
  const LoopResult seen = run_loop<S>(sc, true);
  EXPECT_EQ(seen.frames_incomplete, 0);
  // The joint law brings the error down by more than 30× in 20 s from this start with ideal
  // features (it is still creeping on the lateral offset, Brockett's limit, design.md) ...
  EXPECT_LT(ideal.final_error, ideal.first_error / 30);
  // ... and with the features measured in rendered frames it does the same, to within a
  // twentieth of a pixel (1 pixel = 1/600 ≈ 1.7e-3 in normalized units) ...
  EXPECT_LT(seen.final_error, seen.first_error / 30);
  EXPECT_NEAR(seen.final_error, ideal.final_error, 1e-4);
  // ... and the robot ends where the ideal loop puts it.
  EXPECT_NEAR(seen.final_pose.x, ideal.final_pose.x, 0.01);
  EXPECT_NEAR(seen.final_pose.y, ideal.final_pose.y, 0.01);
  EXPECT_NEAR(seen.final_pose.theta, ideal.final_pose.theta, 0.01);
  std::printf(
      "ideal: pose (%.4f, %.4f, %.4f) |e| %.2e -> %.2e; rendered: pose (%.4f, %.4f, %.4f) |e| %.2e "
      "-> %.2e\n",
      ideal.final_pose.x, ideal.final_pose.y, ideal.final_pose.theta, ideal.first_error,
      ideal.final_error, seen.final_pose.x, seen.final_pose.y, seen.final_pose.theta,
      seen.first_error, seen.final_error);
}

/// The target: from the paper start, through rendered frames, the detector and the
/// tracker, the parking law parks within 1 cm and 1° of the TRUE goal pose.
TYPED_TEST(ClosedLoop, ParkingFromRenderedFramesParksOnTheTruePose) {
  using S = TypeParam;
  const Scenario sc;
  int incomplete = 0;
  const Pose2<double> end = run_parking<S>(sc, incomplete);
  EXPECT_EQ(incomplete, 0);
  const Pose2<double> e = relative_pose(sc.goal, end);
  EXPECT_LT(std::hypot(e.x, e.y), 0.01);
  EXPECT_LT(std::abs(e.theta), 0.01745);
  std::printf("parking from rendered frames: true final error (%.4f m, %.4f m, %.4f rad)\n", e.x,
              e.y, e.theta);
}

}  // namespace
}  // namespace ibvs::test
