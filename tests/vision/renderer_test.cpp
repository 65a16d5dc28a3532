// The dot renderer against geometry: exact truth for a fronto-parallel disc, the rendered
// coverage centroid against the analytic ellipse centre, the perspective bias, determinism and
// noise level, bad input.
#include <cmath>

#include <ibvs/sim/dot_renderer.hpp>

#include "vision_test_support.hpp"

namespace ibvs::test {
namespace {

/// Coverage-weighted centroid of a noise-free rendering: Σ (bg − I)·x / Σ (bg − I).
Eigen::Vector2d coverage_centroid(const vision::GrayImage& img, double bg) {
  double sw = 0, sx = 0, sy = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const double w = bg - img.at(x, y);
      sw += w;
      sx += w * x;
      sy += w * y;
    }
  return {sx / sw, sy / sw};
}

template <class S> class Renderer : public ::testing::Test {};
TYPED_TEST_SUITE(Renderer, Scalars);

TYPED_TEST(Renderer, FrontoParallelDiscHasItsProjectedCentreAsCentroid) {
  using S = TypeParam;
  sim::DotRenderer<S> renderer;
  vision::GrayImage img(64, 64);
  const Intrinsics<S> K{S(500), S(500), S(31.3), S(32.8)};
  const sim::CameraPose<S> pose{Mat3<S>::Identity(),
                                Vec3<S>(S(0), S(0), S(-1))};  // 1 m in front of z = 0
  const sim::Disc<S> disc{Vec3<S>(S(0.01), S(-0.004), S(0)), S(0.02)};
  sim::DotTruth<S> truth;
  ASSERT_EQ(renderer.render(img.mutable_view(), K, pose, Vec3<S>::UnitZ(), {&disc, 1}, {&truth, 1}),
            sim::RenderStatus::ok);
  EXPECT_TRUE(truth.in_front);
  EXPECT_TRUE(truth.inside_image);
  EXPECT_NEAR(truth.projected_centre.x(), 31.3 + 5, 1e-3);
  EXPECT_NEAR(truth.projected_centre.y(), 32.8 - 2, 1e-3);
  EXPECT_NEAR((truth.image_centroid - truth.projected_centre).norm(), 0, 1e-3);
  EXPECT_NEAR(truth.semi_major, 10, 1e-3);
  EXPECT_NEAR(truth.semi_minor, 10, 1e-3);
  const Eigen::Vector2d c = coverage_centroid(img, 200);
  EXPECT_NEAR(c.x(), 36.3, 0.01);
  EXPECT_NEAR(c.y(), 30.8, 0.01);
  // Area: Σ coverage ≈ π r².
  double area = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) area += (200.0 - img.at(x, y)) / 160.0;
  EXPECT_NEAR(area, M_PI * 100, 1.0);
}

TYPED_TEST(Renderer, TiltedDiscCoverageCentroidIsTheEllipseCentreNotTheProjectedCentre) {
  EXPECT_TRUE(rc::check([] {
    DotSceneParams p = *dot_scene_params(10, 16, 60);
    p.tilt = *test::real(0.5, 1.0);  // 29-57°: a perspective bias of at least 0.07 px at radius 10
    p.background = 200;
    p.contrast = 160;
    const DotScene scene = render_dot_scene(p, 0.0);
    const Eigen::Vector2d c = coverage_centroid(scene.image, 200);
    RC_ASSERT((c - scene.truth.image_centroid).norm() < 0.02);
    // Perspective moves the centroid off the projected centre, by far more than the rendering
    // error.
    RC_ASSERT((scene.truth.image_centroid - scene.truth.projected_centre).norm() > 0.05);
  }));
}

TYPED_TEST(Renderer, PerspectiveBiasGrowsWithTheSquareOfTheRadius) {
  // Same pose, disc radius halved: the centroid's offset from the projected centre is divided by
  // ~4.
  using S = TypeParam;
  sim::DotRenderer<S> renderer;
  vision::GrayImage img(200, 200);
  const Intrinsics<S> K{S(600), S(600), S(100), S(100)};
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t = -R.col(2) * 0.5;  // looking at the origin from 0.5 m, 40° tilt
  const sim::CameraPose<S> pose{R.cast<S>(), t.cast<S>()};
  sim::DotTruth<S> big, small;
  const sim::Disc<S> d1{Vec3<S>::Zero(), S(0.04)}, d2{Vec3<S>::Zero(), S(0.02)};
  ASSERT_EQ(renderer.render(img.mutable_view(), K, pose, Vec3<S>::UnitZ(), {&d1, 1}, {&big, 1}),
            sim::RenderStatus::ok);
  ASSERT_EQ(renderer.render(img.mutable_view(), K, pose, Vec3<S>::UnitZ(), {&d2, 1}, {&small, 1}),
            sim::RenderStatus::ok);
  const double b1 = double((big.image_centroid - big.projected_centre).norm());
  const double b2 = double((small.image_centroid - small.projected_centre).norm());
  EXPECT_GT(b1, 0.5);
  EXPECT_NEAR(b1 / b2, 4.0, 0.2);
}

