// Four-dot ordering and tracking on rendered sequences of a robot approaching the wall target:
// identity through the approach and fast rotation, a hidden dot lost then recovered, a distractor
// never taken for a dot, a dot leaving the image lost, degenerate frames, no allocation per step.
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include <ibvs/loop/tracked_features.hpp>
#include <ibvs/vision/dot_ordering.hpp>
#include <ibvs/vision/dot_tracker.hpp>

#include "allocation_counter.hpp"
#include "vision_test_support.hpp"

namespace ibvs::test {
namespace {

using namespace ibvs::vision;

template <class S> class Ordering : public ::testing::Test {};
TYPED_TEST_SUITE(Ordering, Scalars);

TYPED_TEST(Ordering, RecoversTheDesiredOrderOfARotatedScaledShuffledSet) {
  using S = TypeParam;
  EXPECT_TRUE(rc::check([] {
    const std::array<Vec2<S>, 4> desired{Vec2<S>(S(200), S(140)), Vec2<S>(S(420), S(150)),
                                         Vec2<S>(S(410), S(330)), Vec2<S>(S(220), S(340))};
    const double angle = *test::real(-0.6, 0.6);  // < 45°: the ordering's assumption for a square
    const double scale = *test::real(0.3, 3.0);
    const Eigen::Vector2d shift = *vector_in<2>(-200, 200);
    const auto noise = *rc::gen::container<std::vector<double>>(8, test::real(-3, 3));
    std::array<int, 4> perm{0, 1, 2, 3};
    const int shuffles = *rc::gen::inRange(0, 24);
    for (int k = 0; k < shuffles; ++k) std::next_permutation(perm.begin(), perm.end());
    std::array<Vec2<S>, 4> seen{};
    const Eigen::Rotation2D<double> rot(angle);
    for (std::size_t j = 0; j < 4; ++j) {
      const Eigen::Vector2d p =
          scale * (rot * (desired[j].template cast<double>() - Eigen::Vector2d(310, 240))) +
          Eigen::Vector2d(310, 240) + shift + Eigen::Vector2d(noise[2 * j], noise[2 * j + 1]);
      seen[std::size_t(perm[j])] = p.cast<S>();
    }
    const std::array<int, 4> order = order_by_angle<S, 4>(seen, desired);
    for (std::size_t j = 0; j < 4; ++j) RC_ASSERT(order[j] == perm[j]);
  }));
}

TYPED_TEST(Ordering, SimilarityFitIsExactOnASimilarity) {
  using S = TypeParam;
  const std::array<Vec2<S>, 4> ref{Vec2<S>(S(0), S(0)), Vec2<S>(S(10), S(0)), Vec2<S>(S(10), S(10)),
                                   Vec2<S>(S(0), S(10))};
  std::array<Vec2<S>, 4> cur{};
  const std::complex<S> a = std::polar(S(1.7), S(0.4)), b(S(5), S(-3));
  for (std::size_t i = 0; i < 4; ++i) {
    const std::complex<S> z = a * std::complex<S>(ref[i].x(), ref[i].y()) + b;
    cur[i] = Vec2<S>(z.real(), z.imag());
  }
  const std::array<bool, 4> use{true, true, false, true};
  const Similarity<S> sim = fit_similarity(ref, cur, use);
  ASSERT_TRUE(sim.valid);
  EXPECT_NEAR(std::abs(sim.a - a), 0, 1e-4);
  EXPECT_NEAR(std::abs(sim.b - b), 0, 1e-3);
  EXPECT_NEAR(sim.rms_residual, 0, 1e-3);
  EXPECT_TRUE(near(sim.apply(ref[2]), cur[2], 1e-4));
  EXPECT_FALSE((fit_similarity(ref, cur, std::array<bool, 4>{true, false, false, false}).valid));
}

/// A rendered 640×480 sequence of the wall target, with its truth.
struct Sequence {
  std::vector<vision::GrayImage> frames;
  std::vector<std::array<sim::DotTruth<double>, 4>> truth;
};

struct Shot {
  double x, y, theta, roll = 0;
  std::array<bool, 4> hidden{};
  bool distractor_near_dot1 = false;
  int barred = -1;  ///< this dot has 30 % of its area hidden by a bar at the wall's level
};

constexpr double kWall = 210, kDot = 40;  ///< the rendered gray levels

Sequence render(const std::vector<Shot>& shots, double noise = 2.0) {
  sim::DotRenderOptions<double> o;
  o.background = kWall;
  o.dot = kDot;
  o.noise_sigma = noise;
  sim::DotRenderer<double> renderer(o, 11);
  const auto target = wall_target();
  Sequence seq;
  for (const Shot& s : shots) {
    std::array<sim::Disc<double>, 4> discs = target;
    std::array<sim::DotTruth<double>, 4> truth{};
    const sim::CameraPose<double> pose = robot_camera(s.x, s.y, s.theta, s.roll);
    // Truth first, of every disc; then the frame without the hidden ones.
    vision::GrayImage img(640, 480);
    EXPECT_EQ(renderer.render(img.mutable_view(), vga_intrinsics(), pose, Eigen::Vector3d::UnitX(),
                              discs, truth),
              sim::RenderStatus::ok);
    for (std::size_t i = 0; i < 4; ++i)
      if (s.hidden[i]) discs[i].radius = 0;
    std::vector<sim::ImageBlob<double>> distractors;
    if (s.distractor_near_dot1) {
      const double r = truth[1].semi_major;
      distractors.push_back({truth[1].image_centroid + Eigen::Vector2d(0, 3.2 * r), 0.8 * r, 40});
    }
    std::vector<sim::ImageBar<double>> bars;
    if (s.barred >= 0) {  // the bar's edge, 0.33 radii out from the centre, hides 30 % of a disc
      const sim::DotTruth<double>& t = truth[std::size_t(s.barred)];
      Eigen::Vector2d middle = Eigen::Vector2d::Zero();
      for (const sim::DotTruth<double>& d : truth) middle += 0.25 * d.image_centroid;
      const Eigen::Vector2d out = (t.image_centroid - middle).normalized();  // away from the others
      const double r = t.semi_major, half_width = 1.5 * r;
      bars.push_back({t.image_centroid + (0.33 * r + half_width) * out,
                      Eigen::Vector2d(-out.y(), out.x()), half_width, kWall});
    }
    std::array<sim::DotTruth<double>, 4> unused{};
    EXPECT_EQ(renderer.render(img.mutable_view(), vga_intrinsics(), pose, Eigen::Vector3d::UnitX(),
                              discs, unused, distractors, bars),
              sim::RenderStatus::ok);
    seq.frames.push_back(std::move(img));
    seq.truth.push_back(truth);
  }
  return seq;
}

/// The image of the target from the desired pose (0.5 m in front of the wall, centred).
template <class S> std::array<Vec2<S>, 4> desired_pixels() {
  const auto target = wall_target();
  std::array<sim::DotTruth<double>, 4> truth{};
  vision::GrayImage img(640, 480);
  EXPECT_EQ(sim::DotRenderer<double>().render(img.mutable_view(), vga_intrinsics(),
                                              robot_camera(1.5, 0, 0), Eigen::Vector3d::UnitX(),
                                              target, truth),
            sim::RenderStatus::ok);
  std::array<Vec2<S>, 4> d{};
  for (std::size_t i = 0; i < 4; ++i) d[i] = truth[i].projected_centre.cast<S>();
  return d;
}

/// Runs the tracker on the sequence and checks each frame: a tracked dot is its own dot (within
/// `tol` of its truth), a hidden or cut dot is lost. Returns the statuses per frame.
template <class S>
std::vector<std::array<DotStatus, 4>> run(DotTracker<S, 4>& tracker, const Sequence& seq,
                                          const std::vector<Shot>& shots, double tol = 0.3) {
  std::vector<std::array<DotStatus, 4>> statuses;
  EXPECT_EQ(tracker.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
  for (std::size_t f = 0; f < seq.frames.size(); ++f) {
    const TrackingStatus whole = tracker.track(seq.frames[f].view());
    std::array<DotStatus, 4> st{};
    int tracked = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      st[i] = tracker.dot(int(i)).status;
      tracked += st[i] == DotStatus::tracked;
      if (st[i] == DotStatus::tracked) {
        EXPECT_FALSE(shots[f].hidden[i])
            << "frame " << f << " dot " << i << " is hidden but reported tracked";
        EXPECT_TRUE(seq.truth[f][i].inside_image) << "frame " << f << " dot " << i;
        const double e =
            (tracker.dot(int(i)).centre.template cast<double>() - seq.truth[f][i].image_centroid)
                .norm();
        EXPECT_LT(e, tol) << "frame " << f << " dot " << i;
      }
    }
    EXPECT_EQ(whole, tracked == 4   ? TrackingStatus::all_tracked
                     : tracked == 0 ? TrackingStatus::all_lost
                                    : TrackingStatus::some_lost)
        << "frame " << f;
    statuses.push_back(st);
  }
  return statuses;
}

std::vector<Shot> approach(int frames) {
  std::vector<Shot> shots;
  for (int k = 0; k < frames; ++k) {
    const double s = frames > 1 ? double(k) / (frames - 1) : 0.0;  // one frame: the start
    shots.push_back({1.3 * s, 0.25 * (1 - s), -0.12 * (1 - s)});
  }
  return shots;
}

template <class S> class Tracking : public ::testing::Test {};
TYPED_TEST_SUITE(Tracking, Scalars);

TYPED_TEST(Tracking, IdentityKeptThroughTheWholeApproach) {
  using S = TypeParam;
  const std::vector<Shot> shots = approach(40);
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  const auto statuses = run(tracker, seq, shots);
  for (const auto& st : statuses)
    for (DotStatus d : st) EXPECT_EQ(d, DotStatus::tracked);
  EXPECT_EQ(tracker.status(), TrackingStatus::all_tracked);
  // Dots grow from radius ~8 px to ~21 px over the approach: sizes really changed.
  EXPECT_GT(seq.truth.back()[0].semi_major, 2.5 * seq.truth.front()[0].semi_major);
}

TYPED_TEST(Tracking, IdentityKeptThroughFastRotation) {
  using S = TypeParam;
  // Yaw swinging ±0.25 rad (up to 27 px/frame of image motion) while the camera rolls by up to
  // 6°/frame: each dot's neighbour is > 80 px away, identity must still hold.
  std::vector<Shot> shots;
  for (int k = 0; k < 60; ++k)
    shots.push_back({0.6, 0.05, 0.25 * std::sin(k * 0.18), 0.9 * std::sin(k * 0.12)});
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  const auto statuses = run(tracker, seq, shots);
  int tracked = 0;
  for (const auto& st : statuses)
    for (DotStatus d : st) tracked += d == DotStatus::tracked;
  EXPECT_EQ(tracked, 60 * 4);
}

// The tight first look finds the same blob as the full window, so it changes no centre; it is
// taken only where the last prediction held, and a dot taken back by re-detection has no error yet.
TYPED_TEST(Tracking, TheFirstLookChangesNoCentreAndFollowsOnlyAPredictionThatHeld) {
  using S = TypeParam;
  std::vector<Shot> shots = approach(40);
  for (int k = 12; k < 22; ++k) shots[std::size_t(k)].hidden[2] = true;
  const Sequence seq = render(shots);
  TrackerConfig<S> without;
  without.tight_window_margin = S(0);
  DotTracker<S, 4> tight({}, {.max_width = 640}), full(without, {.max_width = 640});
  ASSERT_EQ(tight.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
  ASSERT_EQ(full.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(tight.dot(i).status, DotStatus::tracked) << i;  // as status() says
  for (std::size_t f = 0; f < seq.frames.size(); ++f) {
    EXPECT_EQ(tight.track(seq.frames[f].view()), full.track(seq.frames[f].view())) << f;
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(tight.dot(i).status, full.dot(i).status) << f << " " << i;
      EXPECT_EQ(tight.dot(i).centre, full.dot(i).centre) << f << " " << i;
      const S e = tight.dot(i).prediction_error;
      if (tight.dot(i).status == DotStatus::lost || (i == 2 && f == 22)) {
        EXPECT_EQ(e, S(-1)) << f << " " << i;  // lost, or taken back where the others put it
      } else {
        EXPECT_GE(e, S(0)) << f << " " << i;
        EXPECT_LT(e, S(3)) << f << " " << i;  // smooth motion: the prediction held
      }
    }
  }
  EXPECT_EQ(tight.dot(2).status, DotStatus::tracked);
}

TYPED_TEST(Tracking, AHiddenDotIsLostThenRecovered) {
  using S = TypeParam;
  std::vector<Shot> shots = approach(40);
  for (int k = 12; k < 22; ++k) shots[std::size_t(k)].hidden[2] = true;
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  const auto statuses = run(tracker, seq, shots);
  for (int k = 12; k < 22; ++k) EXPECT_EQ(statuses[std::size_t(k)][2], DotStatus::lost) << k;
  for (int k = 22; k < 40; ++k)
    for (DotStatus d : statuses[std::size_t(k)]) EXPECT_EQ(d, DotStatus::tracked) << k;
}

// A bar hides 30 % of dot 2 for ten frames (its centre would be off by 0.26 radii, 2-3 px): it
// is flagged and lost, never tracked off its truth (run() checks 0.3 px), then taken back whole.
TYPED_TEST(Tracking, APartlyHiddenDotIsFlaggedAndLostThenRecovered) {
  using S = TypeParam;
  std::vector<Shot> shots = approach(40);
  for (int k = 12; k < 22; ++k) shots[std::size_t(k)].barred = 2;
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  EXPECT_EQ(tracker.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
  for (std::size_t f = 0; f < seq.frames.size(); ++f) {
    const TrackingStatus status = tracker.track(seq.frames[f].view());
    const bool barred = shots[f].barred == 2;
    EXPECT_EQ(status, barred ? TrackingStatus::some_lost : TrackingStatus::all_tracked) << f;
    for (int i = 0; i < 4; ++i) {
      const TrackedDot<S>& d = tracker.dot(i);
      if (i == 2 && barred) {
        EXPECT_EQ(d.status, DotStatus::lost) << f;
        // Both tests see it: its skewness (semi-minor ~10 px) and its area.
        EXPECT_EQ(d.damage, DotDamage::asymmetric | DotDamage::shrunk) << f;
        EXPECT_GT(d.skewness, S(0.05)) << f;
        continue;
      }
      EXPECT_EQ(d.status, DotStatus::tracked) << f << " dot " << i;
      EXPECT_EQ(d.damage, 0) << f << " dot " << i;
      const double e =
          (d.centre.template cast<double>() - seq.truth[f][std::size_t(i)].image_centroid).norm();
      EXPECT_LT(e, 0.3) << f << " dot " << i;
    }
  }
}

// Far from the wall (radius ~4 px) skewness is not judged: the area against the companions'
// catches the hidden part. With reject_damaged off the dot stays tracked, flagged.
TYPED_TEST(Tracking, ASmallPartlyHiddenDotIsFlaggedByItsArea) {
  using S = TypeParam;
  std::vector<Shot> shots;
  for (int k = 0; k < 20; ++k) {
    shots.push_back({-1.8 + 0.01 * k, 0.05, 0.02});
    if (k >= 8 && k < 14) shots.back().barred = 1;
  }
  const Sequence seq = render(shots);
  EXPECT_LT(seq.truth[0][1].semi_major, 4.5);
  for (const bool reject : {true, false}) {
    TrackerConfig<S> config;
    config.reject_damaged = reject;
    DotTracker<S, 4> tracker(config, {.max_width = 640});
    EXPECT_EQ(tracker.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
    for (std::size_t f = 0; f < seq.frames.size(); ++f) {
      (void)tracker.track(seq.frames[f].view());
      const TrackedDot<S>& d = tracker.dot(1);
      const bool barred = shots[f].barred == 1;
      EXPECT_EQ(d.damage, barred ? DotDamage::shrunk : 0) << f << (reject ? " reject" : "");
      EXPECT_EQ(d.status, barred && reject ? DotStatus::lost : DotStatus::tracked) << f;
      for (int i : {0, 2, 3}) EXPECT_EQ(tracker.dot(i).damage, 0) << f << " dot " << i;
    }
  }
}

// Far away (area ~25 px) a whole dot's pixel count moves by a tenth on a sub-pixel step, and
// not with its companions': its area, measured from the coverage weights, is not called shrunk.
// That coverage is the ellipse's area (π·a·b) to 3 %.
TYPED_TEST(Tracking, ASmallWholeDotMovingBySubPixelStepsIsNeverCalledShrunk) {
  using S = TypeParam;
  for (const double x0 : {-4.0, -3.8, -3.4}) {
    std::vector<Shot> shots;
    for (int k = 0; k < 40; ++k)
      shots.push_back({x0 + 0.002 * k, 0.1 - 0.0015 * k, 0.03 * std::sin(0.2 * k)});
    const Sequence seq = render(shots);
    EXPECT_LT(seq.truth[0][0].semi_major, 3.1) << x0;
    DotTracker<S, 4> tracker({}, {.max_width = 640});
    ASSERT_EQ(tracker.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
    for (std::size_t f = 0; f < seq.frames.size(); ++f) {
      (void)tracker.track(seq.frames[f].view());
      for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(tracker.dot(i).damage, 0) << x0 << " frame " << f << " dot " << i;
        EXPECT_EQ(tracker.dot(i).status, DotStatus::tracked)
            << x0 << " frame " << f << " dot " << i;
        const sim::DotTruth<double>& t = seq.truth[f][std::size_t(i)];
        EXPECT_NEAR(double(tracker.dot(i).coverage) / (M_PI * t.semi_major * t.semi_minor), 1, 0.03)
            << x0 << " frame " << f << " dot " << i;
      }
    }
  }
}

// Dot 3 out of sight for the first 10 frames: tracking starts from the other three (partial),
// dot 3 is lost until it shows, then tracked on its own truth.
TYPED_TEST(Tracking, StartsFromThreeDotsAndTakesTheFourthWhenItShows) {
  using S = TypeParam;
  std::vector<Shot> shots = approach(24);
  for (int k = 0; k < 10; ++k) shots[std::size_t(k)].hidden[3] = true;
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  ASSERT_EQ(tracker.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::partial);
  EXPECT_EQ(tracker.status(), TrackingStatus::some_lost);
  EXPECT_EQ(tracker.dot(3).status, DotStatus::lost);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(tracker.dot(i).status, DotStatus::tracked) << i;
    EXPECT_LT((tracker.dot(i).centre.template cast<double>() -
               seq.truth[0][std::size_t(i)].image_centroid)
                  .norm(),
              0.3)
        << i;
  }
  // Where the other three put it (a similarity of the desired view): within a radius.
  EXPECT_LT((tracker.dot(3).centre.template cast<double>() - seq.truth[0][3].image_centroid).norm(),
            seq.truth[0][3].semi_major);
  for (std::size_t f = 1; f < seq.frames.size(); ++f) {
    const TrackingStatus status = tracker.track(seq.frames[f].view());
    const bool hidden = shots[f].hidden[3];
    EXPECT_EQ(status, hidden ? TrackingStatus::some_lost : TrackingStatus::all_tracked) << f;
    for (std::size_t i = 0; i < 4; ++i) {
      const TrackedDot<S>& d = tracker.dot(int(i));
      if (i == 3 && hidden) {
        EXPECT_EQ(d.status, DotStatus::lost) << f;
        continue;
      }
      ASSERT_EQ(d.status, DotStatus::tracked) << f << " dot " << i;
      EXPECT_LT((d.centre.template cast<double>() - seq.truth[f][i].image_centroid).norm(), 0.3)
          << f << " dot " << i;
    }
  }
}

// The loop's feature extractor gives no features while a dot is missing, then all four from the
// frame it shows.
TYPED_TEST(Tracking, TheLoopsFeaturesWaitForTheFourthDot) {
  using S = TypeParam;
  std::vector<Shot> shots = approach(16);
  for (int k = 0; k < 6; ++k) shots[std::size_t(k)].hidden[0] = true;
  const Sequence seq = render(shots);
  Features<S, 4> desired;
  const std::array<Vec2<S>, 4> d = desired_pixels<S>();
  for (int i = 0; i < 4; ++i) desired.template segment<2>(2 * i) = d[std::size_t(i)];
  const Intrinsics<S> K = vga_intrinsics().cast<S>();
  loop::TrackedFeatures<S, 4> features(K, desired);
  for (std::size_t f = 0; f < seq.frames.size(); ++f) {
    Features<S, 4> s;
    const bool got = features({seq.frames[f].view()}, s);
    EXPECT_EQ(got, !shots[f].hidden[0]) << f;
    if (f == 0) {
      EXPECT_EQ(features.last_acquisition(), InitStatus::partial);
    }
    for (std::size_t i = 0; i < 4 && got; ++i) {
      const Vec2<S> pixel = K.pixel(s.template segment<2>(2 * Eigen::Index(i)));
      EXPECT_LT((pixel.template cast<double>() - seq.truth[f][i].image_centroid).norm(), 0.3)
          << f << " dot " << i;
    }
  }
  // While the dot is missing the whole frame is searched again every reacquire_after + 1
  // frames (frames 0 and 4): a dot that shows where the others do not put it is found so.
  EXPECT_EQ(features.acquisitions(), 2);
}

// Two dots and a distractor are not a partial view: three blobs that fit no three of the
// desired dots start nothing.
TYPED_TEST(Tracking, APartialStartNeedsThreeDotsThatFit) {
  using S = TypeParam;
  std::vector<Shot> shots = approach(1);
  shots[0].hidden = {false, true, false, true};
  shots[0].distractor_near_dot1 = true;
  const Sequence two = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  EXPECT_EQ(tracker.initialise(two.frames[0].view(), desired_pixels<S>()),
            InitStatus::no_consistent_set);
  EXPECT_FALSE(tracker.initialised());
  shots[0].distractor_near_dot1 = false;
  EXPECT_EQ(tracker.initialise(render(shots).frames[0].view(), desired_pixels<S>()),
            InitStatus::too_few_dots);
}

TYPED_TEST(Tracking, ADistractorNearADotIsNotTakenForIt) {
  using S = TypeParam;
  std::vector<Shot> shots = approach(40);
  for (Shot& s : shots) s.distractor_near_dot1 = true;
  for (int k = 15; k < 25; ++k)
    shots[std::size_t(k)].hidden[1] = true;  // the dot goes, its neighbour stays
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  const auto statuses = run(tracker, seq, shots);
  for (int k = 0; k < 15; ++k) EXPECT_EQ(statuses[std::size_t(k)][1], DotStatus::tracked) << k;
  for (int k = 15; k < 25; ++k) EXPECT_EQ(statuses[std::size_t(k)][1], DotStatus::lost) << k;
  for (int k = 25; k < 40; ++k) EXPECT_EQ(statuses[std::size_t(k)][1], DotStatus::tracked) << k;
}

TYPED_TEST(Tracking, ADotLeavingTheImageIsLost) {
  using S = TypeParam;
  // Turning left at 1 m from the wall: the right-hand dots (1, 2) slide out of the right edge.
  std::vector<Shot> shots;
  for (int k = 0; k < 40; ++k) shots.push_back({1.0, 0.0, 0.012 * k});
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  const auto statuses = run(tracker, seq, shots);
  ASSERT_FALSE(seq.truth.back()[1].inside_image);
  EXPECT_EQ(statuses.back()[1], DotStatus::lost);
  EXPECT_EQ(statuses.back()[2], DotStatus::lost);
  EXPECT_EQ(statuses.back()[0], DotStatus::tracked);
  EXPECT_EQ(statuses.back()[3], DotStatus::tracked);
  EXPECT_EQ(tracker.status(), TrackingStatus::some_lost);
}

TYPED_TEST(Tracking, DegenerateFramesGiveAClearStatus) {
  using S = TypeParam;
  const std::vector<Shot> shots = approach(3);
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  EXPECT_EQ(tracker.track(seq.frames[0].view()), TrackingStatus::not_initialised);
  const vision::GrayImage black(640, 480, 0), white(640, 480, 255), tiny(6, 5, 128);
  EXPECT_EQ(tracker.initialise(black.view(), desired_pixels<S>()), InitStatus::too_few_dots);
  EXPECT_EQ(tracker.full_frame_counts().components, 0);  // nothing differs from the background
  EXPECT_NE(describe(tracker.full_frame_counts(), tracker.config().detector).find("contrast"),
            std::string::npos);
  ASSERT_EQ(tracker.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
  EXPECT_EQ(tracker.track(black.view()), TrackingStatus::all_lost);
  EXPECT_EQ(tracker.track(white.view()), TrackingStatus::all_lost);
  EXPECT_EQ(tracker.track(tiny.view()), TrackingStatus::all_lost);  // smaller than any window
  EXPECT_EQ(tracker.track(GrayImageView(nullptr, 640, 480, 640)), TrackingStatus::invalid_image);
  EXPECT_EQ(tracker.track(GrayImageView(white.data(), 640, 480, 320)),
            TrackingStatus::invalid_image);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(tracker.dot(i).status, DotStatus::lost);
  // Everything lost: the next good frame is re-detected in full and matched to the last set.
  EXPECT_EQ(tracker.track(seq.frames[1].view()), TrackingStatus::all_tracked);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_LT((tracker.dot(int(i)).centre.template cast<double>() - seq.truth[1][i].image_centroid)
                  .norm(),
              0.3);
  DotTracker<S, 4> narrow({}, {.max_width = 320});
  EXPECT_EQ(narrow.initialise(seq.frames[0].view(), desired_pixels<S>()),
            InitStatus::frame_too_wide);
  // A frame with two dots cannot start the tracker, and the counts say what was found.
  std::vector<Shot> two = approach(1);
  two[0].hidden[2] = two[0].hidden[3] = true;
  EXPECT_EQ(tracker.initialise(render(two).frames[0].view(), desired_pixels<S>()),
            InitStatus::too_few_dots);
  EXPECT_EQ(tracker.full_frame_counts().accepted, 2);
  EXPECT_NE(describe(tracker.full_frame_counts(), tracker.config().detector).find("2 accepted"),
            std::string::npos);
}

TYPED_TEST(Tracking, EachDotCarriesItsContrastAndShapeFit) {
  using S = TypeParam;
  const Sequence seq = render(approach(3));
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  for (std::size_t f = 0; f < 3; ++f) {
    if (f == 0) {
      ASSERT_EQ(tracker.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
    } else {
      ASSERT_EQ(tracker.track(seq.frames[f].view()), TrackingStatus::all_tracked);
    }
    for (const TrackedDot<S>& d : tracker.dots()) {
      EXPECT_NEAR(double(d.contrast), kWall - kDot, 10) << "frame " << f;
      EXPECT_GT(d.ellipse_fit, S(0.9)) << "frame " << f;
      EXPECT_LE(d.ellipse_fit, S(1.1)) << "frame " << f;
    }
  }
}

TYPED_TEST(Tracking, StrideLargerThanWidthTracksTheSame) {
  using S = TypeParam;
  const std::vector<Shot> shots = approach(5);
  const Sequence seq = render(shots);
  DotTracker<S, 4> a({}, {.max_width = 640}), b({}, {.max_width = 640});
  ASSERT_EQ(a.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
  std::vector<std::uint8_t> padded(700 * 480, 0);  // dark padding: it would be a blob if read
  for (const vision::GrayImage& f : seq.frames) {
    for (int y = 0; y < 480; ++y)
      std::copy(f.data() + y * 640, f.data() + (y + 1) * 640, padded.data() + y * 700);
    const GrayImageView v(padded.data(), 640, 480, 700);
    if (!b.initialised()) {
      ASSERT_EQ(b.initialise(v, desired_pixels<S>()), InitStatus::ok);
    }
    EXPECT_EQ(a.track(f.view()), b.track(v));
    for (int i = 0; i < 4; ++i) EXPECT_EQ(a.dot(i).centre, b.dot(i).centre);
  }
}

TYPED_TEST(Tracking, ATrackingStepAllocatesNothing) {
  using S = TypeParam;
  std::vector<Shot> shots = approach(30);
  for (int k = 10; k < 15; ++k)
    shots[std::size_t(k)].hidden[0] = true;      // the re-detection path too
  shots[20].hidden = {true, true, true, false};  // and the full-frame one
  const Sequence seq = render(shots);
  DotTracker<S, 4> tracker({}, {.max_width = 640});
  ASSERT_EQ(tracker.initialise(seq.frames[0].view(), desired_pixels<S>()), InitStatus::ok);
  AllocationCounter counter;
  int all = 0;
  for (const vision::GrayImage& f : seq.frames)
    all += tracker.track(f.view()) == TrackingStatus::all_tracked;
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(all, 30 - 5 - 1);
}

}  // namespace
}  // namespace ibvs::test
