// The planar pose estimator against ground truth: exact answers from exact pixels over random
// poses, mounts and layouts, a covariance that matches the error under pixel noise, the mean of
// frames, the flipped view's second minimum, the Jacobian against finite differences, the focal
// length's scale fitted with the pose, and degenerate input refused with a named status.
#include <cmath>
#include <optional>
#include <ibvs/pose/focal_scale.hpp>
#include <ibvs/pose/planar_pose.hpp>
#include <ibvs/sim/camera_sensor.hpp>
#include <ibvs/sim/target.hpp>
#include <random>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using pose::PlanarPoseEstimator;
using pose::TargetLayout;

/// A scene in double: the layout (dots on a wall, possibly turned), the mount, the intrinsics.
struct Scene {
  TargetLayout<double, 4> layout;
  CameraMount<double> mount = CameraMount<double>::forward_looking({0.1, 0, 0.2});
  Intrinsics<double> camera{600, 600, 320, 240};

  static Scene paper() {
    Scene sc;
    sc.layout.points = sim::Target<double, 4>::four_dot_square(1.1, 0.2, 0.2).points;
    return sc;
  }

  /// The exact pixels from `p`; false when a dot is behind the camera or out of the image.
  bool pixels(const Pose2<double>& p, Features<double, 4>& uv, double border = 0) const {
    for (int i = 0; i < 4; ++i) {
      const Vec3<double> c = pose::world_to_camera<double>(layout.points.col(i), p, mount);
      if (c.z() < 0.05) return false;
      uv.segment<2>(2 * i) = camera.pixel(Vec2<double>(c.x() / c.z(), c.y() / c.z()));
      if (uv(2 * i) < border || uv(2 * i) > 640 - border || uv(2 * i + 1) < border ||
          uv(2 * i + 1) > 480 - border)
        return false;
    }
    return true;
  }

  template <class S> PlanarPoseEstimator<S, 4> estimator(pose::PlanarPoseOptions<S> o = {}) const {
    return {layout.cast<S>(), mount.cast<S>(), camera.cast<S>(), o};
  }
};

/// A random scene and a pose that sees it: a wall of four dots (a 0.1-0.4 m square, jittered, its
/// normal turned by up to ±0.5 rad) 0.6-3 m ahead, a mount pitched by up to ±15°.
rc::Gen<std::pair<Scene, Pose2<double>>> seen_scene() {
  return rc::gen::exec([] {
    Scene sc;
    const double side = *real(0.1, 0.4);
    const double turn = *real(-0.5, 0.5);
    const double height = *real(0.1, 0.5);
    const double pitch = *real(-0.26, 0.26);
    Eigen::Matrix<double, 2, 4> ru;
    ru << -1, 1, 1, -1, 1, 1, -1, -1;
    ru *= side / 2;
    ru += side * 0.15 * Eigen::Matrix<double, 2, 4>::Random();  // not a perfect square
    ru.row(1).array() += height;
    auto wall = TargetLayout<double, 4>::on_wall(ru, 0.0);
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    sc.layout.points = Rz * wall.points;
    sc.mount.rotation =
        Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() * sc.mount.rotation;
    sc.mount.translation = Vec3<double>(*real(-0.1, 0.15), *real(-0.05, 0.05), *real(0.1, 0.4));
    const double distance = *real(0.6, 3.0);
    const double bearing = *real(-0.6, 0.6);  // where the robot stands, seen from the wall
    const Pose2<double> p{-distance * std::cos(bearing + turn),
                          -distance * std::sin(bearing + turn), turn + bearing + *real(-0.3, 0.3)};
    Features<double, 4> uv;
    RC_PRE(sc.pixels(p, uv, 5.0));
    return std::make_pair(sc, p);
  });
}

template <class S> double position_error(const Pose2<S>& a, const Pose2<double>& b) {
  return std::hypot(double(a.x) - b.x, double(a.y) - b.y);
}
template <class S> double heading_error(const Pose2<S>& a, const Pose2<double>& b) {
  return std::abs(wrap_angle<double>(double(a.theta) - b.theta));
}