TYPED_TEST(Renderer, NoiseIsDeterministicAndHasTheAskedSigma) {
  using S = TypeParam;
  sim::DotRenderOptions<S> o;
  o.background = S(128);
  o.noise_sigma = S(5);
  vision::GrayImage a(100, 100), b(100, 100), c(100, 100);
  const Intrinsics<S> K{S(500), S(500), S(50), S(50)};
  const sim::CameraPose<S> pose{Mat3<S>::Identity(), Vec3<S>(S(0), S(0), S(-1))};
  ASSERT_EQ(sim::DotRenderer<S>(o, 42).render(a.mutable_view(), K, pose, Vec3<S>::UnitZ(), {}, {}),
            sim::RenderStatus::ok);
  ASSERT_EQ(sim::DotRenderer<S>(o, 42).render(b.mutable_view(), K, pose, Vec3<S>::UnitZ(), {}, {}),
            sim::RenderStatus::ok);
  ASSERT_EQ(sim::DotRenderer<S>(o, 43).render(c.mutable_view(), K, pose, Vec3<S>::UnitZ(), {}, {}),
            sim::RenderStatus::ok);
  double s1 = 0, s2 = 0;
  int differ = 0;
  for (int i = 0; i < 100 * 100; ++i) {
    EXPECT_EQ(a.data()[i], b.data()[i]);
    differ += a.data()[i] != c.data()[i];
    s1 += a.data()[i];
    s2 += double(a.data()[i]) * a.data()[i];
  }
  const double mean = s1 / 1e4, sd = std::sqrt(s2 / 1e4 - mean * mean);
  EXPECT_NEAR(mean, 128, 0.3);
  EXPECT_NEAR(sd, std::sqrt(25.0 + 1.0 / 12), 0.2);  // σ plus the 8-bit rounding
  EXPECT_GT(differ, 5000);
}

TYPED_TEST(Renderer, DistractorsBlurAndGradientAreDrawn) {
  using S = TypeParam;
  sim::DotRenderOptions<S> o;
  o.gradient_u = S(0.002);
  vision::GrayImage img(80, 60);
  const Intrinsics<S> K{S(500), S(500), S(40), S(30)};
  const sim::CameraPose<S> pose{Mat3<S>::Identity(), Vec3<S>(S(0), S(0), S(-1))};
  const sim::ImageBlob<S> blob{Vec2<S>(S(10), S(10)), S(3), S(0)};
  ASSERT_EQ(sim::DotRenderer<S>(o).render(img.mutable_view(), K, pose, Vec3<S>::UnitZ(), {}, {},
                                          {&blob, 1}),
            sim::RenderStatus::ok);
  EXPECT_EQ(img.at(10, 10), 0);
  EXPECT_LT(img.at(0, 40), img.at(79, 40));  // brighter to the right
  o.blur_sigma = S(1.5);
  ASSERT_EQ(sim::DotRenderer<S>(o).render(img.mutable_view(), K, pose, Vec3<S>::UnitZ(), {}, {},
                                          {&blob, 1}),
            sim::RenderStatus::ok);
  EXPECT_GT(img.at(10, 10), 20);   // blurred: the centre is no longer black
  EXPECT_LT(img.at(10, 14), 190);  // and the edge has spread
}

TYPED_TEST(Renderer, DiscBehindTheCameraAndBadInputAreReported) {
  using S = TypeParam;
  sim::DotRenderer<S> renderer;
  vision::GrayImage img(40, 30);
  const Intrinsics<S> K{S(500), S(500), S(20), S(15)};
  const sim::CameraPose<S> pose{Mat3<S>::Identity(), Vec3<S>(S(0), S(0), S(1))};  // plane behind
  const sim::Disc<S> disc{Vec3<S>::Zero(), S(0.05)};
  sim::DotTruth<S> truth;
  truth.in_front = true;
  ASSERT_EQ(renderer.render(img.mutable_view(), K, pose, Vec3<S>::UnitZ(), {&disc, 1}, {&truth, 1}),
            sim::RenderStatus::ok);
  EXPECT_FALSE(truth.in_front);
  for (int i = 0; i < 40 * 30; ++i) EXPECT_EQ(img.data()[i], 200);
  EXPECT_EQ(renderer.render({}, K, pose, Vec3<S>::UnitZ(), {}, {}),
            sim::RenderStatus::invalid_image);
  EXPECT_EQ(renderer.render(img.mutable_view(), Intrinsics<S>{S(0), S(1), S(0), S(0)}, pose,
                            Vec3<S>::UnitZ(), {}, {}),
            sim::RenderStatus::invalid_intrinsics);
  const sim::CameraPose<S> bad{Mat3<S>::Identity() * S(2), Vec3<S>::Zero()};
  EXPECT_EQ(renderer.render(img.mutable_view(), K, bad, Vec3<S>::UnitZ(), {}, {}),
            sim::RenderStatus::invalid_pose);
  EXPECT_EQ(renderer.render(img.mutable_view(), K, pose, Vec3<S>::Zero(), {}, {}),
            sim::RenderStatus::invalid_pose);
}

}  // namespace
}  // namespace ibvs::test
