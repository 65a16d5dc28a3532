// ibvs's planar pose fit next to ViSP 3.5's vpPose::computePose on the same four points, timed
// and scored in the same binary.
//
// The views are the 64 of park_views.hpp (the paper's target, a 0.2 m square of four dots on the
// wall x = 1.1 m, seen from a drive ending at the goal), double only (ViSP is double only).
// vpPose gets the layout's points as the object frame and the same pixels, normalized with the
// same intrinsics; it returns cMo (six degrees of freedom), which is turned into the robot's
// planar pose with the known mount (robot_pose_from_cMo). ibvs fits three.
//
// Speed, PlanarPose/<who>[/noise_0.5]: ibvs_estimate (from the closed-form seed, no prior),
// ibvs_seeded (seeded 1 cm / 0.6° from the answer, the per-frame case), ibvs_park_step (one
// Parking::step: seeded fit, filter, law), visp_computePose/<variant> (normalization, the
// vpPoint updates and computePose), on the exact views or on 20 noisy draws of each at 0.5 px.
// Before timing, every vpPose benchmark checks the conversion (Lagrange + VVS on the exact views
// must give the true pose to 1e-6 m and rad, counters conversion_*), and each fit is run over the
// exact views (counters exact_*: ibvs must be within 1e-6, vpPose within 1e-3, see visp_bench).
//
// Accuracy, PoseAccuracy/noise_<σ>/<variant>: every view with 20 draws of Gaussian pixel noise of
// σ px on each coordinate (std::mt19937, fixed seed: the same noisy pixels for every benchmark),
// ibvs's estimate from the pixels alone and vpPose's on the same pixels; the median and 95th
// percentile of the position error ‖(x, y) − truth‖ [mm] and heading error [deg], and the
// failures. The timed loop is the whole sweep, run once per repetition; its time means nothing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "park_step_bench.hpp"
#include "park_views.hpp"
#include "visp_pose.hpp"