template <class S> class PlanarPoseTest : public ::testing::Test {};
TYPED_TEST_SUITE(PlanarPoseTest, Scalars);

/// Exact pixels give the pose back to within what the scalar resolves.
/// From exact pixels: Levenberg–Marquardt stops on its step, not at the last bit; in double it
/// was once 3.7e-8 m off at 1.8 m (clang -O1).
template <class S> constexpr double exact_tolerance() { return sizeof(S) == 4 ? 2e-3 : 1e-7; }

TYPED_TEST(PlanarPoseTest, PaperStartFromExactPixels) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  const Pose2<double> truth{-1.0, 0.25, -0.2};
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels(truth, uv));
  const auto est = sc.estimator<S>();
  ASSERT_EQ(est.configuration_problem(), Status::ok);
  const auto e = est.estimate(uv.cast<S>());
  ASSERT_EQ(e.status, Status::ok);
  EXPECT_LT(position_error(e.pose, truth), exact_tolerance<S>());
  EXPECT_LT(heading_error(e.pose, truth), exact_tolerance<S>());
  EXPECT_LT(e.rms, sizeof(S) == 4 ? 1e-2 : 1e-8);
  // The covariance is symmetric and positive definite, lateral and heading anti-correlated.
  EXPECT_TRUE(near(e.covariance, e.covariance.transpose(), 1e-6));
  EXPECT_GT(e.covariance.determinant(), S(0));
}

TYPED_TEST(PlanarPoseTest, RecoversRandomPosesFromExactPixels) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check("closed-form seed + LM recovers the pose", [] {
    const auto [sc, truth] = *seen_scene();
    Features<double, 4> uv;
    sc.pixels(truth, uv);
    const auto e = sc.estimator<S>().estimate(uv.cast<S>());
    RC_ASSERT(e.status == Status::ok);
    RC_ASSERT(position_error(e.pose, truth) < exact_tolerance<S>() * std::max(1.0, -truth.x));
    RC_ASSERT(heading_error(e.pose, truth) < exact_tolerance<S>());
  }));
}

TYPED_TEST(PlanarPoseTest, SeedNearTheAnswerGivesTheSameAnswer) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check("estimate(pixels, near) = estimate(pixels)", [] {
    const auto [sc, truth] = *seen_scene();
    Features<double, 4> uv;
    sc.pixels(truth, uv);
    const Pose2<S> near{S(truth.x + *real(-0.1, 0.1)), S(truth.y + *real(-0.1, 0.1)),
                        S(truth.theta + *real(-0.1, 0.1))};
    const auto e = sc.estimator<S>().estimate(uv.cast<S>(), near);
    RC_ASSERT(e.status == Status::ok);
    RC_ASSERT(position_error(e.pose, truth) < exact_tolerance<S>() * std::max(1.0, -truth.x));
    RC_ASSERT(heading_error(e.pose, truth) < exact_tolerance<S>());
  }));
}

