// Gray images, PGM, Otsu, blob detection: exact moments on hand-drawn blobs, sub-pixel accuracy
// against the renderer's truth over random poses, sizes, contrasts and positions, degenerate
// frames.
#include <array>
#include <cmath>
#include <random>
#include <sstream>
#include <tuple>
#include <vector>

#include <ibvs/vision/blob_detector.hpp>
#include <ibvs/vision/disc_centre.hpp>
#include <ibvs/vision/dot_tracker.hpp>
#include <ibvs/vision/block_sums.hpp>
#include <ibvs/vision/pgm.hpp>

#include "allocation_counter.hpp"
#include "vision_test_support.hpp"

namespace ibvs::test {
namespace {

using namespace ibvs::vision;

TEST(GrayImage, ViewHonoursStrideAndRectClips) {
  std::vector<std::uint8_t> buffer(5 * 3, 0);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) buffer[std::size_t(y * 5 + x)] = std::uint8_t(10 * y + x);
  const GrayImageView v(buffer.data(), 3, 3, 5);
  EXPECT_TRUE(v.valid());
  EXPECT_EQ(v.at(2, 1), 12);
  EXPECT_EQ(v.at(0, 2), 20);
  EXPECT_FALSE(GrayImageView(buffer.data(), 6, 2, 5).valid());  // stride < width
  EXPECT_FALSE(GrayImageView(nullptr, 3, 3, 3).valid());
  const Rect r = Rect{-2, 1, 4, 10}.clipped_to(v.bounds());
  EXPECT_EQ(r.x, 0);
  EXPECT_EQ(r.y, 1);
  EXPECT_EQ(r.width, 2);
  EXPECT_EQ(r.height, 2);
  EXPECT_TRUE((Rect{10, 10, 3, 3}.clipped_to(v.bounds()).empty()));
}

TEST(Pgm, BinaryRoundTripOfAStridedView) {
  GrayImage padded(7, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 7; ++x) padded.at(x, y) = std::uint8_t(x < 5 ? 30 * y + x : 255);
  const GrayImageView view(padded.data(), 5, 4, 7);
  std::stringstream io;
  ASSERT_EQ(write_pgm(io, view), PgmStatus::ok);
  GrayImage back;
  ASSERT_EQ(read_pgm(io, back), PgmStatus::ok);
  ASSERT_EQ(back.width(), 5);
  ASSERT_EQ(back.height(), 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) EXPECT_EQ(back.at(x, y), view.at(x, y));
}

TEST(Pgm, AsciiWithCommentsAndMaxvalRescaling) {
  std::stringstream io("P2\n# a comment\n3 1\n# another\n15\n0 15 5\n");
  GrayImage img;
  ASSERT_EQ(read_pgm(io, img), PgmStatus::ok);
  EXPECT_EQ(img.at(0, 0), 0);
  EXPECT_EQ(img.at(1, 0), 255);
  EXPECT_EQ(img.at(2, 0), 85);
}

TEST(Pgm, BadFilesGiveNamedStatuses) {
  GrayImage img;
  std::stringstream a("P6\n1 1\n255\nabc");
  EXPECT_EQ(read_pgm(a, img), PgmStatus::not_pgm);
  std::stringstream b("P5\n4 4\n255\nab");
  EXPECT_EQ(read_pgm(b, img), PgmStatus::truncated);
  std::stringstream c("P5\n4 4\n65535\n");
  EXPECT_EQ(read_pgm(c, img), PgmStatus::unsupported_depth);
  std::stringstream d("P5\n0 4\n255\n");
  EXPECT_EQ(read_pgm(d, img), PgmStatus::bad_header);
  EXPECT_EQ(read_pgm("/nonexistent/frame.pgm", img), PgmStatus::cannot_open);
}

// A 119-byte file whose header says 65535 × 65535 (4.3 GB) is refused by the 16 Mpixel cap; a
// header within the cap but with the pixels missing is truncated before the image is touched.
TEST(Pgm, HostileHeadersAllocateNothingForPixelsThatAreNotThere) {
  GrayImage img(3, 2);
  std::stringstream huge("P5\n65535 65535\n255\n" + std::string(100, 'x'));
  EXPECT_EQ(read_pgm(huge, img), PgmStatus::bad_header);
  std::stringstream big("P5\n4096 4096\n255\n" + std::string(100, 'x'));
  EXPECT_EQ(read_pgm(big, img), PgmStatus::truncated);
  std::stringstream ascii("P2\n4096 4096\n255\n1 2 3");
  EXPECT_EQ(read_pgm(ascii, img), PgmStatus::truncated);
  EXPECT_EQ(img.width(), 3) << "the image is resized only once every pixel was read";
  EXPECT_EQ(img.height(), 2);
  std::stringstream cap("P5\n4097 4096\n255\n");
  EXPECT_EQ(read_pgm(cap, img), PgmStatus::bad_header);
}

// The local threshold's tile statistics on uniform blocks of 0s and 255s at both extreme levels,
// in widths and heights that would show a 16-bit or byte lane overflowing.
TEST(BlockSums, UniformBlocksAtExtremeLevels) {
  for (const int width : {8, 24, 256})
    for (const int height : {129, 256, 511})
      for (const std::uint8_t v : {std::uint8_t(0), std::uint8_t(255)}) {
        const std::vector<std::uint8_t> block(std::size_t(width * height), v);
        const auto n = std::uint32_t(width * height);
        EXPECT_EQ(block_sum(block.data(), width, width, height), n * v) << width << "x" << height;
        for (const std::uint8_t level : {std::uint8_t(0), std::uint8_t(255)}) {
          const BackgroundSide all{n * v, n};
          const BackgroundSide none{0, 0};
          EXPECT_EQ(background_side<true>(block.data(), width, width, height, level),
                    v >= level ? all : none)
              << width << "x" << height << " of " << int(v) << ", level " << int(level);
          EXPECT_EQ(background_side<false>(block.data(), width, width, height, level),
                    v <= level ? all : none)
              << width << "x" << height << " of " << int(v) << ", level " << int(level);
        }
      }
}

TEST(Otsu, SplitsTwoModesAndRefusesOne) {
  Histogram h{};
  h[40] = 300;
  h[45] = 100;
  h[200] = 500;
  h[210] = 50;
  const OtsuSplit s = otsu(h);
  EXPECT_GE(s.threshold, 45);
  EXPECT_LT(s.threshold, 200);
  EXPECT_NEAR(s.dark_mean, (40.0 * 300 + 45.0 * 100) / 400, 1e-9);
  Histogram one{};
  one[77] = 1000;
  EXPECT_EQ(otsu(one).threshold, -1);
}

// A wall of 1,000 pixels within ±1 of 200 (median 200, MAD 1, so 3σ = 4.4 levels) and 50 pixels
// at 170: the dot's side begins max(5, min_contrast / 2 = 10) levels below the median.
TEST(TailThreshold, BeginsBeyondTheWallsNoiseByHand) {
  Histogram h{};
  h[199] = 300;
  h[200] = 400;
  h[201] = 300;
  h[170] = 50;
  EXPECT_EQ(tail_threshold(h, true, 20, 5), 190);  // the dark class [0, 190]
  EXPECT_EQ(tail_threshold(h, true, 20, 51), -1);  // too few pixels beyond
  EXPECT_EQ(tail_threshold(h, false, 20, 5), -1);  // nothing brighter than 210
  h[240] = 20;
  EXPECT_EQ(tail_threshold(h, false, 20, 5), 209);  // the light class (209, 255]
  // A noisier wall, 190-210 evenly: median 200, MAD 5, 3σ = 22.2, so 23 levels.
  Histogram wide{};
  for (int v = 190; v <= 210; ++v) wide[std::size_t(v)] = 100;
  wide[150] = 30;
  EXPECT_EQ(tail_threshold(wide, true, 20, 5), 200 - 23);
  EXPECT_EQ(tail_threshold(Histogram{}, true, 20, 5), -1);
}

template <class S> class Detector : public ::testing::Test {};
TYPED_TEST_SUITE(Detector, Scalars);

GrayImage filled(int w, int h, std::uint8_t v) { return GrayImage(w, h, v); }

TYPED_TEST(Detector, ExactMomentsOfARectangleAndOfAnLShape) {
  using S = TypeParam;
  GrayImage img = filled(40, 30, 220);
  for (int y = 5; y < 12; ++y)
    for (int x = 8; x < 19; ++x) img.at(x, y) = 20;  // 11 × 7 rectangle
  BlobDetector<S> det(
      {.threshold_mode = ThresholdMode::fixed, .threshold = 128, .min_ellipse_fit = 0.5},
      {.max_width = 64});
  ASSERT_EQ(det.detect(img.view()), DetectionStatus::ok);
  ASSERT_EQ(det.blobs().size(), 1u);
  const Blob<S>& b = det.blobs()[0];
  EXPECT_EQ(b.area, 77);
  EXPECT_EQ(b.box.x, 8);
  EXPECT_EQ(b.box.y, 5);
  EXPECT_EQ(b.box.width, 11);
  EXPECT_EQ(b.box.height, 7);
  EXPECT_NEAR(b.binary_centre.x(), 13.0, 1e-5);
  EXPECT_NEAR(b.binary_centre.y(), 8.0, 1e-5);
  EXPECT_NEAR(b.mu20, 121.0 / 12, 1e-4);  // a w×h rectangle: μ20/A = w²/12
  EXPECT_NEAR(b.mu02, 49.0 / 12, 1e-4);
  EXPECT_NEAR(b.mu11, 0.0, 1e-4);
  EXPECT_NEAR(b.centre.x(), 13.0, 1e-4);  // two-level image: the weighted centre is exact too
  EXPECT_NEAR(b.centre.y(), 8.0, 1e-4);
  EXPECT_NEAR(b.contrast, 200.0, 1e-3);
}

TYPED_TEST(Detector, RunsThatMeetLowerDownAreOneComponent) {
  using S = TypeParam;
  // A U: two columns joined by a bottom bar, and a separate diagonal pair (8-connected).
  GrayImage img = filled(30, 20, 255);
  for (int y = 3; y < 12; ++y) img.at(4, y) = img.at(5, y) = img.at(12, y) = img.at(13, y) = 0;
  for (int x = 4; x < 14; ++x) img.at(x, 12) = img.at(x, 13) = 0;
  for (int k = 0; k < 4; ++k) img.at(20 + k, 4 + k) = img.at(21 + k, 4 + k) = 0;
  BlobDetector<S> det({.threshold_mode = ThresholdMode::fixed,
                       .min_area = 1,
                       .max_aspect = 100,
                       .min_ellipse_fit = 0.0},
                      {.max_width = 64});
  ASSERT_EQ(det.detect(img.view()), DetectionStatus::ok);
  ASSERT_EQ(det.blobs().size(), 2u);
  int areas[2] = {det.blobs()[0].area, det.blobs()[1].area};
  std::sort(areas, areas + 2);
  EXPECT_EQ(areas[0], 8);
  EXPECT_EQ(areas[1], 9 * 4 + 20);
}

TYPED_TEST(Detector, LightOnDarkAndShapeFilters) {
  using S = TypeParam;
  GrayImage img = filled(60, 40, 10);
  for (int y = 10; y < 20; ++y)
    for (int x = 5; x < 15; ++x)
      if ((x - 9.5) * (x - 9.5) + (y - 14.5) * (y - 14.5) <= 20) img.at(x, y) = 240;  // a disc
  for (int x = 25; x < 55; ++x) img.at(x, 30) = img.at(x, 31) = 240;                  // a long bar
  BlobDetector<S> det({.polarity = Polarity::light_on_dark}, {.max_width = 64});
  ASSERT_EQ(det.detect(img.view()), DetectionStatus::ok);
  ASSERT_EQ(det.blobs().size(), 1u);  // the bar fails the aspect filter
  EXPECT_NEAR(det.blobs()[0].centre.x(), 9.5, 1e-3);
  EXPECT_NEAR(det.blobs()[0].centre.y(), 14.5, 1e-3);
  EXPECT_GT(det.blobs()[0].ellipse_fit, S(0.9));
}

// The accuracy targets of issue 4, over random tilts up to 45°, radii, contrasts 80-140 gray
// levels and sub-pixel positions. Each property is an RMS over a batch of 12 frames.
template <class S> double batch_rms(const std::vector<DotSceneParams>& batch, double noise,
                                    double blur = 0, double gradient = 0,
                                    ThresholdMode mode = ThresholdMode::otsu) {
  BlobDetector<S> det({.threshold_mode = mode}, {.max_width = 128});
  double sum = 0;
  for (const DotSceneParams& p : batch) {
    const DotScene scene = render_dot_scene(p, noise, blur, gradient);
    const DetectionStatus st = det.detect(scene.image.view());
    RC_ASSERT(st == DetectionStatus::ok);
    RC_ASSERT(det.blobs().size() == 1u);
    sum +=
        (det.blobs()[0].centre.template cast<double>() - scene.truth.image_centroid).squaredNorm();
  }
  return std::sqrt(sum / double(batch.size()));
}

TYPED_TEST(Detector, NoiseFreeDotsOfRadius4To16AreWithin005PixelRms) {
  EXPECT_TRUE(rc::check([] {
    const auto batch = *dot_scene_batch(12, 4, 16, 45);
    const double rms = batch_rms<TypeParam>(batch, 0.0);
    RC_ASSERT(rms <= 0.05);
  }));
}

TYPED_TEST(Detector, DotsOfRadius4WithNoiseSigma5AreWithin008PixelRms) {
  EXPECT_TRUE(rc::check([] {
    const auto batch = *dot_scene_batch(12, 4, 4, 45);
    const double rms = batch_rms<TypeParam>(batch, 5.0);
    RC_ASSERT(rms <= 0.08);
  }));
}

// The default refine_margin (2 px) follows a blurred dot's edge (subpixel_centre.hpp's
// edge_sigma): without the second look, a 1 px blur gave 0.018-0.027 px RMS.
TYPED_TEST(Detector, BlurredDotsNeedNoHandSizedMargin) {
  EXPECT_TRUE(rc::check([] {
    const auto batch = *dot_scene_batch(12, 4, 16, 45);
    for (const ThresholdMode mode : {ThresholdMode::local, ThresholdMode::otsu}) {
      const double rms = batch_rms<TypeParam>(batch, 0.0, 1.0, 0.0, mode);
      RC_ASSERT(rms <= 0.015);  // issue #27's target: 0.02
    }
  }));
}

// CoverageMoments::skewness is an affine invariant, 0 for a centrally symmetric distribution.
TEST(Skewness, AffineInvariantAndZeroForSymmetricWeights) {
  EXPECT_TRUE(rc::check([] {
    // Uniform draws at every size: rapidcheck's small sizes would cluster the points.
    std::mt19937 rng(*rc::gen::arbitrary<std::uint32_t>());
    std::uniform_real_distribution<double> coordinate(-10, 10), weight(0.1, 1);
    std::vector<double> xs(24), ws(12);
    for (double& x : xs) x = coordinate(rng);
    for (double& w : ws) w = weight(rng);
    Eigen::Matrix2d A;
    A << *test::real(-3, 3), *test::real(-3, 3), *test::real(-3, 3), *test::real(-3, 3);
    RC_PRE(std::abs(A.determinant()) > 0.5);
    const Eigen::Vector2d t = *vector_in<2>(-50, 50);
    // Each weight as its own column: the y-moments of one point are w·y, w·y², w·y³.
    const auto add = [&](CoverageMoments& m, const Eigen::Matrix2d& M, const Eigen::Vector2d& shift,
                         double sign) {
      for (std::size_t k = 0; k < 12; ++k) {
        const Eigen::Vector2d p = M * (sign * Eigen::Vector2d(xs[2 * k], xs[2 * k + 1])) + shift;
        const double w = ws[k];
        m.add_column(p.x(), w, w * p.y(), w * p.y() * p.y(), w * p.y() * p.y() * p.y());
      }
    };
    CoverageMoments plain, mapped, both;
    add(plain, Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero(), 1);
    add(mapped, A, t, 1);
    const double s = plain.skewness();
    RC_ASSERT(std::abs(mapped.skewness() - s) <= 1e-6 * (1 + s));
    // The set and its point reflection about t: centrally symmetric.
    add(both, A, t, 1);
    add(both, A, t, -1);
    RC_ASSERT(both.skewness() <= 1e-6);
  }));
}

/// The skewness of a unit disc with the part beyond x = c hidden, on a fine grid.
double cut_disc_skewness(double c) {
  CoverageMoments m;
  const int n = 1200;
  for (int i = 0; i < n; ++i) {
    const double x = -1 + 2 * (i + 0.5) / n;
    if (x > c) break;
    double c0 = 0, c1 = 0, c2 = 0, c3 = 0;
    for (int j = 0; j < n; ++j) {
      const double y = -1 + 2 * (j + 0.5) / n;
      if (x * x + y * y > 1) continue;
      c0 += 1;
      c1 += y;
      c2 += y * y;
      c3 += y * y * y;
    }
    m.add_column(x, c0, c1, c2, c3);
  }
  return m.skewness();
}

// A rendered dot's skewness: under the tracker's limit for a whole dot in any view, and the
// integral's value when a bar hides part of it.
TYPED_TEST(Detector, SkewnessIsNearZeroForAWholeDotAndMeasuresAHiddenPart) {
  using S = TypeParam;
  EXPECT_NEAR(cut_disc_skewness(1.0), 0, 1e-9);
  const double quarter = cut_disc_skewness(0.4);  // 25 % of the area hidden
  EXPECT_NEAR(quarter, 0.061, 0.001);
  BlobDetector<S> det({}, {.max_width = 128});
  EXPECT_TRUE(rc::check([&] {
    const auto batch = *dot_scene_batch(12, 10, 16, 45);  // semi-minor axes of 7 px and more
    for (const DotSceneParams& p : batch) {
      const DotScene whole = render_dot_scene(p, 5.0, 1.0);
      RC_ASSERT(det.detect(whole.image.view()) == DetectionStatus::ok);
      RC_ASSERT(det.blobs().size() == 1u);
      RC_ASSERT(!looks_asymmetric(det.blobs()[0], TrackerConfig<S>{}));
    }
    sim::DotSceneParams q;  // fronto-parallel, radius 20 px, a quarter hidden
    q.radius_px = 20;
    q.du = *test::real(-0.5, 0.5);
    q.dv = *test::real(-0.5, 0.5);
    q.occluder_edge = 0.4;
    q.occluder_angle = *test::real(0, 2 * M_PI);
    const DotScene cut = sim::render_dot_scene(q);
    RC_ASSERT(det.detect(cut.image.view()) == DetectionStatus::ok);
    RC_ASSERT(det.blobs().size() == 1u);
    RC_ASSERT(std::abs(double(det.blobs()[0].skewness) - quarter) <= 0.004);
  }));
}

// The pole of the vanishing line is the image of the disc's centre: exact on the renderer's
// conic, over random tilts up to 75° and look-aways that put the dot off the optical axis.
TYPED_TEST(Detector, DiscCentreImageIsThePoleOfTheVanishingLine) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check([] {
    sim::DotSceneParams p;
    p.radius_px = *test::real(4, 30);
    p.tilt = *test::real(0, 75) * M_PI / 180;
    p.azimuth = *test::real(0, 2 * M_PI);
    p.roll = *test::real(0, 2 * M_PI);
    p.look_x = *test::real(-0.3, 0.3);
    p.look_y = *test::real(-0.3, 0.3);
    const DotScene scene = sim::render_dot_scene(p);
    RC_PRE(scene.status == sim::RenderStatus::ok);
    const sim::DotTruth<double>& t = scene.truth;
    const Intrinsics<S> K{S(scene.camera.px), S(scene.camera.py), S(scene.camera.u0),
                          S(scene.camera.v0)};
    const Vec2<S> centre = disc_centre_image<S>(t.image_centroid.cast<S>(), t.covariance.cast<S>(),
                                                K, scene.normal_in_camera.cast<S>());
    const double tol = std::is_same_v<S, float> ? 2e-3 : 1e-7;
    RC_ASSERT((centre.template cast<double>() - t.projected_centre).norm() <= tol * p.radius_px);
    // Either sign and any length of the normal.
    const Vec2<S> flipped =
        disc_centre_image<S>(t.image_centroid.cast<S>(), t.covariance.cast<S>(), K,
                             (-3.0 * scene.normal_in_camera).template cast<S>());
    RC_ASSERT((flipped - centre).norm() <= S(tol * p.radius_px));
  }));
  // Edge-on through the centre, or not finite: the ellipse's centre comes back.
  const Vec2<S> c(S(10), S(20));
  const Intrinsics<S> K{S(600), S(600), S(10), S(20)};
  EXPECT_EQ(disc_centre_image<S>(c, Mat2<S>::Identity(), K, Vec3<S>(S(1), S(0), S(0))), c);
  EXPECT_EQ(disc_centre_image<S>(c, Mat2<S>::Identity(), K, Vec3<S>(S(NAN), S(0), S(1))), c);
}

