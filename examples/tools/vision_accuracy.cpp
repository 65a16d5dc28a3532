// Accuracy report of the dot detector on rendered frames: RMS distance between the detected
// centre and the true centroid of the dot's image, per radius and noise level. Built with ViSP
// (IBVS_HAVE_VISP), it also runs vpDot2 on the very same frames, side by side.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>

#include <chrono>

#include <ibvs/number_text.hpp>
#include <ibvs/lens_distortion.hpp>
#include <ibvs/sim/dot_scene.hpp>
#include <ibvs/sim/lens_warp.hpp>
#include <ibvs/vision/blob_detector.hpp>
#include <ibvs/vision/disc_centre.hpp>
#include <ibvs/vision/dot_tracker.hpp>

#ifdef IBVS_HAVE_VISP
#include "visp_dot2.hpp"
#endif

namespace {

/// What a run holds fixed beyond radius and noise: the command line's options.
struct Condition {
  double tilt_deg = 0;     ///< tilts are drawn uniform in [0, tilt_deg]
  double blur = 0;         ///< [pixel]
  double hidden_edge = 2;  ///< [radii] a bar hides the dot beyond this (sim::DotSceneParams)
  double clip_edge = 2;    ///< [radii] the frame ends this far right of the dot's centre
  double gradient = 0;     ///< illumination gain change per pixel
  double background = -1;  ///< gray level; < 0: drawn in 150-230
  double contrast = -1;    ///< gray levels; < 0: drawn in 80-200
  double k1 = 0;           ///< radial distortion (Brown–Conrady k1); 0: a pinhole
  double field = 150;      ///< [pixel] the dot's distance from the lens's centre, when k1 ≠ 0
};

/// The lens of the condition, and where its centre is for a scene: `field` pixels from the
/// scene's principal point in a random direction.
struct Lens {
  ibvs::Intrinsics<double> camera;
  ibvs::LensDistortion<double> distortion;
  ibvs::sim::LensWarp warp;  ///< a frame through the lens, and a point's image through it

  Lens(const Condition& c, const ibvs::Intrinsics<double>& scene, int width, int height,
       std::mt19937& rng)
      : camera(centred_off(scene, c.field, rng)),
        distortion{ibvs::DistortionModel::brown_conrady, {c.k1, 0, 0, 0, 0}},
        warp(camera, distortion, width, height) {}

  /// The image through the lens of an ideal (pinhole) frame, the background filling what the
  /// ideal frame does not cover.
  ibvs::vision::GrayImage image(const ibvs::vision::GrayImage& ideal, double background) const {
    ibvs::vision::GrayImage out(ideal.width(), ideal.height());
    warp.apply(ideal.view(), out.mutable_view(), std::uint8_t(std::lround(background)));
    return out;
  }

  /// A centre measured in the image through the lens, undistorted; NaN where it has no inverse.
  Eigen::Vector2d undistort(const Eigen::Vector2d& measured) const {
    const ibvs::Undistorted<double> u = distortion.undistort(camera.normalized(measured));
    return u.ok() ? camera.pixel(u.point) : Eigen::Vector2d::Constant(NAN);
  }

 private:
  static ibvs::Intrinsics<double> centred_off(ibvs::Intrinsics<double> k, double field,
                                              std::mt19937& rng) {
    const double phi = 2 * M_PI * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    k.u0 -= field * std::cos(phi);
    k.v0 -= field * std::sin(phi);
    return k;
  }
};

/// A random single-dot scene: tilt uniform in [0, tilt_deg], random azimuth, roll, sub-pixel
/// principal point, a look-away of up to ±3 px, background 150-230 and contrast 80-200 unless
/// the condition fixes them.
ibvs::sim::DotSceneParams random_dot_params(std::mt19937& rng, double radius_px, double noise_sigma,
                                            const Condition& c) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double f = 600;  // the scene's focal length [pixel]
  ibvs::sim::DotSceneParams p;
  p.radius_px = radius_px;
  p.tilt = c.tilt_deg * M_PI / 180 * unit(rng);
  p.azimuth = 2 * M_PI * unit(rng);
  p.roll = 2 * M_PI * unit(rng);
  p.du = unit(rng) - 0.5;
  p.dv = unit(rng) - 0.5;
  p.look_y = (unit(rng) - 0.5) * 6 / f;  // y first: the draw order the published tables used
  p.look_x = (unit(rng) - 0.5) * 6 / f;
  p.background = 150 + 80 * unit(rng);
  const double contrast = 80 + 120 * unit(rng);
  if (c.background >= 0) p.background = c.background;
  p.dot = std::max(0.0, p.background - (c.contrast >= 0 ? c.contrast : contrast));
  p.noise_sigma = noise_sigma;
  p.blur_sigma = c.blur;
  p.gradient = c.gradient;
  p.seed = static_cast<std::uint32_t>(rng());
  p.occluder_edge = c.hidden_edge;
  p.occluder_angle = 2 * M_PI * unit(rng);
  return p;
}