/// Under Gaussian pixel noise of the σ the estimator assumes, the normalized estimation error
/// (x̂ − x)ᵀP⁻¹(x̂ − x) averages 3 (three unknowns): the covariance is neither optimistic nor
/// pessimistic. 400 draws give the mean to ±0.25 (its standard error is sqrt(6/400) = 0.12).
/// The linearization holds where the valley of lateral offset against heading is straight
/// within σ: 0.1 px at 1-1.5 m from the wall. (At 0.5 px the mean is ≈ 5.7 there: the
/// covariance is optimistic, which the filter's gate allows for.)
TYPED_TEST(PlanarPoseTest, CovarianceMatchesTheErrorUnderNoise) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.1);
  std::uniform_real_distribution<double> u(-1, 1);
  pose::PlanarPoseOptions<S> o;
  o.pixel_sigma = S(0.1);
  const auto est = sc.estimator<S>(o);
  double nees = 0;
  int n = 0;
  while (n < 400) {
    const Pose2<double> truth{-0.25 + 0.25 * u(rng), 0.1 * u(rng), 0.1 * u(rng)};
    Features<double, 4> uv;
    if (!sc.pixels(truth, uv, 10)) continue;
    for (int i = 0; i < 8; ++i) uv(i) += noise(rng);
    const auto e = est.estimate(uv.cast<S>());
    ASSERT_EQ(e.status, Status::ok);
    const Vec3<double> err(double(e.pose.x) - truth.x, double(e.pose.y) - truth.y,
                           wrap_angle<double>(double(e.pose.theta) - truth.theta));
    nees += err.dot(e.covariance.template cast<double>().inverse() * err);
    ++n;
  }
  EXPECT_NEAR(nees / n, 3.0, 0.5);
}

// Why parking at 0.5 px needs time at rest (docs/results.md): what one frame at the goal leaves
// unknown, the orbit about the target (lateral and heading together), is barely better seen from
// anywhere near it. With exact odometry, a second view from farther back along the normal
// tells the lateral offset less than a second frame at the goal, and one from 5-20 cm aside at
// most 10 % more. Information adds: I = Σ⁻¹ of each view, moved to the goal's pose by the
// Jacobian of the view's pose in the goal's, ∂(x, y, θ)_view/∂(x, y, θ)_goal.
TEST(PlanarPoseGeometry, ViewsNearTheGoalAddLittleToItsLateralOffset) {
  const Scene sc = Scene::paper();
  pose::PlanarPoseOptions<double> o;
  o.pixel_sigma = 0.5;
  const auto est = sc.estimator<double>(o);
  const auto information = [&](const Pose2<double>& p) {
    Features<double, 4> uv;
    EXPECT_TRUE(sc.pixels(p, uv, 10));
    const auto e = est.estimate(uv, p);
    EXPECT_EQ(e.status, Status::ok);
    return Mat3<double>(e.covariance.inverse());
  };
  const Mat3<double> goal = information({0, 0, 0});
  const double one = std::sqrt(goal.inverse()(1, 1));
  const double two_at_goal = std::sqrt((2 * goal).inverse()(1, 1));
  EXPECT_GT(one, 0.04);  // one frame: the lateral offset to ±4 cm and more
  const auto with_view = [&](const Pose2<double>& v) {
    Mat3<double> M = Mat3<double>::Identity();  // the view's pose against the goal's (θ = 0)
    M(0, 2) = -v.y;
    M(1, 2) = v.x;
    return std::sqrt((goal + M.transpose() * information(v) * M).inverse()(1, 1));
  };
  for (const double back : {0.15, 0.3, 0.5, 0.8})
    EXPECT_GT(with_view({-back, 0, 0}), two_at_goal) << back << " m back";
  for (const double aside : {0.05, 0.1, 0.2})
    EXPECT_GT(with_view({-0.3, aside, std::atan2(-aside, 1.3)}), 0.9 * two_at_goal)
        << aside << " m aside";
}

TYPED_TEST(PlanarPoseTest, JacobianMatchesFiniteDifferences) {
  EXPECT_TRUE(rc::check("∂p_c/∂(x, y, θ) by central differences", [] {
    const auto [sc, truth] = *seen_scene();
    for (int i = 0; i < 4; ++i) {
      const Vec3<double> P = sc.layout.points.col(i);
      const Mat3<double> J = pose::world_to_camera_jacobian<double>(P, truth, sc.mount);
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        Pose2<double> a = truth, b = truth;
        (k == 0 ? a.x : k == 1 ? a.y : a.theta) += h;
        (k == 0 ? b.x : k == 1 ? b.y : b.theta) -= h;
        const Vec3<double> fd = (pose::world_to_camera<double>(P, a, sc.mount) -
                                 pose::world_to_camera<double>(P, b, sc.mount)) /
                                (2 * h);
        RC_ASSERT(near(J.col(k), fd, 1e-7));
      }
    }
  }));
}