// On detections: the ellipse's centre is 0.05-0.3 px off the disc's centre's image under a
// 45-60° tilt at radius 8-16 px; from the detector's covariance the pole removes the offset.
TYPED_TEST(Detector, PerspectiveCorrectCentresRemoveTheTiltBias) {
  using S = TypeParam;
  BlobDetector<S> det({}, {.max_width = 128});
  EXPECT_TRUE(rc::check([&] {
    const auto batch = *dot_scene_batch(12, 8, 16, 60);
    double before = 0, after = 0;
    for (DotSceneParams p : batch) {
      p.tilt = 0.25 * M_PI + p.tilt / 4;  // 45-60°
      const DotScene scene = render_dot_scene(p, 0.0);
      RC_ASSERT(det.detect(scene.image.view()) == DetectionStatus::ok);
      RC_ASSERT(det.blobs().size() == 1u);
      const Blob<S>& b = det.blobs()[0];
      const Intrinsics<S> K{S(scene.camera.px), S(scene.camera.py), S(scene.camera.u0),
                            S(scene.camera.v0)};
      const Vec2<S> corrected =
          disc_centre_image<S>(b.centre, b.ellipse_covariance, K, scene.normal_in_camera.cast<S>());
      before += (b.centre.template cast<double>() - scene.truth.projected_centre).squaredNorm();
      after += (corrected.template cast<double>() - scene.truth.projected_centre).squaredNorm();
    }
    before = std::sqrt(before / double(batch.size()));
    after = std::sqrt(after / double(batch.size()));
    RC_LOG() << "RMS to the disc centre's image: " << before << " px as detected, " << after
             << " px corrected\n";
    RC_ASSERT(before >= 0.05);
    RC_ASSERT(after <= 0.02);
  }));
}