/// The scene's frame cut `edge_px` right of the image of the dot's centre (the whole frame when
/// that is past its end).
ibvs::vision::GrayImage clipped_frame(const ibvs::sim::DotScene& scene, double edge_px) {
  const ibvs::vision::GrayImageView all = scene.image.view();
  const int width =
      std::clamp(int(std::floor(scene.truth.projected_centre.x() + edge_px)) + 1, 1, all.width());
  ibvs::vision::GrayImage out(width, all.height());
  for (int y = 0; y < all.height(); ++y)
    for (int x = 0; x < width; ++x) out.at(x, y) = all.at(x, y);
  return out;
}

struct Rms {
  double sum = 0;
  int n = 0, failures = 0;
  void add(double e2) {
    sum += e2;
    ++n;
  }
  double value() const { return n ? std::sqrt(sum / n) : NAN; }
};

void usage() {
  std::puts(
      "usage: ibvs_vision_accuracy [--trials N] [--tilt DEG] [--seed S] [--blur SIGMA]\n"
      "                            [--hide EDGE] [--background LEVEL] [--contrast LEVELS]\n"
      "                            [--gradient G] [--clip EDGE] [--lens K1 [--field PX]]\n"
      "                            [--timing]\n"
      "--hide: a bar hides each dot beyond EDGE radii from its centre (0.33: 30 % of a disc;\n"
      "        1 or more: nothing). 'flagged' counts the dots the tracker calls asymmetric.\n"
      "--background, --contrast: fix the wall's gray level and the dot's depth below it\n"
      "        (drawn in 150-230 and 80-200 otherwise); --gradient: illumination gain change\n"
      "        per pixel along u (half of it, negated, along v).\n"
      "--clip: the frame ends EDGE radii right of each dot's centre (< 1: the dot is cut).\n"
      "--lens: the frame goes through a lens with radial distortion K1 (Brown-Conrady; -0.3 is\n"
      "        a strong webcam barrel) whose centre is PX pixels (default 150) from the dot, in\n"
      "        a random direction; both detectors' centres are undistorted before they are\n"
      "        compared, and lens_shift_rms is how far the lens moved the dot's centre.\n"
      "--timing: time full-frame detection and tracking steps on a 640x480 four-dot frame "
      "instead.\n"
      "Renders N random frames per (radius, noise) with the dot renderer (anti-aliased,\n"
      "random contrast 80-200, random sub-pixel position, tilt uniform in [0, DEG]) and prints\n"
      "the RMS error [pixel] of the detector's centre against the true image centroid,\n"
      "how far that centroid is from the image of the disc's centre (perspective), and how\n"
      "far the detector's centre moved to the disc's centre (disc_centre_image) is from it"
#ifdef IBVS_HAVE_VISP
      ",\nand of ViSP's vpDot2 on the same frames"
#endif
      ".");
}

