// The normalized DLT homography and the planar pose from it: known answers on the paper's
// scenario, random walls, mounts and poses with and without pixel noise, the homography's own
// transfer and point-order invariance, degenerate inputs and no allocation.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <ibvs/pose/homography_pose.hpp>
#include <ibvs/sim/camera_sensor.hpp>
#include <ibvs/sim/target.hpp>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using pose::normalized_dlt_homography;
using pose::planar_motion_from_homography;
using pose::PlanarMotion;

/// What a robot at `pose` sees of four world points: the features and their depths (double).
struct View {
  Features<double, 4> s;
  Depths<double, 4> Z;
};

View view(const sim::Target<double, 4>& target, const Pose2<double>& pose,
          const CameraMount<double>& mount) {
  View v;
  for (int i = 0; i < 4; ++i) {
    const Vec3<double> p = sim::world_to_camera<double>(target.point(i), pose, mount);
    v.s.segment<2>(2 * i) = p.head<2>() / p.z();
    v.Z(i) = p.z();
  }
  return v;
}

/// The pose of frame `b` in frame `a`, both given in the world.
Pose2<double> relative(const Pose2<double>& a, const Pose2<double>& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(b.theta - a.theta)};
}

/// Position and heading errors of an estimate against the truth.
struct PoseError {
  double position;
  double heading;
};

template <class S> PoseError error(const Pose2<S>& estimate, const Pose2<double>& truth) {
  return {std::hypot(double(estimate.x) - truth.x, double(estimate.y) - truth.y),
          std::abs(wrap_angle(double(estimate.theta) - truth.theta))};
}

std::string named(Status s) { return to_string(s); }

/// A random scene: a mount pitched by up to ±15°, a wall 0.9-2 m ahead of the goal whose normal
/// is up to ±40° from the goal's heading, four dots of a 0.15-0.3 m square on it, and a goal and
/// a current pose from which all four are in front of the camera and in a 640×480 image at
/// f = 600 (|x| < 0.53, |y| < 0.4).
struct Scene {
  CameraMount<double> mount;
  sim::Target<double, 4> target;
  Pose2<double> goal;
  Pose2<double> current;
};

bool in_image(const View& v) {
  for (int i = 0; i < 4; ++i) {
    if (!(v.Z(i) > 0.2) || std::abs(v.s(2 * i)) > 0.53 || std::abs(v.s(2 * i + 1)) > 0.4)
      return false;
  }
  return true;
}

/// One random scene, or nothing when the target is out of view at the goal or at the start.
std::optional<Scene> try_scene() {
  Scene sc;
  const Vec3<double> at(*real(0, 0.2), *real(-0.05, 0.05), *real(0.1, 0.4));
  const double pitch = *real(-15, 15) * M_PI / 180;
  const double yaw = *real(-3, 3) * M_PI / 180;
  sc.mount = {(Eigen::AngleAxisd(yaw, Vec3<double>::UnitZ()) *
               Eigen::AngleAxisd(pitch, Vec3<double>::UnitY()))
                      .toRotationMatrix() *
                  CameraMount<double>::forward_looking(at).rotation,
              at};
  sc.goal = {*real(-2, 2), *real(-2, 2), *real(-M_PI, M_PI)};
  // The wall's centre straight along the optical axis, at the camera's height seen through
  // the pitch, so the target is in view at the goal.
  const double distance = *real(0.9, 2.0);
  const Vec3<double> axis = sc.mount.rotation.col(2);  // optical axis in the robot frame
  const Vec3<double> centre_d = at + axis * (distance / std::max(0.3, axis.x()));
  const double c = std::cos(sc.goal.theta), s = std::sin(sc.goal.theta);
  const Vec3<double> centre(sc.goal.x + c * centre_d.x() - s * centre_d.y(),
                            sc.goal.y + s * centre_d.x() + c * centre_d.y(), centre_d.z());
  const double normal = sc.goal.theta + *real(-40, 40) * M_PI / 180;  // from the goal to the wall
  const Vec3<double> along(-std::sin(normal), std::cos(normal), 0);
  const double h = *real(0.15, 0.3) / 2;
  const std::array<double, 4> u{h, -h, -h, h}, v{h, h, -h, -h};
  for (int i = 0; i < 4; ++i)
    sc.target.points.col(i) = centre + along * u[i] + Vec3<double>::UnitZ() * v[i];
  if (!in_image(view(sc.target, sc.goal, sc.mount))) return std::nullopt;
  // The current pose in the goal frame: behind it by up to 1.2 m, up to 0.4 m aside, turned by
  // up to ±0.35 rad.
  const Pose2<double> rel{*real(-1.2, 0.3), *real(-0.4, 0.4), *real(-0.35, 0.35)};
  sc.current = {sc.goal.x + c * rel.x - s * rel.y, sc.goal.y + s * rel.x + c * rel.y,
                sc.goal.theta + rel.theta};
  if (!in_image(view(sc.target, sc.current, sc.mount))) return std::nullopt;
  return sc;
}