TYPED_TEST(Detector, BlurAndIlluminationGradientKeepTheCentreWithin01PixelRms) {
  EXPECT_TRUE(rc::check([] {
    const auto batch = *dot_scene_batch(12, 4, 12, 45);
    const double blur = *test::real(0.3, 1.0);
    // 0.4 %/px along u and half that along v: the background spans up to ~60 % of the dot's
    // contrast over a 38-64 px frame (a whole-frame gradient of 30 % over 640 px is 0.05 %/px).
    // Otsu's first split then falls in the shaded background in ~0.15 % of frames (seeds
    // 8299449205077330106, 12963674776229044294); the detector splits the foreground again.
    const double rms = batch_rms<TypeParam>(batch, 2.0, blur, 0.004);
    RC_ASSERT(rms <= 0.1);
  }));
}

// A 64×64 frame shaded from 160 to 250 along x, with a disc of radius 5 (contrast 80 to the
// background under it) centred on a pixel centre; noise-free, no anti-aliasing.
GrayImage shaded_frame_with_disc(double cx, double cy) {
  GrayImage img(64, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const double bg = 160 + 90.0 * x / 63, d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      img.at(x, y) = std::uint8_t(std::lround(d2 <= 25 ? bg - 80 : bg));
    }
  return img;
}