TYPED_TEST(PlanarPoseTest, PredictedPixelsAreTheModelsImage) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  const Pose2<double> truth{-0.7, -0.1, 0.1};
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels(truth, uv));
  S depth = 0;
  const auto predicted =
      sc.estimator<S>().predicted_pixels(Pose2<S>{S(truth.x), S(truth.y), S(truth.theta)}, &depth);
  EXPECT_TRUE(near(predicted, uv, sizeof(S) == 4 ? 1e-5 : 1e-12));
  EXPECT_GT(depth, S(1.5));
}

// ---- the mean of frames, and the flipped view ----

/// The mean of n frames of one view fits the same pose with 1/n of one frame's covariance.
TYPED_TEST(PlanarPoseTest, TheMeanOfFramesHasTheCovarianceOfTheMean) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({-0.6, 0.1, -0.1}, uv));
  const auto est = sc.estimator<S>();
  const auto one = est.estimate(uv.cast<S>());
  const auto sixteen = est.estimate_mean(uv.cast<S>(), 16);
  ASSERT_TRUE(one.ok() && sixteen.ok());
  EXPECT_LT(position_error(sixteen.pose, Pose2<double>{-0.6, 0.1, -0.1}), exact_tolerance<S>());
  EXPECT_TRUE(near(Mat3<S>(sixteen.covariance * S(16)), one.covariance,
                   double(one.covariance.norm()) * (sizeof(S) == 4 ? 1e-3 : 1e-9)));
  EXPECT_EQ(est.estimate_mean(uv.cast<S>(), 0).status, Status::invalid_configuration);
}

/// Far to the side of the paper's target, exact pixels also fit the view from the other side
/// of the target's normal, turned the other way, 0.125 px RMS off: a second minimum of the cost.
/// cost_margin is 2N·rms²/σ² of it (the true view's rms is 0), by hand.
TYPED_TEST(PlanarPoseTest, TheFlippedViewIsTheOtherMinimum) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  const Pose2<double> truth{-2.0, -0.4, -0.19};
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels(truth, uv));
  const auto est = sc.estimator<S>();
  const auto e = est.estimate(uv.cast<S>());
  ASSERT_TRUE(e.ok());
  const auto f = est.flipped(uv.cast<S>(), e);
  ASSERT_TRUE(f.has_value());
  ASSERT_TRUE(f->ok());
  EXPECT_GT(f->pose.y, S(0.2)) << "the other side of the normal y = 0";
  EXPECT_LT(f->pose.theta, S(truth.theta)) << "turned the other way, to keep the target in view";
  EXPECT_GT(f->rms, S(0.05));
  // A minimum: seeded there, the fit stays (in float within 1 cm: the valley is flat, and the
  // two minima are 0.7 m apart; armhf float once moved 1.03 mm).
  const double stay = sizeof(S) == 4 ? 1e-2 : 1e-3;
  const auto again = est.estimate(uv.cast<S>(), f->pose);
  EXPECT_LT(position_error(again.pose, Pose2<double>{f->pose.x, f->pose.y, f->pose.theta}), stay);
  const double sigma = 0.1;  // the default pixel_sigma
  EXPECT_NEAR(est.cost_margin(e, *f), 8 * double(f->rms) * double(f->rms) / (sigma * sigma), 0.05);
  EXPECT_GT(est.cost_margin(e, *f), S(9)) << "clearly worse without noise";
  // The true view is its flip's flip.
  const auto back = est.flipped(uv.cast<S>(), *f);
  ASSERT_TRUE(back.has_value());
  EXPECT_LT(position_error(back->pose, truth), stay);
  // In front of the target there is one minimum.
  ASSERT_TRUE(sc.pixels({-0.5, 0.02, 0.0}, uv));
  EXPECT_FALSE(est.flipped(uv.cast<S>(), est.estimate(uv.cast<S>())).has_value());
}