/// A random scene with the target in view at the goal and at the start. Drawn again until one
/// is (most are), rather than discarded: RapidCheck gives up after ten discards per case.
Scene draw_scene() {
  for (int attempt = 0; attempt < 200; ++attempt)
    if (const std::optional<Scene> sc = try_scene()) return *sc;
  RC_DISCARD("no scene with the target in view in 200 draws");
}

template <class S> class Homography : public ::testing::Test {
 protected:
  /// The planar pose of the scene's current robot in its goal frame, from the scalar S.
  static PlanarMotion<S> estimate(const Scene& sc, const Features<double, 4>& s_star,
                                  const Features<double, 4>& s) {
    const View goal = view(sc.target, sc.goal, sc.mount);
    return planar_motion_from_homography<S, 4>(s_star.cast<S>(), goal.Z.cast<S>(), s.cast<S>(),
                                               sc.mount.cast<S>());
  }

  static bool is_float() { return sizeof(S) == sizeof(float); }
  /// Position [m] and heading [rad] tolerances on exact data.
  static double position_tolerance() { return is_float() ? 2e-3 : 1e-8; }
  static double heading_tolerance() { return is_float() ? 2e-3 : 1e-8; }
};
TYPED_TEST_SUITE(Homography, Scalars);

// The paper's scenario: dots on the wall x = 1.1, the goal at the origin, the camera 0.1 m ahead
// of the axle and 0.2 m up; the start (−1, 0.25, −0.2) and nearer poses.
TYPED_TEST(Homography, PaperScenarioKnownAnswers) {
  using S = TypeParam;
  const auto target = sim::Target<double, 4>::four_dot_square(1.1, 0.2, 0.2);
  const auto mount = CameraMount<double>::forward_looking({0.1, 0, 0.2});
  const Scene base{mount, target, Pose2<double>{}, Pose2<double>{}};
  const View goal = view(target, base.goal, mount);
  const std::array<Pose2<double>, 6> poses{{{-1, 0.25, -0.2},
                                            {-0.5, -0.1, 0.15},
                                            {-0.2, 0.05, 0},
                                            {0, 0, 0},
                                            {0.3, 0, 0},
                                            {-0.01, 0.002, 0.003}}};
  for (const auto& truth : poses) {
    Scene sc = base;
    sc.current = truth;
    const PlanarMotion<S> m = TestFixture::estimate(sc, goal.s, view(target, truth, mount).s);
    ASSERT_EQ(named(m.status), named(Status::ok)) << truth.x << " " << truth.y;
    const PoseError e = error(m.pose, truth);
    EXPECT_LE(e.position, TestFixture::position_tolerance()) << truth.x << " " << truth.y;
    EXPECT_LE(e.heading, TestFixture::heading_tolerance()) << truth.x << " " << truth.y;
    EXPECT_LE(double(m.residual), TestFixture::is_float() ? 1e-5 : 1e-12);
  }
}

