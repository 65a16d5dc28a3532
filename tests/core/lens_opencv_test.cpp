// lens_distortion.hpp against OpenCV 4, a test-only reference: the same lens and the same points
// through cv::projectPoints / cv::undistortPoints (Brown–Conrady) and cv::fisheye (equidistant),
// over a grid covering a 640×480 image.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <vector>

#include <ibvs/lens_distortion.hpp>

namespace {

using namespace ibvs;

const Intrinsics<double> kK{600, 610, 322, 241};
const cv::Matx33d kCvK(600, 0, 322, 0, 610, 241, 0, 0, 1);

/// Every 40 px over a 640×480 image, corners included.
std::vector<cv::Point2d> pixel_grid() {
  std::vector<cv::Point2d> g;
  for (int v = 0; v <= 480; v += 40)
    for (int u = 0; u <= 640; u += 40) g.emplace_back(u, v);
  return g;
}

/// OpenCV's iterative undistortion, run to convergence rather than its default 5 iterations.
const cv::TermCriteria kConverged(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-15);

/// Our undistort() of each distorted pixel, and its largest distance from OpenCV's [pixel].
double worst_inverse_px(const LensDistortion<double>& lens,
                        const std::vector<cv::Point2d>& distorted,
                        const std::vector<cv::Point2d>& cv_ideal, std::vector<Vec2<double>>& ours) {
  double worst = 0;
  for (std::size_t i = 0; i < distorted.size(); ++i) {
    const Undistorted<double> u =
        lens.undistort(kK.normalized(Vec2<double>(distorted[i].x, distorted[i].y)));
    EXPECT_TRUE(u.ok()) << distorted[i];
    worst = std::max(worst, (u.point - Vec2<double>(cv_ideal[i].x, cv_ideal[i].y)).norm() * kK.px);
    ours.push_back(u.point);
  }
  return worst;
}

TEST(LensAgainstOpenCv, BrownConradyDistortsAndUndistortsLikeOpenCv) {
  const LensDistortion<double> lens{DistortionModel::brown_conrady,
                                    {-0.28, 0.09, 0.0012, -0.0007, -0.01}};
  const cv::Vec<double, 5> D(-0.28, 0.09, 0.0012, -0.0007, -0.01);
  const std::vector<cv::Point2d> distorted = pixel_grid();
  std::vector<cv::Point2d> cv_ideal;
  cv::undistortPoints(distorted, cv_ideal, kCvK, D, cv::noArray(), cv::noArray(), kConverged);
  std::vector<Vec2<double>> ideal;
  const double worst_inverse = worst_inverse_px(lens, distorted, cv_ideal, ideal);
  std::vector<cv::Point3d> rays;
  for (const Vec2<double>& p : ideal) rays.emplace_back(p.x(), p.y(), 1.0);
  EXPECT_LT(worst_inverse, 1e-6) << "pixels between our inverse and OpenCV's";
  // Forward: the rays back through cv::projectPoints land on the grid again, as distort() does.
  std::vector<cv::Point2d> cv_pixels;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), kCvK, D, cv_pixels);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Vec2<double> ours = kK.pixel(lens.distort(Vec2<double>(rays[i].x, rays[i].y)));
    EXPECT_NEAR(ours.x(), cv_pixels[i].x, 1e-9);
    EXPECT_NEAR(ours.y(), cv_pixels[i].y, 1e-9);
    EXPECT_NEAR(ours.x(), distorted[i].x, 1e-6);
  }
}

TEST(LensAgainstOpenCv, EquidistantDistortsAndUndistortsLikeCvFisheye) {
  const LensDistortion<double> lens{DistortionModel::equidistant,
                                    {0.06, -0.012, 0.004, -0.0008, 0}};
  const cv::Vec4d D(0.06, -0.012, 0.004, -0.0008);
  const std::vector<cv::Point2d> distorted = pixel_grid();
  std::vector<cv::Point2d> cv_ideal;
  cv::fisheye::undistortPoints(distorted, cv_ideal, kCvK, D, cv::noArray(), cv::noArray(),
                               kConverged);
  std::vector<Vec2<double>> undistorted;
  const double worst_inverse = worst_inverse_px(lens, distorted, cv_ideal, undistorted);
  std::vector<cv::Point2d> ideal;
  for (const Vec2<double>& p : undistorted) ideal.emplace_back(p.x(), p.y());
  EXPECT_LT(worst_inverse, 1e-6) << "pixels between our inverse and OpenCV's";
  std::vector<cv::Point2d> cv_pixels;
  cv::fisheye::distortPoints(ideal, cv_pixels, kCvK, D);
  for (std::size_t i = 0; i < ideal.size(); ++i) {
    const Vec2<double> ours = kK.pixel(lens.distort(Vec2<double>(ideal[i].x, ideal[i].y)));
    EXPECT_NEAR(ours.x(), cv_pixels[i].x, 1e-9);
    EXPECT_NEAR(ours.y(), cv_pixels[i].y, 1e-9);
  }
}

}  // namespace