/// Wall-clock time of full-frame detection (Otsu, local) and of a tracking step on a 640×480
/// frame of the four-dot target: numbers for this machine only.
int timing() {
  using clock = std::chrono::steady_clock;
  const double h = 0.15, X = 2.0, Zc = 0.3;
  const ibvs::sim::Disc<double> discs[4] = {{{X, h, Zc + h}, 0.025},
                                            {{X, -h, Zc + h}, 0.025},
                                            {{X, -h, Zc - h}, 0.025},
                                            {{X, h, Zc - h}, 0.025}};
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  ibvs::sim::DotRenderOptions<double> o;
  o.noise_sigma = 2;
  ibvs::sim::DotRenderer<double> renderer(o, 3);
  ibvs::vision::GrayImage img(640, 480);
  ibvs::sim::DotTruth<double> truth[4];
  if (renderer.render(img.mutable_view(), {600, 600, 319.5, 239.5},
                      {R, Eigen::Vector3d(1.0, 0.02, 0.3)}, Eigen::Vector3d::UnitX(), discs,
                      truth) != ibvs::sim::RenderStatus::ok)
    return 1;
  const int reps = 300;
  for (ibvs::vision::ThresholdMode mode :
       {ibvs::vision::ThresholdMode::otsu, ibvs::vision::ThresholdMode::local}) {
    ibvs::vision::DetectorConfig c;
    c.threshold_mode = mode;
    ibvs::vision::BlobDetector<float> det(c, {.max_width = 640, .max_height = 480});
    const auto t0 = clock::now();
    std::size_t n = 0;
    for (int k = 0; k < reps; ++k)
      if (det.detect(img.view()) == ibvs::vision::DetectionStatus::ok) n += det.blobs().size();
    const double ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count() / reps;
    std::printf("full-frame detection (%s, float): %.3f ms/frame, %zu blobs\n",
                mode == ibvs::vision::ThresholdMode::otsu ? "otsu" : "local", ms, n / reps);
  }
  ibvs::vision::DotTracker<float, 4> tracker({}, {.max_width = 640, .max_height = 480});
  std::array<ibvs::Vec2<float>, 4> desired{};
  for (int i = 0; i < 4; ++i) desired[std::size_t(i)] = truth[i].projected_centre.cast<float>();
  if (tracker.initialise(img.view(), desired) != ibvs::vision::InitStatus::ok) return 1;
  const auto t0 = clock::now();
  int ok = 0;
  for (int k = 0; k < reps; ++k)
    ok += tracker.track(img.view()) == ibvs::vision::TrackingStatus::all_tracked;
  const double ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count() / reps;
  std::printf("tracking step (4 dots, float): %.3f ms/frame, %d/%d frames all tracked\n", ms, ok,
              reps);
  return 0;
}

}  // namespace

/// The option's value as a number in [lo, hi], or a message and exit status 2.
double number(const std::string& option, const char* text, double lo, double hi) {
  double v = 0;
  if (!ibvs::parse_real(text, v) || v < lo || v > hi) {
    std::fprintf(stderr, "ibvs_vision_accuracy: %s wants a number in [%g, %g], got '%s'\n",
                 option.c_str(), lo, hi, text);
    std::exit(2);
  }
  return v;
}

long long whole(const std::string& option, const char* text, long long lo, long long hi) {
  long long v = 0;
  if (!ibvs::parse_integer(text, lo, hi, v)) {
    std::fprintf(stderr, "ibvs_vision_accuracy: %s wants an integer in [%lld, %lld], got '%s'\n",
                 option.c_str(), lo, hi, text);
    std::exit(2);
  }
  return v;
}

int main(int argc, char** argv) {
  int trials = 500;
  Condition c;
  unsigned seed = 7;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--trials" && i + 1 < argc) {
      trials = int(whole(a, argv[++i], 1, 10000000));
    } else if (a == "--tilt" && i + 1 < argc) {
      c.tilt_deg = number(a, argv[++i], 0, 89);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = unsigned(whole(a, argv[++i], 0, 4294967295LL));
    } else if (a == "--timing") {
      return timing();
    } else if (a == "--blur" && i + 1 < argc) {
      c.blur = number(a, argv[++i], 0, 100);
    } else if (a == "--hide" && i + 1 < argc) {
      c.hidden_edge = number(a, argv[++i], 0, 2);
    } else if (a == "--clip" && i + 1 < argc) {
      c.clip_edge = number(a, argv[++i], 0, 2);
    } else if (a == "--background" && i + 1 < argc) {
      c.background = number(a, argv[++i], 0, 255);
    } else if (a == "--contrast" && i + 1 < argc) {
      c.contrast = number(a, argv[++i], 1, 255);
    } else if (a == "--lens" && i + 1 < argc) {
      c.k1 = number(a, argv[++i], -1, 1);
    } else if (a == "--field" && i + 1 < argc) {
      c.field = number(a, argv[++i], 0, 400);
    } else if (a == "--gradient" && i + 1 < argc) {
      c.gradient = number(a, argv[++i], -0.01, 0.01);
    } else {
      usage();
      return 2;
    }
  }
  std::printf(
      "trials %d, tilt up to %.0f deg, blur %.2f px, hidden beyond %.2f radii, gradient "
      "%.4f/px, frame ending %.2f radii right, seed %u\n",
      trials, c.tilt_deg, c.blur, c.hidden_edge, c.gradient, c.clip_edge, seed);
  if (c.background >= 0 || c.contrast >= 0)
    std::printf("background %s, contrast %s\n",
                c.background >= 0 ? std::to_string(int(c.background)).c_str() : "150-230",
                c.contrast >= 0 ? std::to_string(int(c.contrast)).c_str() : "80-200");
  if (c.k1 != 0)
    std::printf("lens k1 %.3f, centre %.0f px from the dot; centres undistorted\n", c.k1, c.field);
  std::printf("radius  noise  ibvs_rms  ibvs_max  ibvs_fail  flagged");
