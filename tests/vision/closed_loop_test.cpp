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

/// Runs 20 s of the loop. from_frames: features from the rendered frame through the tracker
/// (in S); otherwise the exact projections of the disc centres.
template <class S> LoopResult run_loop(const Scenario& sc, bool from_frames) {
  const Intrinsics<double>& K = vga_intrinsics();
  sim::DotRenderOptions<double> o;
  o.background = 205, o.dot = 35, o.noise_sigma = 2.0, o.blur_sigma = 0.4;
  sim::DotRenderer<double> renderer(o, 5);
  vision::GrayImage frame(640, 480);
  std::array<sim::DotTruth<double>, 4> truth{};

  // Teach by showing: the desired features are measured the same way at the goal.
  renderer.render(frame.mutable_view(), K, camera_in_world(sc, sc.goal), Eigen::Vector3d::UnitX(),
                  sc.discs, truth);
  std::array<Vec2<S>, 4> ideal_goal{};
  for (std::size_t i = 0; i < 4; ++i) ideal_goal[i] = truth[i].projected_centre.cast<S>();
  vision::DotTracker<S, 4> tracker({}, 640);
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

  renderer.render(frame.mutable_view(), K, camera_in_world(sc, sc.start), Eigen::Vector3d::UnitX(),
                  sc.discs, truth);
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
    renderer.render(from_frames ? frame.mutable_view() : tiny.mutable_view(), K,
                    camera_in_world(sc, pose), Eigen::Vector3d::UnitX(), sc.discs, truth);
    Features<S, 4> pixels;
    if (from_frames) {
      if (tracker.track(frame.view()) != vision::TrackingStatus::all_tracked) {
        ++r.frames_incomplete;
        continue;  // no complete features: the robot stands still this period
      }
      pixels = tracker.pixels();
    } else {
      for (int i = 0; i < 4; ++i)
        pixels.template segment<2>(2 * i) = truth[std::size_t(i)].projected_centre.cast<S>();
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

}  // namespace
}  // namespace ibvs::test