/// cost_margin by hand: rms 0.1 against 0.2 px over 8 coordinates, σ = 0.1 px, so the variance
/// is the larger of 0.01 and the residual's 8·0.01/5 = 0.016; (8·0.04 − 8·0.01)/0.016 = 15. Over
/// 4 frames the variance is a quarter, as in the covariance.
TYPED_TEST(PlanarPoseTest, CostMarginByHand) {
  using S = TypeParam;
  const auto est = Scene::paper().estimator<S>();
  pose::PlanarPoseEstimate<S> a, b;
  a.rms = S(0.1);
  b.rms = S(0.2);
  EXPECT_NEAR(est.cost_margin(a, b), 15.0, 1e-4);
  EXPECT_NEAR(est.cost_margin(a, b, 4), 60.0, 1e-3);
  EXPECT_NEAR(est.cost_margin(b, a), -0.24 / (8 * 0.04 / 5), 1e-4);
  a.rms = S(0);
  EXPECT_NEAR(est.cost_margin(a, b, 4), 8 * 0.04 / (0.01 / 4), 1e-2);
}

/// Dots on the floor have no horizontal normal to flip across.
TYPED_TEST(PlanarPoseTest, AFloorTargetHasNoFlippedView) {
  using S = TypeParam;
  Scene sc = Scene::paper();
  sc.layout.points << 0.8, 1.0, 1.0, 0.8, 0.1, 0.1, -0.1, -0.1, 0, 0, 0, 0;
  sc.mount.rotation =
      Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()).toRotationMatrix() * sc.mount.rotation;
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({0, 0.02, 0.05}, uv));
  const auto est = sc.estimator<S>();
  const auto e = est.estimate(uv.cast<S>());
  ASSERT_TRUE(e.ok());
  EXPECT_FALSE(est.flipped(uv.cast<S>(), e).has_value());
}

// ---- refused input ----

TYPED_TEST(PlanarPoseTest, NonFinitePixelsAreRefused) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({-1, 0, 0}, uv));
  Features<S, 4> bad = uv.cast<S>();
  bad(3) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(sc.estimator<S>().estimate(bad).status, Status::non_finite_input);
  bad(3) = std::numeric_limits<S>::infinity();
  EXPECT_EQ(sc.estimator<S>().estimate(bad).status, Status::non_finite_input);
  EXPECT_EQ(sc.estimator<S>()
                .estimate(uv.cast<S>(), Pose2<S>{std::numeric_limits<S>::quiet_NaN(), 0, 0})
                .status,
            Status::non_finite_input);
}

// A wall layout's principal axes: the least spread is along the wall's normal (x), with no
// spread at all, and the axes are orthonormal.
TYPED_TEST(PlanarPoseTest, AWallLayoutsLeastPrincipalAxisIsItsNormal) {
  using S = TypeParam;
  const TargetLayout<S, 4> layout = Scene::paper().layout.cast<S>();
  EXPECT_NEAR(layout.centre().x(), layout.points(0, 0), tolerance<S>());
  const auto axes = layout.principal_axes();
  EXPECT_NEAR(axes.eigenvalues()(0), S(0), tolerance<S>());
  EXPECT_GT(axes.eigenvalues()(1), S(1e-4));
  EXPECT_NEAR(std::abs(axes.eigenvectors()(0, 0)), S(1), tolerance<S>());
  EXPECT_TRUE((axes.eigenvectors().transpose() * axes.eigenvectors())
                  .isApprox(Mat3<S>::Identity(), tolerance<S>()));
}