TYPED_TEST(Detector, OtsuSplitsTheForegroundAgainWhenItsFirstSplitCutsAShadedBackground) {
  using S = TypeParam;
  const GrayImage img = shaded_frame_with_disc(15, 30);  // in the shaded half: 96-103
  Histogram h;
  histogram(img.view(), img.view().bounds(), h);
  const OtsuSplit first = otsu(h);
  ASSERT_GT(first.threshold,
            160);  // Otsu alone splits the background: the disc joins its shaded half
  BlobDetector<S> det({.threshold_mode = ThresholdMode::otsu}, {.max_width = 64});
  ASSERT_EQ(det.detect(img.view()), DetectionStatus::ok);
  ASSERT_EQ(det.blobs().size(), 1u);
  EXPECT_LT(det.threshold(), 160);  // the second split: under every background pixel
  EXPECT_NEAR(double(det.blobs()[0].centre.x()), 15, 0.05);
  EXPECT_NEAR(double(det.blobs()[0].centre.y()), 30, 0.05);
  // detect_single() does not split again: it says the foreground is not one dot, not that there is
  // none.
  EXPECT_EQ(det.detect_single(img.view()), DetectionStatus::not_one_dot);
  // The same frame in negative, a light dot: the light class is split again.
  GrayImage negative = img;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) negative.at(x, y) = std::uint8_t(255 - img.at(x, y));
  BlobDetector<S> light(
      {.polarity = Polarity::light_on_dark, .threshold_mode = ThresholdMode::otsu},
      {.max_width = 64});
  ASSERT_EQ(light.detect(negative.view()), DetectionStatus::ok);
  ASSERT_EQ(light.blobs().size(), 1u);
  EXPECT_GE(light.threshold(), 255 - 160);  // a light dot's pixels are > threshold
  // Its background is dark and, relative to its level, steep (~2 %/px at the dot): 0.1 px.
  EXPECT_NEAR(double(light.blobs()[0].centre.x()), 15, 0.1);
  EXPECT_NEAR(double(light.blobs()[0].centre.y()), 30, 0.1);
}

TYPED_TEST(Detector, OtsuSplitsAgainNeitherADotCutByTheEdgeNorABareGradient) {
  using S = TypeParam;
  BlobDetector<S> det({.threshold_mode = ThresholdMode::otsu}, {.max_width = 64});
  // A disc of radius 5 (a core of radius 3 at 140 in a rim at 180) cut by the left edge of a
  // 16×24 region: it spans 11 of 24 rows, not 3/4 of the region, so it is rejected; split again,
  // its core would be found inside the region with a centre biased by the cut.
  GrayImage cut = filled(40, 40, 220);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) {
      const int d2 = (x - 14) * (x - 14) + (y - 20) * (y - 20);
      if (d2 <= 25) cut.at(x, y) = d2 <= 9 ? 140 : 180;
    }
  EXPECT_EQ(det.detect(cut.view(), Rect{10, 8, 16, 24}), DetectionStatus::no_blob);
  // A bare gradient: every split crosses the frame; none may invent a dot.
  GrayImage ramp(64, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) ramp.at(x, y) = std::uint8_t(100 + 2 * x);
  const DetectionStatus st = det.detect(ramp.view());
  EXPECT_TRUE(st == DetectionStatus::no_blob || st == DetectionStatus::uniform_region)
      << to_string(st);
  EXPECT_TRUE(det.blobs().empty());
}