#ifdef IBVS_HAVE_VISP
  std::printf("  vpDot2_rms  vpDot2_max  vpDot2_fail");
#endif
  std::printf("  centroid-vs-projected_rms  corrected-vs-projected_rms%s\n",
              c.k1 != 0 ? "  lens_shift_rms" : "");
  for (double sigma : {0.0, 5.0})
    for (double radius : {4.0, 8.0, 16.0}) {
      std::mt19937 rng(seed);
      Rms ours, bias, corrected, lens_shift;
      double ours_max = 0;
      int flagged = 0;
      const ibvs::vision::TrackerConfig<double> judge;
#ifdef IBVS_HAVE_VISP
      Rms visp;
      double visp_max = 0;
#endif
      ibvs::vision::BlobDetector<double> detector(
          {.threshold_mode = ibvs::vision::ThresholdMode::otsu}, {.max_width = 256});
      for (int t = 0; t < trials; ++t) {
        const ibvs::sim::DotSceneParams params = random_dot_params(rng, radius, sigma, c);
        const ibvs::sim::DotScene scene = ibvs::sim::render_dot_scene(params);
        const ibvs::vision::GrayImage ideal = clipped_frame(scene, c.clip_edge * radius);
        const Eigen::Vector2d truth = scene.truth.image_centroid;
        // Through a lens, the frame is warped and each measured centre undistorted.
        std::optional<Lens> lens;
        if (c.k1 != 0) lens.emplace(c, scene.camera, ideal.width(), ideal.height(), rng);
        const ibvs::vision::GrayImage image = lens ? lens->image(ideal, params.background) : ideal;
        const auto measured = [&](const Eigen::Vector2d& centre) {
          return lens ? lens->undistort(centre) : centre;
        };
        const Eigen::Vector2d seen = lens ? lens->warp.distorted_pixel(truth) : truth;
        if (lens) lens_shift.add((seen - truth).squaredNorm());
        bias.add((scene.truth.projected_centre - truth).squaredNorm());
        if (detector.detect(image.view()) == ibvs::vision::DetectionStatus::ok &&
            detector.blobs().size() == 1) {
          const double e = (measured(detector.blobs()[0].centre) - truth).norm();
          ours.add(e * e);
          ours_max = std::max(ours_max, e);
          const ibvs::vision::Blobd& b = detector.blobs()[0];
          // With the plane's normal known: the image of the disc's centre (disc_centre.hpp).
          const Eigen::Vector2d pole = ibvs::vision::disc_centre_image(
              measured(b.centre), b.ellipse_covariance, scene.camera, scene.normal_in_camera);
          corrected.add((pole - scene.truth.projected_centre).squaredNorm());
          flagged += ibvs::vision::looks_asymmetric(b, judge);
        } else {
          ++ours.failures;
        }
#ifdef IBVS_HAVE_VISP
        // Seeded where the dot is seen, rounded to a pixel, as a user clicking on it would.
        double u = 0, v = 0;
        if (ibvs::visp_bridge::visp_dot2_centre(image.data(), image.width(), image.height(),
                                                std::round(seen.x()), std::round(seen.y()), u, v)) {
          const double e = (measured({u, v}) - truth).norm();
          visp.add(e * e);
          visp_max = std::max(visp_max, e);
        } else {
          ++visp.failures;
        }
#endif
      }
      std::printf("%6.0f  %5.0f  %8.4f  %8.4f  %9d  %7d", radius, sigma, ours.value(), ours_max,
                  ours.failures, flagged);
#ifdef IBVS_HAVE_VISP
      std::printf("  %10.4f  %10.4f  %11d", visp.value(), visp_max, visp.failures);
#endif
      std::printf("  %25.4f  %26.4f", bias.value(), corrected.value());
      if (c.k1 != 0) std::printf("  %14.4f", lens_shift.value());
      std::printf("\n");
    }
  return 0;
}