namespace ibvs::bench {
namespace {

constexpr int kPoints = 4;
using Pixels = Features<double, kPoints>;
using Estimator = pose::PlanarPoseEstimator<double, kPoints>;

Estimator estimator() {
  const ParkViews<double>& v = park_views<double>();
  return Estimator(v.config.layout, v.config.mount, v.config.camera, v.config.pose);
}

/// How vpPose is run: a method, and ViSP's VVS stopping threshold (0: ViSP's default, 1e-8).
struct VispVariant {
  visp::PoseMethod method;
  double vvs_epsilon = 0;
  std::string name() const {
    std::string n = visp::to_string(method);
    if (vvs_epsilon > 0) {
      char eps[32];
      std::snprintf(eps, sizeof eps, "/eps_%g", vvs_epsilon);
      n += eps;
    }
    return n;
  }
};

/// vpPose on the layout's points, in the layout's frame (ViSP's object frame = ibvs's world).
std::unique_ptr<visp::PoseSolver> visp_solver(const VispVariant& variant) {
  const Eigen::Matrix<double, 3, kPoints>& P =
      park_views<double>().config.layout.points;  // (X, Y, Z) columns
  return std::make_unique<visp::PoseSolver>(variant.method, kPoints, P.data(), variant.vvs_epsilon);
}

/// The robot's planar pose from vpPose's cMo (row-major, p_c = R·P + t for a world point P).
/// The mount gives p_d = R_c^d·p_c + t_c^d, so T_rw = T_dc·T_cw maps world to robot, and its
/// inverse T_wr = [R(θ) | (x, y, 0)] (world_to_robot: p_d = R(θ)ᵀ(P − (x, y, 0))). With noise
/// vpPose's pose tilts and leaves the floor; only x, y and the yaw of T_wr are kept.
Pose2<double> robot_pose_from_cMo(const double* cMo, const CameraMount<double>& mount) {
  const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> T_cw(cMo);
  const Mat3<double> R_rw = mount.rotation * T_cw.topLeftCorner<3, 3>();
  const Vec3<double> t_rw = mount.rotation * T_cw.topRightCorner<3, 1>() + mount.translation;
  const Mat3<double> R_wr = R_rw.transpose();
  const Vec3<double> t_wr = -R_wr * t_rw;
  return {t_wr.x(), t_wr.y(), std::atan2(R_wr(1, 0), R_wr(0, 0))};
}

/// What vpPose's timed loop does per frame: pixels to normalized coordinates, computePose.
bool visp_pose(visp::PoseSolver& solver, const Pixels& pixels, Pose2<double>& out) {
  const Pixels xy = park_views<double>().config.camera.normalized_features(pixels);
  double cMo[16];
  if (!solver.solve(xy.data(), cMo)) return false;
  out = robot_pose_from_cMo(cMo, park_views<double>().config.mount);
  return true;
}

constexpr int kDraws = 20;

/// Unit Gaussian noise for every (view, draw), drawn once from a fixed seed.
const std::vector<Pixels>& unit_noise() {
  static const std::vector<Pixels> noise = [] {
    std::mt19937 rng(20240611u);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<Pixels> out(park_views<double>().pixels.size() * kDraws);
    for (Pixels& p : out)
      for (int i = 0; i < 2 * kPoints; ++i) p(i) = n(rng);
    return out;
  }();
  return noise;
}

/// What a benchmark cycles through: the 64 exact views (σ = 0), or each with kDraws draws of
/// σ px of noise on every coordinate, and the true poses.
struct Frames {
  std::vector<Pixels> pixels;
  std::vector<Pose2<double>> truth;
};

Frames make_frames(double sigma) {
  const ParkViews<double>& v = park_views<double>();
  Frames f;
  const int draws = sigma > 0 ? kDraws : 1;
  for (std::size_t k = 0; k < v.pixels.size(); ++k) {
    for (int d = 0; d < draws; ++d) {
      f.pixels.push_back(v.pixels[k] + sigma * unit_noise()[k * kDraws + d]);
      f.truth.push_back(v.poses[k]);
    }
  }
  return f;
}

double position_error(const Pose2<double>& e, const Pose2<double>& truth) {
  return std::hypot(e.x - truth.x, e.y - truth.y);
}
double heading_error(const Pose2<double>& e, const Pose2<double>& truth) {
  return std::abs(wrap_angle(e.theta - truth.theta));
}

/// Runs `fit` (view k → pose, false if it failed) on every exact view; fails the benchmark unless
/// every pose is within `tolerance` m and rad of the truth. Counters <prefix>_pos_err_m and
/// <prefix>_head_err_rad: the largest errors.
template <class Fit> bool check_exact(benchmark::State& state, Fit fit, double tolerance = 1e-6,
                                      const std::string& prefix = "exact") {
  const ParkViews<double>& v = park_views<double>();
  double pos = 0, head = 0;
  int failed = 0;
  for (std::size_t k = 0; k < v.poses.size(); ++k) {
    Pose2<double> e;
    if (!fit(k, e)) {
      ++failed;
      continue;
    }
    pos = std::max(pos, position_error(e, v.poses[k]));
    head = std::max(head, heading_error(e, v.poses[k]));
  }
  state.counters[prefix + "_pos_err_m"] = pos;
  state.counters[prefix + "_head_err_rad"] = head;
  if (failed) {
    state.SkipWithError(("a fit failed on the exact views (" + prefix + ")").c_str());
    return false;
  }
  if (!(pos <= tolerance && head <= tolerance)) {
    state.SkipWithError(
        ("the pose on exact pixels is off by more than the tolerance (" + prefix + ")").c_str());
    return false;
  }
  return true;
}

/// The test of robot_pose_from_cMo: Lagrange + VVS at ViSP's defaults is exact on exact pixels
/// (the linear planar solution already is), so its converted pose must be the truth to 1e-6.
bool check_conversion(benchmark::State& state) {
  const ParkViews<double>& v = park_views<double>();
  const auto solver = visp_solver({visp::PoseMethod::lagrange_vvs});
  return check_exact(
      state, [&](std::size_t k, Pose2<double>& e) { return visp_pose(*solver, v.pixels[k], e); },
      1e-6, "conversion");
}

bool ibvs_fit(const Estimator& est, const Pixels& pixels, Pose2<double>& out) {
  const auto e = est.estimate(pixels);
  out = e.pose;
  return e.ok();
}

enum class IbvsFit { estimate, seeded };

void ibvs_bench(benchmark::State& state, IbvsFit fit, double sigma) {
  const ParkViews<double>& v = park_views<double>();
  const Estimator est = estimator();
  const bool seeded = fit == IbvsFit::seeded;
  const auto run = [&](const Pixels& pixels, const Pose2<double>& truth) {
    return seeded ? est.estimate(pixels, seed_near(truth)) : est.estimate(pixels);
  };
  const bool ok = check_exact(state, [&](std::size_t k, Pose2<double>& e) {
    const auto r = run(v.pixels[k], v.poses[k]);
    e = r.pose;
    return r.ok();
  });
  if (!ok) return;
  const Frames f = make_frames(sigma);
  std::size_t k = 0;
  long failed = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const auto e = run(f.pixels[k], f.truth[k]);
    failed += !e.ok();
    benchmark::DoNotOptimize(e);
    k = (k + 1) % f.pixels.size();
  }
  allocations.report();
  if (failed) state.SkipWithError("a fit failed");
}

/// ViSP's VVS stops when the sum of squared normalized errors changes by under vvs_epsilon, so
/// a method whose linear start is off (Dementhon on a planar target) stops short of the exact
/// pose: its own exact check only catches gross failures (a wrong branch), at 1 mm / 1 mrad.
void visp_bench(benchmark::State& state, VispVariant variant, double sigma) {
  const ParkViews<double>& v = park_views<double>();
  if (!check_conversion(state)) return;
  const auto solver = visp_solver(variant);
  if (!check_exact(
          state,
          [&](std::size_t k, Pose2<double>& e) { return visp_pose(*solver, v.pixels[k], e); },
          1e-3))
    return;
  const Frames f = make_frames(sigma);
  const Intrinsics<double>& camera = v.config.camera;
  std::size_t k = 0;
  long failed = 0;
  double cMo[16];
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const Pixels xy = camera.normalized_features(f.pixels[k]);
    failed += !solver->solve(xy.data(), cMo);
    benchmark::DoNotOptimize(cMo);
    k = (k + 1) % f.pixels.size();
  }
  allocations.report();
  if (failed) state.SkipWithError("a computePose failed");
}