TYPED_TEST(Detector, DegenerateFramesGiveAClearStatus) {
  using S = TypeParam;
  BlobDetector<S> det({.threshold_mode = ThresholdMode::otsu},
                      {.max_width = 64, .max_components = 16});
  const GrayImage black = filled(32, 24, 0), white = filled(32, 24, 255);
  EXPECT_EQ(det.detect(black.view()), DetectionStatus::uniform_region);
  EXPECT_EQ(det.detect(white.view()), DetectionStatus::uniform_region);
  EXPECT_TRUE(det.blobs().empty());
  BlobDetector<S> fixed({.threshold_mode = ThresholdMode::fixed},
                        {.max_width = 64, .max_components = 16});
  EXPECT_EQ(fixed.detect(black.view()),
            DetectionStatus::no_blob);  // one component touching the border
  EXPECT_EQ(fixed.detect(white.view()), DetectionStatus::no_blob);
  GrayImage single = filled(32, 24, 255);
  single.at(10, 10) = 0;
  EXPECT_EQ(det.detect(single.view()), DetectionStatus::no_blob);  // area 1 < min_area
  EXPECT_EQ(det.detect(GrayImageView(nullptr, 32, 24, 32)), DetectionStatus::invalid_image);
  EXPECT_EQ(det.detect(GrayImageView(white.data(), 32, 24, 16)), DetectionStatus::invalid_image);
  EXPECT_EQ(det.detect(white.view(), Rect{100, 100, 10, 10}), DetectionStatus::empty_region);
  EXPECT_EQ(BlobDetector<S>({}, {.max_width = 16}).detect(white.view()),
            DetectionStatus::region_too_wide);
  GrayImage checker = filled(32, 24, 255);
  for (int y = 0; y < 24; y += 2)
    for (int x = 0; x < 32; x += 2) checker.at(x, y) = 0;
  EXPECT_EQ(det.detect(checker.view()), DetectionStatus::too_many_components);  // 16-entry table
  GrayImage tiny = filled(1, 1, 0);
  EXPECT_EQ(det.detect(tiny.view()), DetectionStatus::uniform_region);
}

TYPED_TEST(Detector, StrideLargerThanWidthIgnoresThePadding) {
  using S = TypeParam;
  // A 40×30 frame in rows of 64 bytes; the padding holds dark "dots" that must not be seen.
  std::vector<std::uint8_t> buffer(64 * 30, 0);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) buffer[std::size_t(y * 64 + x)] = 230;
  for (int y = 12; y < 18; ++y)
    for (int x = 20; x < 26; ++x) buffer[std::size_t(y * 64 + x)] = 30;
  BlobDetector<S> det({.min_ellipse_fit = 0.5}, {.max_width = 64});
  const GrayImageView view(buffer.data(), 40, 30, 64);
  ASSERT_EQ(det.detect(view), DetectionStatus::ok);
  ASSERT_EQ(det.blobs().size(), 1u);
  EXPECT_NEAR(det.blobs()[0].centre.x(), 22.5, 1e-4);
  EXPECT_NEAR(det.blobs()[0].centre.y(), 14.5, 1e-4);
}

// The sub-pixel centre reads the grown box only: an image that goes on past it and one that ends
// there give the same centre, bit for bit, and the second is not read past its end (the sanitize
// preset runs this).
TYPED_TEST(Detector, TheSubPixelCentreIsTheSameWhetherTheImageEndsAtTheDotOrGoesOn) {
  using S = TypeParam;
  int cut_short = 0;
  for (double radius = 4.0; radius < 12.0; radius += 0.35) {
    const DotScene scene =
        render_dot_scene({radius, 0.3, 1.0, 0.5, 0.2, -0.1, 200, 110, 7}, 2.0, 0.5, 0.004);
    DetectorConfig config;
    config.threshold_mode = ThresholdMode::fixed;
    config.threshold = 145;
    BlobDetector<S> det(config, {.max_width = 128});
    ASSERT_EQ(det.detect(scene.image.view()), DetectionStatus::ok) << radius;
    ASSERT_EQ(det.blobs().size(), 1u) << radius;
    const Blob<S> whole = det.blobs()[0];
    // The same pixels in an image that ends where the grown box ends.
    const int width = whole.box.right() + config.refine_margin, height = scene.image.height();
    ASSERT_LT(width, scene.image.width());
    GrayImage cut(width, height);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) cut.at(x, y) = scene.image.view().at(x, y);
    ASSERT_EQ(det.detect(cut.view()), DetectionStatus::ok) << radius;
    ASSERT_EQ(det.blobs().size(), 1u) << radius;
    EXPECT_EQ(det.blobs()[0].centre, whole.centre) << radius;
    EXPECT_EQ(det.blobs()[0].contrast, whole.contrast) << radius;
    cut_short += (whole.box.width + 2 * config.refine_margin) % 8 != 0;
  }
  EXPECT_GT(cut_short, 10);  // most boxes are not a whole number of blocks wide
}

TYPED_TEST(Detector, ABlobCutByTheRegionEdgeIsRejected) {
  using S = TypeParam;
  GrayImage img = filled(40, 40, 230);
  for (int y = 15; y < 22; ++y)
    for (int x = 15; x < 22; ++x) img.at(x, y) = 20;
  BlobDetector<S> det({.min_ellipse_fit = 0.5}, {.max_width = 64});
  EXPECT_EQ(det.detect(img.view(), Rect{18, 0, 22, 40}), DetectionStatus::no_blob);
  EXPECT_EQ(det.detect(img.view(), Rect{10, 10, 20, 20}), DetectionStatus::ok);
}