// Any wall (normal within ±40° of the goal's heading), mount pitch (±15°), goal and current pose
// with all four dots in view: the pose comes back within the exact-data tolerance.
TYPED_TEST(Homography, RecoversRandomPlanarMotions) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check("pose from exact images", [] {
    const Scene sc = draw_scene();
    const View goal = view(sc.target, sc.goal, sc.mount);
    const View now = view(sc.target, sc.current, sc.mount);
    const PlanarMotion<S> m = TestFixture::estimate(sc, goal.s, now.s);
    RC_ASSERT(named(m.status) == named(Status::ok));
    const PoseError e = error(m.pose, relative(sc.goal, sc.current));
    RC_ASSERT(e.position <= TestFixture::position_tolerance());
    RC_ASSERT(e.heading <= TestFixture::heading_tolerance());
  }));
}

/// RMS over the points of ‖π(H x*_i) − x_i‖ for a homography H.
double transfer_rms(const Mat3<double>& H, const Features<double, 4>& from,
                    const Features<double, 4>& to) {
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    const Vec3<double> g = H * Vec3<double>(from(2 * i), from(2 * i + 1), 1);
    sum += (g.head<2>() / g.z() - to.segment<2>(2 * i)).squaredNorm();
  }
  return std::sqrt(sum / 4);
}

// Gaussian noise of 0.5 px at f = 600 on both images. Four dots 0.15-0.3 m wide seen from 1-3 m
// tell a lateral offset from a turn only by perspective, so one estimate can be far off. Every
// case: status ok, a residual of the noise's size (≤ 2 px RMS) and within 5 % of the true
// motion's own transfer error (the fit found the optimum, not a local minimum). Over the run:
// median errors ≤ 0.1 m and 0.05 rad.
TYPED_TEST(Homography, BoundedErrorUnderPixelNoise) {
  using S = TypeParam;
  std::vector<double> position, heading;
  EXPECT_TRUE(rc::check("pose from noisy images", [&] {
    const Scene sc = draw_scene();
    std::mt19937 rng(*rc::gen::arbitrary<std::uint32_t>());
    std::normal_distribution<double> noise(0.0, 0.5 / 600);
    const Features<double, 4> exact_star = view(sc.target, sc.goal, sc.mount).s;
    const Features<double, 4> exact = view(sc.target, sc.current, sc.mount).s;
    Features<double, 4> s_star = exact_star, s = exact;
    for (int k = 0; k < 8; ++k) {
      s_star(k) += noise(rng);
      s(k) += noise(rng);
    }
    const PlanarMotion<S> m = TestFixture::estimate(sc, s_star, s);
    RC_ASSERT(named(m.status) == named(Status::ok));
    const Mat3<double> H_true = normalized_dlt_homography<double, 4>(exact_star, exact);
    const double truth = transfer_rms(H_true, s_star, s);
    RC_ASSERT(double(m.residual) <= truth * 1.05 + (TestFixture::is_float() ? 2e-5 : 1e-9));
    RC_ASSERT(double(m.residual) <= 2.0 / 600);
    const PoseError e = error(m.pose, relative(sc.goal, sc.current));
    position.push_back(e.position);
    heading.push_back(e.heading);
  }));
  ASSERT_FALSE(position.empty());
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  EXPECT_LE(median(position), 0.1);
  EXPECT_LE(median(heading), 0.05);
}

// x_to ~ H x_from on exact data: every point transfers, and (H x_from)_z > 0.
TYPED_TEST(Homography, TransfersEveryPoint) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check("x ~ H x*", [] {
    const Scene sc = draw_scene();
    const Features<S, 4> from = view(sc.target, sc.goal, sc.mount).s.cast<S>();
    const Features<S, 4> to = view(sc.target, sc.current, sc.mount).s.cast<S>();
    Status status = Status::invalid_configuration;
    const Mat3<S> H = normalized_dlt_homography<S, 4>(from, to, &status);
    RC_ASSERT(named(status) == named(Status::ok));
    RC_ASSERT(std::abs(double(H.norm()) - 1.0) <= 1e-5);
    for (int i = 0; i < 4; ++i) {
      const Vec3<S> g = H * Vec3<S>(from(2 * i), from(2 * i + 1), S(1));
      RC_ASSERT(g.z() > S(0));
      RC_ASSERT(near(Vec2<S>(g.template head<2>() / g.z()), to.template segment<2>(2 * i),
                     TestFixture::is_float() ? 1e-4 : 1e-11));
    }
  }));
}

