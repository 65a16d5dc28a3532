// Camera, velocity twists and interaction matrices: against the paper's equations written out by
// hand, against identities, and against finite differences of real motion.
#include <cmath>

#include <Eigen/Geometry>

#include <ibvs/camera.hpp>
#include <ibvs/interaction.hpp>
#include <ibvs/twist.hpp>

#include "test_support.hpp"

namespace ibvs::test {
namespace {

template <class S> class Geometry : public ::testing::Test {};
TYPED_TEST_SUITE(Geometry, Scalars);

// ---- camera (eq 20-21, 45-47) ----

TYPED_TEST(Geometry, IntrinsicsRoundTripAndEquation45) {
  using S = TypeParam;
  const Intrinsics<S> cam{S(610), S(590), S(322), S(241)};
  const Vec2<S> px(S(100.5), S(400.25));
  const Vec2<S> xy = cam.normalized(px);
  EXPECT_NEAR(xy.x(), (S(100.5) - S(322)) / S(610), tolerance<S>());   // eq 20
  EXPECT_NEAR(xy.y(), (S(400.25) - S(241)) / S(590), tolerance<S>());  // eq 21
  EXPECT_TRUE(near(cam.pixel(xy), px, tolerance<S>()));
  const Vec3<S> h = cam.W() * Vec3<S>(xy.x(), xy.y(), S(1));  // eq 45-46
  EXPECT_TRUE(near(h.template head<2>(), px, tolerance<S>()));
  EXPECT_EQ(h.z(), S(1));
}

TYPED_TEST(Geometry, FeatureVectorsMapEveryPointInOrder) {
  using S = TypeParam;
  const Intrinsics<S> cam{S(610), S(590), S(322), S(241)};
  Features<S, 3> pixels;
  pixels << S(100.5), S(400.25), S(322), S(241), S(600), S(10);
  const Features<S, 3> s = cam.normalized_features(pixels);
  for (int i = 0; i < 3; ++i) {
    const Vec2<S> uv = pixels.template segment<2>(2 * i);
    EXPECT_TRUE(near(Vec2<S>(s.template segment<2>(2 * i)), cam.normalized(uv), S(0)));
  }
  EXPECT_TRUE(near(cam.pixel_features(s), pixels, tolerance<S>() * S(600)));
  EXPECT_TRUE(near(Vec2<S>(s.template segment<2>(2)), Vec2<S>::Zero(), S(0)));  // (u0, v0)
}

TYPED_TEST(Geometry, CalibrationErrorIsTheMatrixOfEquation49) {
  using S = TypeParam;
  const Intrinsics<S> truth{S(600), S(620), S(320), S(240)};
  const Intrinsics<S> assumed{S(500), S(700), S(300), S(250)};
  const Vec2<S> xy(S(0.12), S(-0.3));
  const Vec2<S> seen = assumed.normalized(truth.pixel(xy));  // eq 47-48
  EXPECT_NEAR(seen.x(), S(600) / S(500) * xy.x() + (S(320) - S(300)) / S(500), tolerance<S>());
  EXPECT_NEAR(seen.y(), S(620) / S(700) * xy.y() + (S(240) - S(250)) / S(700), tolerance<S>());
  const Mat3<S> k = assumed.W().inverse() * truth.W();  // Ŵ⁻¹W of eq 49
  EXPECT_NEAR(k(0, 0), S(600) / S(500), tolerance<S>());
  EXPECT_NEAR(k(0, 2), S(20) / S(500), tolerance<S>());
}

TYPED_TEST(Geometry, ProjectionRefusesPointsNotInFront) {
  using S = TypeParam;
  const auto p = project<S>(Vec3<S>(S(0.2), S(-0.1), S(2)));
  ASSERT_TRUE(p.has_value());
  EXPECT_TRUE(near(*p, Vec2<S>(S(0.1), S(-0.05)), tolerance<S>()));
  EXPECT_FALSE(project<S>(Vec3<S>(S(0.2), S(0.1), S(0))).has_value());
  EXPECT_FALSE(project<S>(Vec3<S>(S(0.2), S(0.1), S(-1))).has_value());
  EXPECT_FALSE(project<S>(Vec3<S>(S(0.2), std::numeric_limits<S>::quiet_NaN(), S(1))).has_value());
  EXPECT_FALSE(project<S>(Vec3<S>(std::numeric_limits<S>::infinity(), S(0), S(1))).has_value());
}

// ---- skew and twists (eq 25, 32-35) ----

TYPED_TEST(Geometry, SkewIsEquation25AndTheCrossProduct) {
  using S = TypeParam;
  const Vec3<S> w(S(0.3), S(-1.2), S(2));
  const Mat3<S> m = skew(w);
  Mat3<S> hand;
  hand << S(0), -w.z(), w.y(), w.z(), S(0), -w.x(), -w.y(), w.x(), S(0);
  EXPECT_EQ(m, hand);
  const Vec3<S> p(S(1), S(2), S(-0.5));
  EXPECT_TRUE(near(m * p, w.cross(p), tolerance<S>()));
  EXPECT_EQ(m.transpose(), -m);
}

TYPED_TEST(Geometry, VelocityTwistIsEquation32) {
  using S = TypeParam;
  const Mat3<S> R =
      Eigen::AngleAxis<S>(S(0.7), Vec3<S>(S(1), S(2), S(3)).normalized()).toRotationMatrix();
  const Vec3<S> t(S(0.1), S(-0.4), S(0.25));
  const Mat6<S> v = velocity_twist(R, t);
  EXPECT_TRUE(near(v.template topLeftCorner<3, 3>(), R, tolerance<S>()));
  EXPECT_TRUE(near(v.template topRightCorner<3, 3>(), skew(t) * R, tolerance<S>()));
  EXPECT_TRUE((v.template bottomLeftCorner<3, 3>().isZero()));
  EXPECT_TRUE(near(v.template bottomRightCorner<3, 3>(), R, tolerance<S>()));
}

TEST(GeometryProperty, TwistInverseCompositionAndRigidMotion) {
  EXPECT_TRUE(rc::check("V(R,t) V(R,t)⁻¹ = I, both closed forms, float and double", [] {
    const Eigen::Matrix3d R = *rotation();
    const Eigen::Vector3d t = *vector_in<3>(-2, 2);
    const Mat6<double> v = velocity_twist<double>(R, t);
    RC_ASSERT(near(v * inverse_velocity_twist<double>(R, t), Mat6<double>::Identity(), 1e-12));
    RC_ASSERT(near(inverse_velocity_twist<double>(v), inverse_velocity_twist<double>(R, t), 1e-12));
    RC_ASSERT(near(v.inverse(), inverse_velocity_twist<double>(v), 1e-10));
    const Mat3<float> Rf = R.cast<float>();
    const Vec3<float> tf = t.cast<float>();
    RC_ASSERT(near(velocity_twist<float>(Rf, tf) * inverse_velocity_twist<float>(Rf, tf),
                   Mat6<double>::Identity(), 1e-5));
  }));
  EXPECT_TRUE(rc::check("V of a composed transform is the product of the Vs", [] {
    const Eigen::Matrix3d Rab = *rotation(), Rbc = *rotation();
    const Eigen::Vector3d tab = *vector_in<3>(-2, 2), tbc = *vector_in<3>(-2, 2);
    const Mat6<double> composed = velocity_twist<double>(Rab * Rbc, Rab * tbc + tab);
    RC_ASSERT(
        near(velocity_twist<double>(Rab, tab) * velocity_twist<double>(Rbc, tbc), composed, 1e-12));
  }));
  EXPECT_TRUE(rc::check("a body twist mapped through V is the twist of the attached frame", [] {
    // Frame a is rigidly attached to frame b (a camera on a robot). b moves with body twist ξ_b;
    // then a's body motion is ᵃT_b · exp(t ξ_b^) · ᵇT_a, whose central difference at t = 0 must be
    // the hat of V(ᵃR_b, ᵃt_b) ξ_b.
    const Eigen::Matrix3d Rab = *rotation();
    const Eigen::Vector3d tab = *vector_in<3>(-1, 1);
    const Eigen::Vector3d v = *vector_in<3>(-1, 1), w = *vector_in<3>(-1, 1);
    Eigen::Matrix4d aTb = Eigen::Matrix4d::Identity();
    aTb.topLeftCorner<3, 3>() = Rab;
    aTb.topRightCorner<3, 1>() = tab;
    const auto motion = [&](double h) {
      Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
      if (w.norm() > 0)
        m.topLeftCorner<3, 3>() =
            Eigen::AngleAxisd(w.norm() * h, w.normalized()).toRotationMatrix();
      m.topRightCorner<3, 1>() = v * h;
      return Eigen::Matrix4d(aTb * m * aTb.inverse());
    };
    const double h = 1e-5;
    const Eigen::Matrix4d d = (motion(h) - motion(-h)) / (2 * h);
    Twist<double> numeric;
    numeric << d(0, 3), d(1, 3), d(2, 3), d(2, 1), d(0, 2), d(1, 0);
    Twist<double> xi;
    xi << v, w;
    RC_ASSERT(near(velocity_twist<double>(Rab, tab) * xi, numeric, 1e-7));
  }));
}

TYPED_TEST(Geometry, ForwardLookingMountMapsRobotMotionToTheCamera) {
  using S = TypeParam;
  const auto mount = CameraMount<S>::forward_looking(Vec3<S>(S(0.1), S(0), S(0.2)));
  // The camera's optical axis is the robot's x axis; its y axis points down.
  EXPECT_TRUE(
      near(mount.rotation * Vec3<S>(S(0), S(0), S(1)), Vec3<S>(S(1), S(0), S(0)), tolerance<S>()));
  EXPECT_TRUE(
      near(mount.rotation * Vec3<S>(S(0), S(1), S(0)), Vec3<S>(S(0), S(0), S(-1)), tolerance<S>()));
  EXPECT_NEAR(mount.rotation.determinant(), S(1), tolerance<S>());
  const Mat6<S> cVe = mount.robot_to_camera_twist();
  // Driving forward at 1 m/s moves the camera along its own +z.
  Twist<S> forward = Twist<S>::Zero();
  forward(0) = S(1);
  EXPECT_TRUE(near(cVe * forward, (Twist<S>() << 0, 0, 1, 0, 0, 0).finished(), tolerance<S>()));
  // Turning left at 1 rad/s: the camera, 0.1 m ahead of the axle, slides to its left (−x_c) at
  // 0.1 m/s and turns about its −y_c axis.
  Twist<S> turn = Twist<S>::Zero();
  turn(5) = S(1);
  EXPECT_TRUE(near(cVe * turn, (Twist<S>() << S(-0.1), 0, 0, 0, -1, 0).finished(), tolerance<S>()));
  EXPECT_TRUE(near(mount.camera_to_robot_twist() * cVe, Mat6<S>::Identity(), tolerance<S>()));
  // eq 34-35 written out.
  const Mat3<S> Rdc = mount.rotation.transpose();
  EXPECT_TRUE(near(cVe, velocity_twist<S>(Rdc, -(Rdc * mount.translation)), tolerance<S>()));
}

// ---- interaction matrix (eq 27) ----

TYPED_TEST(Geometry, PointInteractionIsEquation27) {
  using S = TypeParam;
  const S x = S(0.2), y = S(-0.35), Z = S(1.7);
  const Eigen::Matrix<S, 2, 6> l = point_interaction(x, y, Z);
  const S row0[6] = {-1 / Z, 0, x / Z, x * y, -(1 + x * x), y};
  const S row1[6] = {0, -1 / Z, y / Z, 1 + y * y, -x * y, -x};
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(l(0, j), row0[j], tolerance<S>()) << j;
    EXPECT_NEAR(l(1, j), row1[j], tolerance<S>()) << j;
  }
}

TYPED_TEST(Geometry, StackedInteractionKeepsThePointOrder) {
  using S = TypeParam;
  Features<S, 3> s;
  s << S(0.1), S(0.2), S(-0.3), S(0.05), S(0.4), S(-0.25);
  const Depths<S, 3> Z(S(1), S(2), S(0.5));
  const Interaction<S, 3> l = stacked_interaction<S, 3>(s, Z);
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE((Eigen::Matrix<S, 2, 6>(l.template middleRows<2>(2 * i)) ==
                 point_interaction(s(2 * i), s(2 * i + 1), Z(i))));
}

TEST(GeometryProperty, InteractionPredictsImageMotion) {
  // A camera moving with twist (v, ω) in its own frame sees a static point move as ṡ = L(v, ω)
  // (eq 19, 24, 27). The motion is simulated exactly and differentiated centrally.
  EXPECT_TRUE(rc::check("Δs/Δt = L·twist for random points and twists", [] {
    const Eigen::Vector3d P(*real(-1, 1), *real(-1, 1), *real(0.3, 5));
    const Eigen::Vector3d v = *vector_in<3>(-1, 1), w = *vector_in<3>(-1, 1);
    const auto seen = [&](double h) {
      // Camera pose after h: rotation exp(h[ω]×), translation h·v; the point in the new frame.
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      if (w.norm() > 0) R = Eigen::AngleAxisd(w.norm() * h, w.normalized()).toRotationMatrix();
      const Eigen::Vector3d q = R.transpose() * (P - v * h);
      return Eigen::Vector2d(q.x() / q.z(), q.y() / q.z());
    };
    const double h = 1e-5;
    const Eigen::Vector2d rate = (seen(h) - seen(-h)) / (2 * h);
    Twist<double> xi;
    xi << v, w;
    const double x = P.x() / P.z(), y = P.y() / P.z();
    RC_ASSERT(near(point_interaction(x, y, P.z()) * xi, rate, 1e-6));
    const Vec2<float> rate_f =
        point_interaction(float(x), float(y), float(P.z())) * xi.cast<float>();
    RC_ASSERT(near(rate_f, rate, 1e-4));
  }));
}

}  // namespace
}  // namespace ibvs::test