// --- accuracy ---------------------------------------------------------------------------------

struct Errors {
  std::vector<double> pos;   // [m]
  std::vector<double> head;  // [rad]
  long failed = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double at = q * double(v.size() - 1);  // linear between order statistics
  const std::size_t i = static_cast<std::size_t>(at);
  const double f = at - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

void report(benchmark::State& state, const std::string& who, const Errors& e) {
  const double deg = 180.0 / std::numbers::pi;
  state.counters[who + "_pos_med_mm"] = 1e3 * quantile(e.pos, 0.5);
  state.counters[who + "_pos_p95_mm"] = 1e3 * quantile(e.pos, 0.95);
  state.counters[who + "_head_med_deg"] = deg * quantile(e.head, 0.5);
  state.counters[who + "_head_p95_deg"] = deg * quantile(e.head, 0.95);
  state.counters[who + "_failed"] = double(e.failed);
}

void accuracy(benchmark::State& state, double sigma, VispVariant variant) {
  if (!check_conversion(state)) return;
  const Estimator est = estimator();
  const auto solver = visp_solver(variant);
  const Frames f = make_frames(sigma);
  Errors ours, theirs;
  const auto add = [](Errors& e, bool ok, const Pose2<double>& p, const Pose2<double>& truth) {
    if (!ok) {
      ++e.failed;
      return;
    }
    e.pos.push_back(position_error(p, truth));
    e.head.push_back(heading_error(p, truth));
  };
  for (auto _ : state) {
    ours = {};
    theirs = {};
    for (std::size_t k = 0; k < f.pixels.size(); ++k) {
      Pose2<double> p;
      add(ours, ibvs_fit(est, f.pixels[k], p), p, f.truth[k]);
      add(theirs, visp_pose(*solver, f.pixels[k], p), p, f.truth[k]);
    }
    benchmark::DoNotOptimize(theirs.pos.data());
  }
  report(state, "ibvs", ours);
  report(state, "visp", theirs);
  state.counters["fits"] = double(f.pixels.size());
}

const bool registered = [] {
  // ViSP 3.5's defaults, and Lagrange + VVS run to convergence (ViSP's stopping threshold on the
  // squared error 1e-8 → 1e-16), to tell the 6-DoF fit's accuracy from its stopping rule.
  const VispVariant variants[] = {{visp::PoseMethod::lagrange_vvs},
                                  {visp::PoseMethod::dementhon_vvs},
                                  {visp::PoseMethod::best_of_both_vvs},
                                  {visp::PoseMethod::lagrange_vvs, 1e-16}};
  for (const double sigma : {0.0, 0.5}) {
    const std::string noise = sigma > 0 ? "/noise_0.5" : "";
    benchmark::RegisterBenchmark(("PlanarPose/ibvs_estimate" + noise).c_str(), ibvs_bench,
                                 IbvsFit::estimate, sigma);
    benchmark::RegisterBenchmark(("PlanarPose/ibvs_seeded" + noise).c_str(), ibvs_bench,
                                 IbvsFit::seeded, sigma);
    for (const VispVariant& m : variants) {
      const std::string name = "PlanarPose/visp_computePose/" + m.name() + noise;
      benchmark::RegisterBenchmark(name.c_str(), visp_bench, m, sigma);
    }
  }
  benchmark::RegisterBenchmark("PlanarPose/ibvs_park_step", park_step_benchmark<double>);
  for (const char* sigma : {"0", "0.1", "0.5"}) {
    for (const VispVariant& m : variants) {
      const std::string name = std::string("PoseAccuracy/noise_") + sigma + "/" + m.name();
      benchmark::RegisterBenchmark(name.c_str(), accuracy, std::stod(sigma), m)->Iterations(1);
    }
  }
  return true;
}();

}  // namespace
}  // namespace ibvs::bench