TYPED_TEST(PlanarPoseTest, DegenerateLayoutsAreRefused) {
  using S = TypeParam;
  Scene sc = Scene::paper();
  Scene line = sc;
  line.layout.points.row(2).setConstant(0.2);  // all four dots at one height on one wall: a line
  EXPECT_EQ(line.estimator<S>().configuration_problem(), Status::invalid_layout);
  Scene nan = sc;
  nan.layout.points(0, 2) = std::nan("");
  EXPECT_EQ(nan.estimator<S>().configuration_problem(), Status::invalid_layout);
  Scene mount = sc;
  mount.mount.rotation(0, 0) = 2;
  EXPECT_EQ(mount.estimator<S>().configuration_problem(), Status::invalid_camera_mount);
  Scene camera = sc;
  camera.camera.px = 0;
  EXPECT_EQ(camera.estimator<S>().configuration_problem(), Status::invalid_configuration);
  pose::PlanarPoseOptions<S> o;
  o.pixel_sigma = S(-1);
  EXPECT_EQ(sc.estimator<S>(o).configuration_problem(), Status::invalid_configuration);
  // A refused configuration refuses every estimate.
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({-1, 0, 0}, uv));
  EXPECT_EQ(line.estimator<S>().estimate(uv.cast<S>()).status, Status::invalid_layout);
}

/// Dots that no pose of the layout explains: two dots swapped (a tracker's misordering), and a
/// layout measured wrong by 30 %.
TYPED_TEST(PlanarPoseTest, PixelsThatDoNotFitTheLayoutAreRefused) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({-1, 0.1, 0.05}, uv));
  Features<double, 4> swapped = uv;
  swapped.segment<2>(0) = uv.segment<2>(2);
  swapped.segment<2>(2) = uv.segment<2>(0);
  EXPECT_EQ(sc.estimator<S>().estimate(swapped.cast<S>()).status, Status::layout_mismatch);
  Scene wrong = sc;
  // The dots measured 30 % farther apart vertically than they are: a farther robot explains the
  // heights but not the widths, which no oblique view widens. (A layout measured too wide is
  // explained by an oblique view, which narrows it.)
  wrong.layout.points.row(2).array() = 0.2 + 1.3 * (wrong.layout.points.row(2).array() - 0.2);
  EXPECT_EQ(wrong.estimator<S>().estimate(uv.cast<S>()).status, Status::layout_mismatch);
}

/// Seeded where a dot is behind the camera (facing away from the wall): refused, not divided by.
TYPED_TEST(PlanarPoseTest, SeedWithADotBehindTheCameraIsRefused) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({-1, 0, 0}, uv));
  const auto e = sc.estimator<S>().estimate(uv.cast<S>(), Pose2<S>{S(-1), S(0), S(3.1)});
  EXPECT_EQ(e.status, Status::non_positive_depth);
}

TYPED_TEST(PlanarPoseTest, EstimateAllocatesNothing) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({-1, 0.25, -0.2}, uv));
  const auto est = sc.estimator<S>();
  const Features<S, 4> px = uv.cast<S>();
  AllocationCounter counter;
  const auto a = est.estimate(px);
  const auto b = est.estimate(px, a.pose);
  const auto c = est.estimate_mean(px, 8);
  const auto f = est.flipped(px, c, 8);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_FALSE(f.has_value());
}

// The focal scale (focal_scale.hpp): the pixels of a camera whose focal lengths are s times the
// model's, fitted as the mean of many frames from the prior (1, 0.2²), seeded by the model's own
// fit: 256 frames (Parking's most, σ of the mean 0.006 px) or 10000 (0.001 px).