TYPED_TEST(Detector, LocalThresholdSurvivesAnIlluminationGradientThatDefeatsOtsu) {
  using S = TypeParam;
  // The wall target from 1.5 m with the gain going from 0.74 at the left edge to 1.26 at the right.
  sim::DotRenderOptions<double> o;
  o.background = 205;
  o.dot = 35;
  o.noise_sigma = 2;
  o.gradient_u = 0.0008;
  const auto target = wall_target();
  std::array<sim::DotTruth<double>, 4> truth{};
  vision::GrayImage img(640, 480);
  ASSERT_EQ(sim::DotRenderer<double>(o).render(img.mutable_view(), vga_intrinsics(),
                                               robot_camera(0.5, 0.05, 0), Eigen::Vector3d::UnitX(),
                                               target, truth),
            sim::RenderStatus::ok);
  const auto dots_found = [&](const BlobDetector<S>& det) {
    int n = 0;
    for (const auto& t : truth) {
      double best = 1e9;
      for (const Blob<S>& b : det.blobs())
        best = std::min(best, (b.centre.template cast<double>() - t.image_centroid).norm());
      n += best < 0.1;
    }
    return n;
  };
  BlobDetector<S> otsu_detector({.threshold_mode = ThresholdMode::otsu}, {.max_width = 640});
  const DetectionStatus otsu_status = otsu_detector.detect(img.view());
  // Otsu splits the shaded background instead: not exactly the four dots.
  EXPECT_TRUE(otsu_status != DetectionStatus::ok || otsu_detector.blobs().size() != 4u ||
              dots_found(otsu_detector) < 4);
  BlobDetector<S> local({.threshold_mode = ThresholdMode::local},
                        {.max_width = 640, .max_height = 480});
  ASSERT_EQ(local.detect(img.view()), DetectionStatus::ok);
  EXPECT_EQ(local.blobs().size(), 4u);
  EXPECT_EQ(dots_found(local), 4);
  EXPECT_EQ((BlobDetector<S>({.threshold_mode = ThresholdMode::local},
                             {.max_width = 640, .max_height = 200})
                 .detect(img.view())),
            DetectionStatus::region_too_tall);
}

// Dots 30 gray levels darker than a bright (200) or a dim (70) wall, with noise of σ = 5 and a
// 60-level illumination gradient across the frame: the tracker's full-frame settings (local
// tiles) find the four dots and nothing else.
TYPED_TEST(Detector, LowContrastDotsAreFoundOnBrightAndDimWalls) {
  using S = TypeParam;
  for (const double background : {200.0, 70.0}) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(testing::Message() << "background " << background << " seed " << seed);
      sim::DotRenderOptions<double> o;
      o.background = background;
      o.dot = background - 30;
      o.noise_sigma = 5;
      o.blur_sigma = 0.5;
      o.gradient_u = 60.0 / background / 640.0;
      const auto target = wall_target();
      std::array<sim::DotTruth<double>, 4> truth{};
      vision::GrayImage img(640, 480);
      ASSERT_EQ(sim::DotRenderer<double>(o, seed).render(img.mutable_view(), vga_intrinsics(),
                                                         robot_camera(0.5, 0.05, 0),
                                                         Eigen::Vector3d::UnitX(), target, truth),
                sim::RenderStatus::ok);
      BlobDetector<S> detector({}, {.max_width = 640, .max_height = 480});  // the defaults
      const DetectionStatus status = detector.detect(img.view());
      ASSERT_EQ(status, DetectionStatus::ok) << to_string(status);
      EXPECT_EQ(detector.blobs().size(), 4u);
      for (const auto& t : truth) {
        double best = 1e9;
        for (const Blob<S>& b : detector.blobs())
          best = std::min(best, (b.centre.template cast<double>() - t.image_centroid).norm());
        EXPECT_LT(best, 0.3);
      }
    }
  }
}

// A dot of radius 4 px and 30 levels under σ = 5 noise is 3.5 % of its window: Otsu halves the
// wall's noise instead (classes ~8 levels apart), and the detector thresholds 3σ beyond the
// wall's median. Every such dot is found, on a bright and on a dim wall, and windows of noise
// alone give no blob.
TYPED_TEST(Detector, ASmallFaintDotInNoiseIsFoundWhereOtsuHalvesTheWall) {
  using S = TypeParam;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  BlobDetector<S> detector({.threshold_mode = ThresholdMode::otsu}, {.max_width = 64});
  for (const double background : {200.0, 70.0}) {
    int missed = 0;
    double worst = 0;
    for (int t = 0; t < 100; ++t) {
      const DotScene scene =
          render_dot_scene({4, 0, 0, 2 * M_PI * unit(rng), unit(rng) - 0.5, unit(rng) - 0.5,
                            background, 30, std::uint32_t(rng())},
                           5);
      if (detector.detect(scene.image.view()) != DetectionStatus::ok ||
          detector.blobs().size() != 1) {
        ++missed;
        continue;
      }
      worst = std::max(
          worst,
          (detector.blobs()[0].centre.template cast<double>() - scene.truth.image_centroid).norm());
    }
    EXPECT_LE(missed, 1) << "background " << background;
    EXPECT_LT(worst, 0.5) << "background " << background;
    for (int t = 0; t < 100; ++t) {
      const DotScene noise =
          render_dot_scene({4, 0, 0, 0, 0, 0, background, 0, std::uint32_t(rng())}, 5);
      const DetectionStatus status = detector.detect(noise.image.view());
      EXPECT_TRUE(status == DetectionStatus::no_blob || status == DetectionStatus::uniform_region)
          << to_string(status) << ", background " << background;
    }
  }
}

// The local threshold takes a tile's level from its brightest neighbour, so on the shaded side
// of a 12-level step in the wall it asks 20 levels below the lit side. A dip 24 levels under the
// lit side passes it and every shape filter, but it is 12 levels under the wall around it (as a
// clump of noise would be): fainter than min_contrast, not a dot. 12 levels deeper, it is one.
TYPED_TEST(Detector, AFaintDipIsNotADot) {
  using S = TypeParam;
  vision::GrayImage img(96, 64, 200);
  for (int y = 0; y < 64; ++y)
    for (int x = 48; x < 96; ++x) img.at(x, y) = 188;
  const auto dip = [&](std::uint8_t level) {
    for (int y = 28; y < 32; ++y)
      for (int x = 68; x < 72; ++x) img.at(x, y) = level;
  };
  dip(176);
  BlobDetector<S> detector({}, {.max_width = 96, .max_height = 64});
  EXPECT_EQ(detector.detect(img.view()), DetectionStatus::no_blob);
  EXPECT_EQ(detector.counts().components, 1);
  EXPECT_EQ(detector.counts().faint, 1);
  dip(164);
  ASSERT_EQ(detector.detect(img.view()), DetectionStatus::ok);
  ASSERT_EQ(detector.blobs().size(), 1u);
  EXPECT_NEAR(double(detector.blobs()[0].contrast), 24, 0.5);
  EXPECT_TRUE(near(detector.blobs()[0].centre, Vec2<S>(S(69.5), S(29.5)), 1e-3));
}