// Reordering the points (the same way in both images) leaves H unchanged; with a fifth point on
// the wall (the 10×9 system, no padding) every point still transfers.
TYPED_TEST(Homography, InvariantToPointOrder) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check("H independent of the points' order", [] {
    const Scene sc = draw_scene();
    const Features<S, 4> from = view(sc.target, sc.goal, sc.mount).s.cast<S>();
    const Features<S, 4> to = view(sc.target, sc.current, sc.mount).s.cast<S>();
    std::array<int, 4> order{0, 1, 2, 3};
    for (int k = *rc::gen::inRange(1, 24); k > 0; --k)
      std::next_permutation(order.begin(), order.end());
    Features<S, 4> from_p, to_p;
    for (int i = 0; i < 4; ++i) {
      from_p.template segment<2>(2 * i) = from.template segment<2>(2 * order[i]);
      to_p.template segment<2>(2 * i) = to.template segment<2>(2 * order[i]);
    }
    Status a = Status::invalid_configuration, b = Status::invalid_configuration;
    const Mat3<S> H = normalized_dlt_homography<S, 4>(from, to, &a);
    const Mat3<S> Hp = normalized_dlt_homography<S, 4>(from_p, to_p, &b);
    RC_ASSERT(named(a) == named(Status::ok));
    RC_ASSERT(named(b) == named(Status::ok));
    RC_ASSERT(near(Hp, H, TestFixture::is_float() ? 1e-4 : 1e-11));

    // Five points: the four and the square's centre.
    sim::Target<double, 5> five;
    five.points.leftCols<4>() = sc.target.points;
    five.points.col(4) = sc.target.points.rowwise().mean();
    Features<S, 5> from5, to5;
    for (int i = 0; i < 5; ++i) {
      const Vec3<double> p = sim::world_to_camera<double>(five.point(i), sc.goal, sc.mount);
      const Vec3<double> q = sim::world_to_camera<double>(five.point(i), sc.current, sc.mount);
      from5.template segment<2>(2 * i) = (p.head<2>() / p.z()).cast<S>();
      to5.template segment<2>(2 * i) = (q.head<2>() / q.z()).cast<S>();
    }
    Status c = Status::invalid_configuration;
    const Mat3<S> H5 = normalized_dlt_homography<S, 5>(from5, to5, &c);
    RC_ASSERT(named(c) == named(Status::ok));
    RC_ASSERT(near(H5, H, TestFixture::is_float() ? 1e-4 : 1e-11));
  }));
}

/// The paper's goal view, its depths and a current view, as S.
template <class S> struct PaperViews {
  Features<S, 4> s_star, s;
  Depths<S, 4> Z_star;
  CameraMount<S> mount;

  PaperViews() {
    const auto target = sim::Target<double, 4>::four_dot_square(1.1, 0.2, 0.2);
    const auto m = CameraMount<double>::forward_looking({0.1, 0, 0.2});
    const View goal = view(target, Pose2<double>{}, m);
    s_star = goal.s.cast<S>();
    Z_star = goal.Z.cast<S>();
    s = view(target, Pose2<double>{-1, 0.25, -0.2}, m).s.cast<S>();
    mount = m.cast<S>();
  }

  PlanarMotion<S> run() const {
    return planar_motion_from_homography<S, 4>(s_star, Z_star, s, mount);
  }
};

template <class S> void expect_refused(const PlanarMotion<S>& m, Status why, const char* what) {
  EXPECT_EQ(named(m.status), named(why)) << what;
  EXPECT_EQ(m.pose.x, S(0)) << what;
  EXPECT_EQ(m.pose.y, S(0)) << what;
  EXPECT_EQ(m.pose.theta, S(0)) << what;
}

