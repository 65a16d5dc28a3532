// ibvs_paper_sim: the paper's simulation (Sec V-B) run through the ibvs law and the simulator,
// with its figures (Figs 9-15) and the robustness studies of docs/results.md.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "cli.hpp"
#include "plots.hpp"
#include "studies.hpp"

namespace {

void print_summary(const paper_sim::Options& o, const paper_sim::Result& r) {
  const auto& c = o.config;
  const auto& s = r.summary;
  if (c.law_type == ibvs::sim::LawType::park)
    std::printf("ibvs_paper_sim: parking law, %.0f s at %.0f Hz, seed %u\n", c.duration,
                c.frame_rate, c.seed);
  else
    std::printf("ibvs_paper_sim: %s inversion, %s interaction, %.0f s at %.0f Hz, seed %u\n",
                ibvs::to_string(c.law.inversion), ibvs::to_string(c.law.interaction), c.duration,
                c.frame_rate, c.seed);
  std::printf("  start (%.3f, %.3f, %.3f)  goal (%.3f, %.3f, %.3f)  [m, m, rad]\n", c.start.x,
              c.start.y, c.start.theta, c.goal.x, c.goal.y, c.goal.theta);
  if (c.law_type == ibvs::sim::LawType::park) {
    const bool reached = ibvs::sim::reached_goal(s);
    std::printf("  result: %s (law: %s after %d reverse passes%s)\n",
                reached ? "PARKED (true pose < 1 cm, < 1 deg, dots >= 10 px inside)" : "NOT PARKED",
                ibvs::park::to_string(s.final_park_outcome), s.passes,
                std::isfinite(s.time_parked) ? "" : ", never parked");
    if (std::isfinite(s.time_parked)) std::printf("  parked from t = %.2f s\n", s.time_parked);
  } else {
    const char* result = s.converged     ? "CONVERGED"
                         : s.target_lost ? "TARGET LOST (robot stopped)"
                                         : "NOT CONVERGED";
    std::printf("  result: %s (monitor: %s)\n", result, ibvs::to_string(s.final_monitor));
  }
  if (s.target_lost) std::printf("  a dot left the image at t = %.2f s\n", s.time_lost);
  std::printf("  ||e||: initial %.4g, final %.3g, min %.3g\n", s.initial_error, s.final_error,
              s.min_error);
  if (std::isfinite(s.time_to_1_percent))
    std::printf("  time to 1%% of the initial error: %.2f s\n", s.time_to_1_percent);
  else
    std::printf("  time to 1%% of the initial error: never reached\n");
  std::printf("  final pixel error (RMS over the dots): %.3g px\n",
              paper_sim::final_pixel_error(r));
  std::printf(
      "  final pose error in the goal frame: along %+.4f m, lateral %+.4f m, heading %+.4f rad "
      "(%.4f m)\n",
      s.final_pose_error.along, s.final_pose_error.lateral, s.final_pose_error.heading,
      s.final_pose_error.distance());
  std::printf("  max wheel speed %.2f rad/s, law limits active on %ld steps\n", s.max_wheel_speed,
              s.limited_steps);
  std::printf("  nearest a dot came to the image border: %.1f px\n", s.min_border);
}

}  // namespace

int main(int argc, char** argv) {
  paper_sim::Options o;
  try {
    bool help = false;
    o = paper_sim::parse(argc, argv, help);
    if (help) {
      std::fputs(paper_sim::usage_text(), stdout);
      return 0;
    }
  } catch (const paper_sim::UsageError& e) {
    std::fprintf(stderr, "ibvs_paper_sim: %s\n", e.what());
    return 2;
  }

  try {
    if (!o.study.empty()) {
      paper_sim::run_study(o);
      return 0;
    }
    {
      ibvs::sim::Simulation<double, 4> probe(o.config);
      if (probe.configuration_problem() != ibvs::Status::ok) {
        std::fprintf(stderr, "ibvs_paper_sim: the scenario cannot run: %s\n",
                     ibvs::to_string(probe.configuration_problem()));
        return 1;
      }
    }
    if (o.plots) paper_sim::require_gnuplot();  // before the run: fail early and loudly
    std::filesystem::create_directories(o.out_dir);
    const auto r = ibvs::sim::run<double, 4>(o.config);
    const std::string csv = o.out_dir + "/log.csv";
    if (!ibvs::sim::write_csv<double, 4>(csv, r.log)) {
      std::fprintf(stderr, "ibvs_paper_sim: cannot write %s\n", csv.c_str());
      return 1;
    }
    if (!o.quiet) {
      print_summary(o, r);
      std::printf("  log: %s\n", csv.c_str());
    }
    if (o.plots) {
      paper_sim::plot_run<4>(o.out_dir, o.config, r.desired_pixels, r.log.size());
      if (!o.quiet)
        std::printf(
            "  figures: %s/fig09_velocities.png ... fig15_wheel_speeds.png, "
            "image_trajectories.png\n",
            o.out_dir.c_str());
    }
    return 0;
  } catch (const paper_sim::UsageError& e) {
    std::fprintf(stderr, "ibvs_paper_sim: %s\n", e.what());
    return 2;
  } catch (const paper_sim::PlotError& e) {
    std::fprintf(stderr, "ibvs_paper_sim: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ibvs_paper_sim: %s\n", e.what());
    return 1;
  }
}