// A detection says why it found what it found: every component is counted once, by the first
// filter that rejects it.
TYPED_TEST(Detector, CountsSayWhyNothingWasFound) {
  using S = TypeParam;
  vision::GrayImage img(64, 48, 200);
  BlobDetector<S> detector({.threshold_mode = ThresholdMode::fixed, .threshold = 128},
                           {.max_width = 64});
  ASSERT_EQ(detector.detect(img.view()), DetectionStatus::no_blob);
  EXPECT_EQ(detector.counts().components, 0);  // too little contrast: nothing under 128
  const auto paint = [&](int x0, int y0, int w, int h) {
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) img.mutable_view().at(x, y) = 20;
  };
  paint(2, 2, 1, 2);     // 2 px: smaller than min_area
  paint(10, 10, 20, 2);  // a bar: elongated
  paint(0, 30, 4, 4);    // at the edge
  paint(40, 30, 6, 6);   // a dot
  ASSERT_EQ(detector.detect(img.view()), DetectionStatus::ok);
  const DetectionCounts& n = detector.counts();
  EXPECT_EQ(n.components, 4);
  EXPECT_EQ(n.too_small, 1);
  EXPECT_EQ(n.elongated, 1);
  EXPECT_EQ(n.at_edge, 1);
  EXPECT_EQ(n.accepted, 1);
  EXPECT_EQ(n.too_large + n.not_elliptic, 0);
  EXPECT_EQ(describe(n, detector.config()),
            "4 component(s), 1 accepted: 1 smaller than min_area 5, 0 larger than max_area 40000, "
            "1 at the edge, 1 longer than max_aspect 4.0, 0 fit under min_ellipse_fit 0.80, 0 "
            "fainter than min_contrast 20");
  EXPECT_EQ(detector.detect(GrayImageView{}), DetectionStatus::invalid_image);
  EXPECT_EQ(detector.counts().components, 0);
  // The local threshold asks max(min_contrast 20, 0.1 × 200) of a dot on a wall of 200: a dot
  // 12 levels darker is not found, and the counts say by how much.
  vision::GrayImage faint(64, 48, 200);
  for (int y = 20; y < 28; ++y)
    for (int x = 30; x < 38; ++x) faint.at(x, y) = 188;
  BlobDetector<S> local({}, {.max_width = 64});
  ASSERT_EQ(local.detect(faint.view()), DetectionStatus::no_blob);
  EXPECT_EQ(local.counts().components, 0);
  EXPECT_EQ(local.counts().contrast, 12);
  EXPECT_EQ(local.counts().contrast_needed, 20);
  EXPECT_NE(describe(local.counts(), local.config())
                .find("12 gray levels off it, the threshold "
                      "asks 20"),
            std::string::npos)
      << describe(local.counts(), local.config());
  for (int y = 20; y < 28; ++y)
    for (int x = 30; x < 38; ++x) faint.at(x, y) = 170;  // 30 levels: found
  ASSERT_EQ(local.detect(faint.view()), DetectionStatus::ok);
  EXPECT_EQ(local.counts().contrast, 0);  // measured only when nothing was found
}

// The row scans skip background a block of pixels at a time and find run ends pixel by pixel:
// 40 runs of many starts and lengths per threshold and polarity, their pixels one gray level
// either side of the threshold, must come back exact from detect() and detect_single(), over the
// whole width and over regions that start inside the row and are narrower than a block.
TYPED_TEST(Detector, RunsAreExactAtEveryOffsetLengthAndThreshold) {
  using S = TypeParam;
  constexpr int kWidth = 37, kRows = 3 * 40;
  const DetectorConfig shapeless{.threshold_mode = ThresholdMode::fixed,
                                 .min_contrast = 0,
                                 .min_area = 1,
                                 .max_aspect = 1e9,
                                 .min_ellipse_fit = 0.0};
  int checked = 0;
  for (const Polarity polarity : {Polarity::dark_on_light, Polarity::light_on_dark})
    for (const int t : {0, 1, 2, 7, 8, 9, 127, 128, 129, 200, 254, 255}) {
      const bool dark = polarity == Polarity::dark_on_light;
      if (dark ? t < 1 : t > 254) continue;  // no byte is below (above) it
      // The levels nearest the threshold on each side: dark foreground < t ≤ background, light
      // foreground > t ≥ background.
      const std::uint8_t fg = std::uint8_t(dark ? t - 1 : t + 1), bg = std::uint8_t(t);
      GrayImage img(kWidth, kRows, bg);
      std::vector<Rect> runs;
      for (int k = 0; k < kRows / 3;
           ++k) {  // row 3k + 1: run [a, a + n), within columns 1 .. kWidth − 2
        const int a = 1 + (7 * k + t) % 20, n = 1 + (11 * k + 3 * t) % (kWidth - 1 - a);
        for (int x = a; x < a + n; ++x) img.at(x, 3 * k + 1) = fg;
        runs.push_back({a, 3 * k + 1, n, 1});
      }
      DetectorConfig config = shapeless;
      config.polarity = polarity;
      config.threshold = t;
      BlobDetector<S> det(config, {.max_width = 64, .max_height = kRows});
      ASSERT_EQ(det.detect(img.view()), DetectionStatus::ok) << t;
      ASSERT_EQ(det.blobs().size(), runs.size()) << t;
      for (std::size_t k = 0; k < runs.size(); ++k) {
        const Blob<S>& b = det.blobs()[k];
        EXPECT_EQ(b.box.x, runs[k].x) << t << " " << k;
        EXPECT_EQ(b.box.y, runs[k].y) << t << " " << k;
        EXPECT_EQ(b.area, runs[k].width) << t << " " << k;
      }
      BlobDetector<S> single(config, {.max_width = 64, .max_height = kRows});
      for (std::size_t k = 0; k < runs.size(); ++k) {
        const Rect& r = runs[k];
        const int x0 = std::max(0, r.x - 1 - int(k % 3));
        const Rect whole{0, r.y - 1, kWidth, 3},
            part{x0, r.y - 1, r.x + r.width + 1 + int(k % 5) - x0, 3};
        for (const Rect& region : {whole, part}) {
          ASSERT_EQ(single.detect_single(img.view(), region), DetectionStatus::ok)
              << t << " " << r.x << " " << region.x;
          EXPECT_EQ(single.blobs()[0].box.x, r.x);
          EXPECT_EQ(single.blobs()[0].area, r.width);
          ASSERT_EQ(det.detect(img.view(), region), DetectionStatus::ok)
              << t << " " << r.x << " " << region.x;
          EXPECT_EQ(det.blobs()[0].area, r.width);
        }
        ++checked;
      }
    }
  EXPECT_EQ(checked, 22 * 40);
  // Thresholds no byte passes: nothing is foreground, by the block scan or otherwise.
  const GrayImage gray(kWidth, 9, 255), black(kWidth, 9, 0);
  for (const auto& [polarity, t, img] : {std::tuple{Polarity::dark_on_light, 0, &black},
                                         std::tuple{Polarity::light_on_dark, 255, &gray}}) {
    DetectorConfig config = shapeless;
    config.polarity = polarity;
    config.threshold = t;
    BlobDetector<S> det(config, {.max_width = 64});
    EXPECT_EQ(det.detect(img->view()), DetectionStatus::no_blob) << t;
    EXPECT_EQ(det.detect_single(img->view()), DetectionStatus::no_blob) << t;
  }
}