/// Wherever the robot stands on the parking map's ground (0.3-2 m back, ±0.5 m aside, turned by
/// up to ±0.3 rad, every dot 10 px inside), the truth lies within 3σ of the posterior: an oblique
/// view pins s down, a head-on one leaves it to the prior (whose 3σ, 0.6, covers every s drawn).
TYPED_TEST(PlanarPoseTest, FocalScaleHoldsTheTrueOneWithinItsUncertainty) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check("|ŝ − s| ≤ 3σ + 2e-3", [] {
    const Scene sc = Scene::paper();
    const Pose2<double> truth{*real(-2, -0.3), *real(-0.5, 0.5), *real(-0.3, 0.3)};
    Features<double, 4> uv;
    RC_PRE(sc.pixels(truth, uv, 10));
    const double scale = *real(0.8, 1.25);
    Scene model = sc;
    model.camera.px /= scale;
    model.camera.py /= scale;
    const auto est = model.estimator<S>();
    const auto start = est.estimate(uv.cast<S>());  // what Parking has: the fit at s̄ = 1
    RC_PRE(start.ok());  // 2 m away and 0.4 m aside a focal length 20 % short can fail it
    const auto fit = pose::fit_focal_scale(est, Features<S, 4>(uv.cast<S>()), 256, start.pose,
                                           pose::FocalScale<S>{});
    RC_ASSERT(fit.has_value());
    RC_ASSERT(fit->estimate.ok());
    const double sigma = std::sqrt(double(fit->posterior.variance));
    RC_ASSERT(sigma <= 0.2 * (1 + 1e-3));
    RC_ASSERT(std::abs(double(fit->posterior.scale) - scale) <= 3 * sigma + 2e-3);
  }));
}

/// The paper's start, 1 m to the side of the normal and turned, seen by a model whose focal
/// lengths are 20 % short.
template <class S> struct ShortFocalView {
  Pose2<double> truth{-1.0, 0.25, -0.2};
  Scene model = [] {
    Scene m = Scene::paper();
    m.camera.px *= 0.8;
    m.camera.py *= 0.8;
    return m;
  }();
  pose::PlanarPoseEstimator<S, 4> est = model.estimator<S>();
  Features<S, 4> px = [this] {
    Features<double, 4> uv;
    EXPECT_TRUE(Scene::paper().pixels(truth, uv));
    return Features<S, 4>(uv.cast<S>());
  }();
};

/// From the oblique view a focal length 20 % short is found to 1e-3 (3e-3 in float) and with it
/// the pose, which the fixed focal length put 0.4 m off.
TYPED_TEST(PlanarPoseTest, FocalScaleFromAnObliqueViewGivesThePoseBack) {
  using S = TypeParam;
  const ShortFocalView<S> view;
  const auto& [truth, model, est, px] = view;
  const auto fixed = est.estimate_mean(px, 10000);
  ASSERT_TRUE(fixed.ok());
  EXPECT_GT(position_error(fixed.pose, truth), 0.3);
  AllocationCounter counter;
  const auto fit = pose::fit_focal_scale(est, px, 10000, fixed.pose, pose::FocalScale<S>{});
  EXPECT_EQ(counter.count(), 0u);
  ASSERT_TRUE(fit.has_value());
  EXPECT_NEAR(double(fit->posterior.scale), 1.25, sizeof(S) == 4 ? 3e-3 : 1e-3);
  EXPECT_LT(std::sqrt(double(fit->posterior.variance)), 1e-2);
  EXPECT_LT(position_error(fit->estimate.pose, truth), 5e-3);
  EXPECT_LT(heading_error(fit->estimate.pose, truth), 2e-3);
  // The estimate is the model's fit with its focal lengths times ŝ.
  const auto again =
      est.with_camera(pose::scaled_focal(model.camera.template cast<S>(), fit->posterior.scale))
          .estimate_mean(px, 10000, fit->estimate.pose);
  ASSERT_TRUE(again.ok());
  EXPECT_LT(position_error(again.pose,
                           Pose2<double>{double(fit->estimate.pose.x), double(fit->estimate.pose.y),
                                         double(fit->estimate.pose.theta)}),
            exact_tolerance<S>());
}