// NaN or ∞ anywhere, a desired depth ≤ 0, coincident or collinear points in either image, a
// broken mount: the named status, a zero pose, and a zero H from the DLT.
TYPED_TEST(Homography, RefusesDegenerateInputs) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const PaperViews<S> good;
  ASSERT_TRUE(good.run().ok());
  for (int image = 0; image < 2; ++image) {
    const auto with = [&](auto change) {
      PaperViews<S> v = good;
      change(image == 0 ? v.s_star : v.s);
      return v.run();
    };
    expect_refused(with([&](Features<S, 4>& f) { f(3) = nan; }), Status::non_finite_input, "NaN");
    expect_refused(with([&](Features<S, 4>& f) { f(6) = inf; }), Status::non_finite_input, "inf");
    expect_refused(
        with([&](Features<S, 4>& f) { f.template segment<2>(4) = f.template head<2>(); }),
        Status::coincident_points, "coincident");
    // Point 2 moved onto the line of points 0 and 1 (three collinear of four).
    expect_refused(with([&](Features<S, 4>& f) {
                     f.template segment<2>(4) =
                         f.template head<2>() * S(-1) + S(2) * f.template segment<2>(2);
                   }),
                   Status::collinear_points, "three collinear");
    // All four on one line.
    expect_refused(with([&](Features<S, 4>& f) {
                     for (int i = 0; i < 4; ++i)
                       f.template segment<2>(2 * i) =
                           Vec2<S>(S(0.1) * S(i), S(0.05) * S(i) - S(0.1));
                   }),
                   Status::collinear_points, "four collinear");
  }
  PaperViews<S> v = good;
  v.Z_star(2) = S(0);
  expect_refused(v.run(), Status::non_positive_depth, "Z* = 0");
  v.Z_star(2) = S(-1);
  expect_refused(v.run(), Status::non_positive_depth, "Z* < 0");
  v.Z_star(2) = nan;
  expect_refused(v.run(), Status::non_finite_input, "Z* NaN");
  v = good;
  v.mount.rotation(0, 0) = S(0.5);
  expect_refused(v.run(), Status::invalid_camera_mount, "not orthonormal");
  v = good;
  v.mount.translation(1) = nan;
  expect_refused(v.run(), Status::invalid_camera_mount, "NaN translation");

  Status status = Status::ok;
  Features<S, 4> collinear = good.s;
  collinear.template segment<2>(4) =
      collinear.template head<2>() * S(-1) + S(2) * collinear.template segment<2>(2);
  const Mat3<S> H = normalized_dlt_homography<S, 4>(good.s_star, collinear, &status);
  EXPECT_TRUE(H.isZero(0));
  EXPECT_EQ(named(status), named(Status::collinear_points));
}

// Images that no planar motion explains (the current camera raised by 0.3 m, so no rotation
// about z and horizontal translation fits): no_planar_solution, a zero pose, the residual seen.
TYPED_TEST(Homography, RefusesNonPlanarMotion) {
  using S = TypeParam;
  const auto target = sim::Target<double, 4>::four_dot_square(1.1, 0.2, 0.2);
  const auto mount = CameraMount<double>::forward_looking({0.1, 0, 0.2});
  const auto raised = CameraMount<double>::forward_looking({0.1, 0, 0.5});
  const View goal = view(target, Pose2<double>{}, mount);
  const View now = view(target, Pose2<double>{-0.5, 0.1, 0.1}, raised);
  const PlanarMotion<S> m = planar_motion_from_homography<S, 4>(goal.s.cast<S>(), goal.Z.cast<S>(),
                                                                now.s.cast<S>(), mount.cast<S>());
  expect_refused(m, Status::no_planar_solution, "raised camera");
  EXPECT_GT(double(m.residual), 0.01);
}

TYPED_TEST(Homography, DoesNotAllocate) {
  using S = TypeParam;
  const PaperViews<S> v;
  PaperViews<S> bad = v;
  bad.s(0) = std::numeric_limits<S>::quiet_NaN();
  std::size_t allocations = 0;
  S sink = S(0);
  {
    AllocationCounter counter;
    sink += v.run().pose.x + bad.run().pose.x;
    Status status;
    sink += normalized_dlt_homography<S, 4>(v.s_star, v.s, &status).sum();
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(double(sink)));
}

}  // namespace
}  // namespace ibvs::test