// detect_single() takes a region's one dot. When it accepts, its blob is detect()'s
// for the same region, bit for bit; when it finds nothing, so does detect(). Random dots, the
// tracker's fixed threshold halfway to the background and Otsu's; per dot a tight window up to
// 2 px off it, which must mostly be accepted, and one up to 10 px off, often cut by the image's
// edge or cutting the dot.
TYPED_TEST(Detector, DetectSingleMatchesDetectOrRefuses) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check([] {
    const auto batch = *dot_scene_batch(12, 4, 16, 45);
    const double noise = *test::real(0, 3), blur = *test::real(0, 0.8);
    const bool otsu = *rc::gen::arbitrary<bool>();
    int accepted = 0;
    for (const DotSceneParams& p : batch) {
      const DotScene scene = render_dot_scene(p, noise, blur);
      const DetectorConfig config{
          .threshold_mode = otsu ? ThresholdMode::otsu : ThresholdMode::fixed,
          .threshold = int(std::lround(p.background - 0.5 * p.contrast))};
      BlobDetector<S> labelled(config, {.max_width = 128}), single(config, {.max_width = 128});
      const double half = p.radius_px * 1.6 + 4;
      for (const double off : {2.0, 10.0}) {
        const Vec2<double> at = scene.truth.image_centroid +
                                Vec2<double>(*test::real(-off, off), *test::real(-off, off));
        const Rect window{int(std::floor(at.x() - half)), int(std::floor(at.y() - half)),
                          int(2 * half) + 2, int(2 * half) + 2};
        const DetectionStatus s = single.detect_single(scene.image.view(), window);
        const DetectionStatus d = labelled.detect(scene.image.view(), window);
        RC_ASSERT(s == DetectionStatus::ok || s == DetectionStatus::no_blob ||
                  s == DetectionStatus::not_one_dot || s == DetectionStatus::uniform_region);
        if (s == DetectionStatus::not_one_dot) continue;
        RC_ASSERT(d == s);
        if (s != DetectionStatus::ok) continue;
        accepted += off == 2.0;
        RC_ASSERT(single.blobs().size() == 1u);
        RC_ASSERT(labelled.blobs().size() == 1u);
        const Blob<S>& a = single.blobs()[0];
        const Blob<S>& b = labelled.blobs()[0];
        RC_ASSERT(a.centre == b.centre);
        RC_ASSERT(a.binary_centre == b.binary_centre);
        RC_ASSERT(a.area == b.area);
        RC_ASSERT((a.box.x == b.box.x && a.box.y == b.box.y && a.box.width == b.box.width &&
                   a.box.height == b.box.height));
        RC_ASSERT((a.mu20 == b.mu20 && a.mu11 == b.mu11 && a.mu02 == b.mu02));
        RC_ASSERT((a.contrast == b.contrast && a.background == b.background));
        RC_ASSERT((scene.truth.image_centroid - a.centre.template cast<double>()).norm() < 0.3);
      }
    }
    RC_ASSERT(accepted >= 10);  // a dot alone in its window is accepted
  }));
}

TYPED_TEST(Detector, DetectSingleRefusesWhatIsNotOneDot) {
  using S = TypeParam;
  const auto disc = [](GrayImage& img, double cx, double cy, double r) {
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) img.at(x, y) = 30;
  };
  BlobDetector<S> det({.threshold_mode = ThresholdMode::fixed},
                      {.max_width = 64, .max_height = 48});
  GrayImage img = filled(64, 48, 220);
  disc(img, 20, 20, 6);
  const Rect window{8, 8, 25, 25};
  ASSERT_EQ(det.detect_single(img.view(), window), DetectionStatus::ok);
  EXPECT_NEAR(det.blobs()[0].centre.x(), 20.0, 1e-3);

  GrayImage two = img;  // a second dot in the window: two runs in a row
  disc(two, 29, 20, 2);
  EXPECT_EQ(det.detect_single(two.view(), window), DetectionStatus::not_one_dot);
  EXPECT_EQ(det.detect(two.view(), window), DetectionStatus::ok);  // labelling still finds the dot

  GrayImage speck = img;  // a speck below the dot, rows of background between them
  speck.at(20, 29) = 30;
  EXPECT_EQ(det.detect_single(speck.view(), window), DetectionStatus::not_one_dot);

  GrayImage diagonal =
      img;  // rows whose runs do not touch: (20, 27) is 8-connected to the dot, (23, 28) is not
  diagonal.at(20, 27) = 30, diagonal.at(23, 28) = 30;
  EXPECT_EQ(det.detect_single(diagonal.view(), window), DetectionStatus::not_one_dot);

  GrayImage ring = img;  // a ring: its middle rows hold two runs
  disc(ring, 20, 20, 6);
  for (int y = 17; y <= 23; ++y)
    for (int x = 17; x <= 23; ++x) ring.at(x, y) = 220;
  EXPECT_EQ(det.detect_single(ring.view(), window), DetectionStatus::not_one_dot);

  // A dot cut by the region's edge is rejected as detect() rejects it; an empty region has none.
  EXPECT_EQ(det.detect_single(img.view(), Rect{17, 8, 20, 25}), DetectionStatus::no_blob);
  EXPECT_EQ(det.detect(img.view(), Rect{17, 8, 20, 25}), DetectionStatus::no_blob);
  EXPECT_EQ(det.detect_single(img.view(), Rect{36, 8, 20, 25}), DetectionStatus::no_blob);
  EXPECT_EQ(det.detect_single(img.view(), Rect{100, 8, 20, 25}), DetectionStatus::empty_region);
  EXPECT_EQ(det.detect_single(GrayImageView(), window), DetectionStatus::invalid_image);
  EXPECT_EQ((BlobDetector<S>({.threshold_mode = ThresholdMode::fixed},
                             {.max_width = 64, .max_height = 20})
                 .detect_single(img.view(), window)),
            DetectionStatus::region_too_tall);
  EXPECT_STREQ(to_string(DetectionStatus::not_one_dot), "not_one_dot");
}

TYPED_TEST(Detector, DetectionAllocatesNothing) {
  using S = TypeParam;
  const DotScene scene = render_dot_scene({8, 0.3, 1, 2, 0.1, -0.2, 200, 120, 3}, 3.0);
  BlobDetector<S> det({.threshold_mode = ThresholdMode::otsu}, {.max_width = 128});
  ASSERT_EQ(det.detect(scene.image.view()), DetectionStatus::ok);
  BlobDetector<S> local({.threshold_mode = ThresholdMode::local}, {.max_width = 128});
  int failures = 0;
  AllocationCounter counter;
  for (int k = 0; k < 10; ++k)
    failures += (det.detect(scene.image.view()) != DetectionStatus::ok) +
                (local.detect(scene.image.view()) != DetectionStatus::ok) +
                (det.detect_single(scene.image.view()) != DetectionStatus::ok);
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(local.blobs().size(), 1u);
}

}  // namespace
}  // namespace ibvs::test