/// The search spread over calls gives fit_focal_scale's answer bit for bit, a call runs at
/// most the fits it is given (the call count), and a finished search runs nothing more.
TYPED_TEST(PlanarPoseTest, FocalScaleSearchSpreadOverCallsGivesTheSameFit) {
  using S = TypeParam;
  const ShortFocalView<S> view;
  const auto& est = view.est;
  const auto& px = view.px;
  const auto seed = est.estimate_mean(px, 100);
  ASSERT_TRUE(seed.ok());
  const auto whole = pose::fit_focal_scale(est, px, 100, seed.pose, pose::FocalScale<S>{});
  ASSERT_TRUE(whole.has_value());
  int calls_of_one = 0;
  for (const int fits : {1, 4}) {
    pose::FocalScaleSearch<S, 4> search;
    EXPECT_FALSE(search.running());
    ASSERT_TRUE(search.start(est, px, 100, seed.pose, pose::FocalScale<S>{}));
    std::optional<pose::FocalScaleFit<S>> fit;
    int calls = 0;
    AllocationCounter counter;
    while (search.running() && calls < 1000) {
      fit = search.advance(fits);
      ++calls;
    }
    EXPECT_EQ(counter.count(), 0u);
    ASSERT_TRUE(fit.has_value()) << fits;
    EXPECT_EQ(fit->posterior.scale, whole->posterior.scale);
    EXPECT_EQ(fit->posterior.variance, whole->posterior.variance);
    EXPECT_EQ(fit->estimate.pose.x, whole->estimate.pose.x);
    EXPECT_FALSE(search.advance(fits).has_value()) << "a finished search runs nothing";
    if (fits == 1) {
      calls_of_one = calls;
      EXPECT_GT(calls, 12) << "nine scales, then golden sections";
    } else {
      EXPECT_EQ(calls, (calls_of_one + 3) / 4);
    }
  }
  pose::FocalScaleSearch<S, 4> refused;
  EXPECT_FALSE(refused.start(est, px, 0, seed.pose, pose::FocalScale<S>{}));
  EXPECT_FALSE(refused.running());
}

/// Head on, the focal length and the distance trade exactly: the posterior is the prior.
TYPED_TEST(PlanarPoseTest, FocalScaleHeadOnIsThePrior) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({0, 0, 0}, uv));
  const auto est = sc.estimator<S>();
  const pose::FocalScale<S> prior{S(1.1), S(0.01)};
  const auto fit = pose::fit_focal_scale(est, Features<S, 4>(uv.cast<S>()), 100, {}, prior);
  ASSERT_TRUE(fit.has_value());
  EXPECT_NEAR(double(fit->posterior.scale), 1.1, 2e-3);
  EXPECT_NEAR(double(fit->posterior.variance), 0.01, 1e-3);
}

TYPED_TEST(PlanarPoseTest, FocalScaleRefusesInvalidInput) {
  using S = TypeParam;
  const Scene sc = Scene::paper();
  Features<double, 4> uv;
  ASSERT_TRUE(sc.pixels({-1, 0.25, -0.2}, uv));
  const auto est = sc.estimator<S>();
  Features<S, 4> px = uv.cast<S>();
  const Pose2<S> near{S(-1), S(0.25), S(-0.2)};
  const pose::FocalScale<S> prior{};
  EXPECT_TRUE(pose::fit_focal_scale(est, px, 1, near, prior).has_value());
  EXPECT_FALSE(pose::fit_focal_scale(est, px, 0, near, prior).has_value());
  EXPECT_FALSE(pose::fit_focal_scale(est, px, 1, near, pose::FocalScale<S>{S(1), S(0)}));
  EXPECT_FALSE(pose::fit_focal_scale(est, px, 1, near, pose::FocalScale<S>{S(-1), S(0.04)}));
  px(3) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_FALSE(pose::fit_focal_scale(est, px, 1, near, prior).has_value());
  // A camera that is not one: every fit fails.
  const auto broken = est.with_camera({S(0), S(0), S(320), S(240)});
  EXPECT_EQ(broken.configuration_problem(), Status::invalid_configuration);
  EXPECT_FALSE(pose::fit_focal_scale(broken, Features<S, 4>(uv.cast<S>()), 1, near, prior));
}

}  // namespace
}  // namespace ibvs::test
