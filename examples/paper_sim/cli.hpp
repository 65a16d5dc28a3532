// Command-line options of ibvs_paper_sim: parsing into a SimulationConfig, with clear errors.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <ibvs/ibvs.hpp>
#include <ibvs/number_text.hpp>
#include <ibvs/sim/sim.hpp>

namespace paper_sim {

using S = double;
using Config = ibvs::sim::SimulationConfig<S, 4>;

struct Options {
  Config config = ibvs::sim::paper_scenario<S>();
  std::string out_dir = "out/paper";
  std::string study;  ///< empty: one run of the scenario
  bool plots = true;
  bool quiet = false;
  int threads = 0;  ///< 0: all cores
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline const char* usage_text() {
  return R"(ibvs_paper_sim: the paper's simulation (Siradjuddin et al., Sec V-B) with the ibvs law.

usage: ibvs_paper_sim [options]                 one run: CSV log, figures, summary
       ibvs_paper_sim --study NAME [options]    a study: CSV + figure in the output dir

Scenario (world frame: x towards the wall, y left, z up; poses are x,y,theta in m,m,rad):
  --start X,Y,TH         initial pose                      [-1,0.25,-0.2]
  --goal X,Y,TH          pose where the desired image is taken   [0,0,0]
                         (the target: four dots, 0.2 m square on the wall x = 1.1 m, 0.2 m high)
  --duration S           simulated time [s]                [20]
  --seed N               seed of the pixel noise generator [1]
Law:
  --law ibvs|park        the paper's IBVS, or parking at the goal pose (pose from the
                         dots' layout, odometry filter, path following and reverse passes) [ibvs]
  --inversion factored|joint            J+ V^-1 L+ (eq 37) or (L V J)+   [joint]
  --interaction desired|current|mean    which L the law inverts          [desired]
  --depth apparent-size|true|desired    depths given to current/mean     [apparent-size]
  --gain L               constant gain lambda [1/s]        [0.5]
  --adaptive-gain L0,LINF,SLOPE         lambda(x) as ViSP's vpAdaptiveGain
  --max-wheel-speed W    law's wheel speed limit [rad/s], inf = off   [10]
  --max-wheel-accel A    law's wheel acceleration limit [rad/s^2]     [20]
  --smooth-start MU      start-from-rest rate [1/s], 0 = off          [0]
Robot and camera (true values; the law assumes the same unless an error is given):
  --focal-error F        assumed focal = true * (1 + F)    [0]
  --principal-error DU[,DV]   assumed principal point offset [pixel] [0]
  --wheel-radius-error F      assumed r_w = true * (1 + F)   [0]
  --wheel-separation-error F  assumed L = true * (1 + F)     [0]
  --mount-error DX,DY,DZ      assumed camera position offset [m]    [0,0,0]
  --noise SIGMA          Gaussian pixel noise [pixel]      [0]
  --motor-tau S          wheel lag time constant [s]       [0.05]
  --motor-max-speed W    motor saturation [rad/s]          [20]
  --delay N              frames between image and command (0..7) [1]
  --frame-rate HZ        camera frame rate                 [30]
Output:
  --out DIR              output directory                  [out/paper]
  --no-plots             write the CSV and summary only (no gnuplot needed)
  --quiet                no summary on stdout
  --threads N            worker threads for --study map, 0 = all cores [0]
  --help                 this text

Studies (--study NAME): inversion, interaction, focal, principal, kinematics, noise, map, park,
all.
Each writes NAME.csv and NAME*.png into the output directory (see docs/results.md).
Figures need gnuplot (Debian: apt-get install -y gnuplot-nox).
)";
}

inline double parse_number(const std::string& option, const std::string& text) {
  double v = 0;
  if (!ibvs::parse_real(text, v, true))
    throw UsageError(option + ": '" + text + "' is not a number");
  return v;
}

inline std::vector<double> parse_list(const std::string& option, const std::string& text,
                                      std::size_t min_n, std::size_t max_n) {
  std::vector<double> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    out.push_back(parse_number(option, text.substr(begin, comma - begin)));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (out.size() < min_n || out.size() > max_n) {
    std::string m = option;
    m += ": expected ";
    m += std::to_string(min_n);
    if (min_n != max_n) {
      m += "-";
      m += std::to_string(max_n);
    }
    m += " comma-separated numbers, got '";
    m += text;
    m += "'";
    throw UsageError(m);
  }
  return out;
}

inline ibvs::Pose2<S> parse_pose(const std::string& option, const std::string& text) {
  const auto v = parse_list(option, text, 3, 3);
  return {v[0], v[1], v[2]};
}

/// Assumed model = truth with the given errors (relative for focal, wheel radius and separation).
struct ModelErrors {
  double focal = 0, du = 0, dv = 0, radius = 0, separation = 0;
  ibvs::Vec3<S> mount = ibvs::Vec3<S>::Zero();
};

inline void apply_errors(Config& c, const ModelErrors& e) {
  c.assumed = c.truth;
  c.assumed.intrinsics.px = c.truth.intrinsics.px * (1 + e.focal);
  c.assumed.intrinsics.py = c.truth.intrinsics.py * (1 + e.focal);
  c.assumed.intrinsics.u0 = c.truth.intrinsics.u0 + e.du;
  c.assumed.intrinsics.v0 = c.truth.intrinsics.v0 + e.dv;
  c.assumed.drive.wheel_radius = c.truth.drive.wheel_radius * (1 + e.radius);
  c.assumed.drive.wheel_separation = c.truth.drive.wheel_separation * (1 + e.separation);
  c.assumed.mount.translation = c.truth.mount.translation + e.mount;
}

inline Options parse(int argc, char** argv, bool& help) {
  Options o;
  ModelErrors errors;
  help = false;
  auto& c = o.config;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help = true;
      return o;
    }
    if (a == "--no-plots") {
      o.plots = false;
      continue;
    }
    if (a == "--quiet") {
      o.quiet = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "' (see --help)");
    if (i + 1 >= argc) throw UsageError(a + " needs a value (see --help)");
    const std::string v = argv[++i];
    auto positive = [&](double x) {
      if (!(x > 0)) throw UsageError(a + ": must be > 0, got '" + v + "'");
      return x;
    };
    auto non_negative = [&](double x) {
      if (!(x >= 0)) throw UsageError(a + ": must be >= 0, got '" + v + "'");
      return x;
    };
    auto relative_error = [&](double x) {
      if (!(x > -1))
        throw UsageError(a + ": must be > -1 (a model value must stay positive), got '" + v + "'");
      return x;
    };
    if (a == "--start")
      c.start = parse_pose(a, v);
    else if (a == "--goal")
      c.goal = parse_pose(a, v);
    else if (a == "--duration")
      c.duration = positive(parse_number(a, v));
    else if (a == "--seed") {
      const double s = parse_number(a, v);
      if (s < 0 || s > 4294967295.0 || s != std::floor(s))
        throw UsageError(a + ": expected an integer 0..2^32-1");
      c.seed = static_cast<std::uint32_t>(s);
    } else if (a == "--law") {
      if (!ibvs::parse_law_type(v, c.law_type))
        throw UsageError(a + ": expected ibvs or park, got '" + v + "'");
    } else if (a == "--inversion") {
      if (v == "joint")
        c.law.inversion = ibvs::Inversion::joint;
      else if (v == "factored")
        c.law.inversion = ibvs::Inversion::factored;
      else
        throw UsageError(a + ": expected factored or joint, got '" + v + "'");
    } else if (a == "--interaction") {
      if (v == "desired")
        c.law.interaction = ibvs::InteractionModel::desired;
      else if (v == "current")
        c.law.interaction = ibvs::InteractionModel::current;
      else if (v == "mean")
        c.law.interaction = ibvs::InteractionModel::mean;
      else
        throw UsageError(a + ": expected desired, current or mean, got '" + v + "'");
    } else if (a == "--depth") {
      if (v == "apparent-size")
        c.depth = ibvs::sim::DepthSource::apparent_size;
      else if (v == "true")
        c.depth = ibvs::sim::DepthSource::true_depth;
      else if (v == "desired")
        c.depth = ibvs::sim::DepthSource::desired;
      else
        throw UsageError(a + ": expected apparent-size, true or desired, got '" + v + "'");
    } else if (a == "--gain")
      c.law.gain = ibvs::Gain<S>::constant(positive(parse_number(a, v)));
    else if (a == "--adaptive-gain") {
      const auto g = parse_list(a, v, 3, 3);
      c.law.gain = ibvs::Gain<S>::adaptive(g[0], g[1], g[2]);
      if (!c.law.gain.valid() || !(g[0] > 0) || !(g[1] > 0))
        throw UsageError(a + ": L0 and LINF must be > 0 and SLOPE >= 0");
    } else if (a == "--max-wheel-speed")
      c.law.limits.max_speed = positive(parse_number(a, v));
    else if (a == "--max-wheel-accel")
      c.law.limits.max_acceleration = positive(parse_number(a, v));
    else if (a == "--smooth-start")
      c.law.smooth_start = non_negative(parse_number(a, v));
    else if (a == "--focal-error")
      errors.focal = relative_error(parse_number(a, v));
    else if (a == "--principal-error") {
      const auto d = parse_list(a, v, 1, 2);
      errors.du = d[0];
      errors.dv = d.size() > 1 ? d[1] : d[0];
    } else if (a == "--wheel-radius-error")
      errors.radius = relative_error(parse_number(a, v));
    else if (a == "--wheel-separation-error")
      errors.separation = relative_error(parse_number(a, v));
    else if (a == "--mount-error") {
      const auto d = parse_list(a, v, 3, 3);
      errors.mount = {d[0], d[1], d[2]};
    } else if (a == "--noise")
      c.pixel_noise = non_negative(parse_number(a, v));
    else if (a == "--motor-tau")
      c.motors.time_constant = non_negative(parse_number(a, v));
    else if (a == "--motor-max-speed")
      c.motors.max_speed = positive(parse_number(a, v));
    else if (a == "--delay") {
      const double d = parse_number(a, v);
      if (d < 0 || d > 7 || d != std::floor(d)) throw UsageError(a + ": expected an integer 0..7");
      c.delay_frames = int(d);
    } else if (a == "--frame-rate")
      c.frame_rate = positive(parse_number(a, v));
    else if (a == "--out")
      o.out_dir = v;
    else if (a == "--study")
      o.study = v;
    else if (a == "--threads")
      o.threads = int(non_negative(parse_number(a, v)));
    else
      throw UsageError("unknown option '" + a + "' (see --help)");
  }
  apply_errors(c, errors);
  return o;
}

}  // namespace paper_sim
