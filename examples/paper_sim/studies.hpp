// The studies of docs/results.md: each one writes NAME.csv and its figures into the output dir.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "plots.hpp"

namespace paper_sim {

using Result = ibvs::sim::RunResult<S, 4>;

/// RMS over the dots of the pixel distance between the last image with features and s*: a
/// measure that does not depend on the intrinsics the law assumes.
inline double final_pixel_error(const Result& r) {
  for (auto it = r.log.rbegin(); it != r.log.rend(); ++it)
    if (std::isfinite(it->error_norm)) return (it->pixels - r.desired_pixels).norm() / 2.0;
  return std::nan("");
}

/// A one-word verdict: converged (monitor), stalled/diverging/converging (monitor), lost
/// (a dot left the image), unseen (the start does not see the target).
inline std::string verdict(const Result& r) {
  if (!std::isfinite(r.summary.initial_error)) return "unseen";
  if (r.summary.target_lost) return "lost";
  return ibvs::to_string(r.summary.final_monitor);
}

inline std::string summary_columns() {
  return "verdict,e0,e_final,pixel_error,t_1pct,along,lateral,heading,max_wheel_speed";
}

inline std::string summary_values(const Result& r) {
  const auto& s = r.summary;
  char b[256];
  std::snprintf(b, sizeof b, "%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g", verdict(r).c_str(),
                s.initial_error, s.final_error, final_pixel_error(r), s.time_to_1_percent,
                s.final_pose_error.along, s.final_pose_error.lateral, s.final_pose_error.heading,
                s.max_wheel_speed);
  return b;
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path);
}

inline void write_log(const std::string& path, const Result& r) {
  if (!ibvs::sim::write_csv<S, 4>(path, r.log)) throw std::runtime_error("cannot write " + path);
}

struct Start {
  std::string name;
  ibvs::Pose2<S> pose;
};

inline std::vector<Start> study_starts() {
  return {{"behind", {-1.0, 0.0, 0.0}},   {"paper", {-1.0, 0.25, -0.2}},
          {"lateral", {-1.0, 0.15, 0.0}}, {"heading", {-1.0, 0.0, 0.2}},
          {"near", {-0.6, -0.2, 0.15}},   {"far", {-1.5, 0.3, -0.3}}};
}

/// Runs every config of `configs` on `threads` workers (0: all cores) with a progress line on
/// stderr. Each run owns its generator, so the results do not depend on the thread count.
inline std::vector<Result> run_all(const std::vector<Config>& configs, int threads,
                                   const std::string& label) {
  std::vector<Result> results(configs.size());
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned n = threads > 0 ? unsigned(threads) : hw;
  std::atomic<std::size_t> next{0}, done{0};
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < n; ++t)
    pool.emplace_back([&] {
      for (std::size_t i; (i = next.fetch_add(1)) < configs.size();) {
        results[i] = ibvs::sim::run<S, 4>(configs[i]);
        done.fetch_add(1);
      }
    });
  while (done.load() < configs.size()) {
    std::fprintf(stderr, "\r%s: %zu/%zu runs on %u threads", label.c_str(), done.load(),
                 configs.size(), n);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& t : pool) t.join();
  std::fprintf(stderr, "\r%s: %zu/%zu runs on %u threads\n", label.c_str(), configs.size(),
               configs.size(), n);
  return results;
}

/// Factored (eq 37) vs joint from the same starts.
inline void study_inversion(const Options& o, bool plots) {
  const std::string dir = o.out_dir;
  std::filesystem::create_directories(dir + "/inversion_runs");
  std::ostringstream csv;
  csv << "start,x0,y0,theta0,inversion," << summary_columns() << "\n";
  std::ostringstream traj, err;
  traj << terminal(900, 560)
       << "set output 'inversion_trajectories.png'\nset title 'Factored (dashed) vs joint "
          "(solid): paths from the same starts'\nset xlabel 'x [m] (towards the wall)'\nset ylabel "
          "'y [m]'\n"
          "set xrange [-1.6:1.2]\nset yrange [-0.3:0.35]\n"
          "set key outside right\nplot ";
  err << terminal(900, 560)
      << "set output 'inversion_error.png'\nset title '||e||: factored (dashed) vs joint "
         "(solid)'\nset xlabel 't [s]'\nset ylabel '||e||'\nset logscale y\nset format y '%.0e'\n"
         "set key outside right\nplot ";
  const auto starts = study_starts();
  std::printf("%-8s %-8s %-10s %10s %10s %8s %8s %8s\n", "start", "law", "verdict", "e0", "e_final",
              "lateral", "heading", "t_1%");
  const std::string h = ibvs::sim::csv_header<4>();
  const auto cx = std::to_string(column(h, "x")), cy = std::to_string(column(h, "y")),
             ct = std::to_string(column(h, "t")), ce = std::to_string(column(h, "e_norm"));
  for (std::size_t k = 0; k < starts.size(); ++k) {
    for (auto inv : {ibvs::Inversion::joint, ibvs::Inversion::factored}) {
      Config c = o.config;
      c.start = starts[k].pose;
      c.law.inversion = inv;
      const Result r = ibvs::sim::run<S, 4>(c);
      const std::string file =
          "inversion_runs/" + starts[k].name + "_" + ibvs::to_string(inv) + ".csv";
      write_log(dir + "/" + file, r);
      csv << starts[k].name << "," << c.start.x << "," << c.start.y << "," << c.start.theta << ","
          << ibvs::to_string(inv) << "," << summary_values(r) << "\n";
      std::printf("%-8s %-8s %-10s %10.4g %10.3g %8.3f %8.3f %8.2f\n", starts[k].name.c_str(),
                  ibvs::to_string(inv), verdict(r).c_str(), r.summary.initial_error,
                  r.summary.final_error, r.summary.final_pose_error.lateral,
                  r.summary.final_pose_error.heading, r.summary.time_to_1_percent);
      const bool joint = inv == ibvs::Inversion::joint;
      std::string style = " w l lw 2 lc ";
      style += std::to_string(k + 1);
      style += joint ? " dt 1" : " dt 2";
      const std::string title = joint ? " t '" + starts[k].name + "'" : " notitle";
      const bool first = k == 0 && joint;
      traj << (first ? "" : ", ") << "'" << file << "' skip 1 u " << cx << ":" << cy << style
           << title;
      err << (first ? "" : ", ") << "'" << file << "' skip 1 u " << ct << ":" << ce << style
          << title;
    }
  }
  traj << ", '+' u (1.1):(0) w p pt 5 ps 1.5 lc rgb 'black' t 'target', '+' u (0):(0) w p pt 3 ps "
          "2 lc rgb 'red' t 'goal'\n";
  err << "\n";
  write_text(dir + "/inversion.csv", csv.str());
  if (plots) {
    run_gnuplot(dir, "inversion_trajectories.gp", traj.str());
    run_gnuplot(dir, "inversion_error.gp", err.str());
  }
}

/// Desired vs current vs mean interaction matrix, with the apparent-size and the true depths.
inline void study_interaction(const Options& o, bool plots) {
  const std::string dir = o.out_dir;
  std::filesystem::create_directories(dir + "/interaction_runs");
  std::ostringstream csv, err;
  csv << "inversion,interaction,depth," << summary_columns() << "\n";
  err << terminal(900, 560)
      << "set output 'interaction_error.png'\nset title '||e|| for each interaction model "
         "(joint solid, factored dashed)'\nset xlabel 't [s]'\nset ylabel '||e||'\nset logscale "
         "y\nset format y '%.0e'\n"
         "set key outside right\nplot ";
  const std::string h = ibvs::sim::csv_header<4>();
  const auto ct = std::to_string(column(h, "t")), ce = std::to_string(column(h, "e_norm"));
  using IM = ibvs::InteractionModel;
  using DS = ibvs::sim::DepthSource;
  struct Variant {
    IM im;
    DS depth;
  };
  const Variant variants[] = {{IM::desired, DS::desired},
                              {IM::current, DS::apparent_size},
                              {IM::mean, DS::apparent_size},
                              {IM::current, DS::true_depth},
                              {IM::mean, DS::true_depth}};
  std::printf("%-8s %-8s %-14s %-10s %10s %10s %8s %8s %8s\n", "law", "model", "depth", "verdict",
              "e0", "e_final", "lateral", "heading", "t_1%");
  bool first = true;
  for (auto inv : {ibvs::Inversion::joint, ibvs::Inversion::factored}) {
    int k = 0;
    for (const auto& v : variants) {
      ++k;
      Config c = o.config;
      c.law.inversion = inv;
      c.law.interaction = v.im;
      c.depth = v.depth;
      const Result r = ibvs::sim::run<S, 4>(c);
      const std::string depth = v.im == IM::desired ? "-" : ibvs::sim::to_string(v.depth);
      const std::string name =
          std::string(ibvs::to_string(inv)) + "_" + ibvs::to_string(v.im) + "_" + depth;
      const std::string file = "interaction_runs/" + name + ".csv";
      write_log(dir + "/" + file, r);
      csv << ibvs::to_string(inv) << "," << ibvs::to_string(v.im) << "," << depth << ","
          << summary_values(r) << "\n";
      std::printf("%-8s %-8s %-14s %-10s %10.4g %10.3g %8.3f %8.3f %8.2f\n", ibvs::to_string(inv),
                  ibvs::to_string(v.im), depth.c_str(), verdict(r).c_str(), r.summary.initial_error,
                  r.summary.final_error, r.summary.final_pose_error.lateral,
                  r.summary.final_pose_error.heading, r.summary.time_to_1_percent);
      const bool joint = inv == ibvs::Inversion::joint;
      err << (first ? "" : ", ") << "'" << file << "' skip 1 u " << ct << ":" << ce
          << " w l lw 2 lc " << k
          << (joint ? " dt 1 t '" + std::string(ibvs::to_string(v.im)) + " (" + depth + ")'"
                    : " dt 2 notitle");
      first = false;
    }
  }
  err << "\n";
  write_text(dir + "/interaction.csv", csv.str());
  if (plots) run_gnuplot(dir, "interaction.gp", err.str());
}

/// A one-parameter sweep of a model error: `apply(config, value)` for each value, both
/// inversions, the starts `behind` and `paper`.
inline void sweep(const Options& o, bool plots, const std::string& name, const std::string& xlabel,
                  const std::vector<double>& values,
                  const std::function<void(Config&, double)>& apply) {
  const std::string dir = o.out_dir;
  std::vector<Config> configs;
  struct Key {
    std::string start;
    ibvs::Inversion inv;
    double value;
  };
  std::vector<Key> keys;
  const Start starts[] = {{"behind", {-1.0, 0.0, 0.0}}, {"paper", {-1.0, 0.25, -0.2}}};
  for (const auto& st : starts)
    for (auto inv : {ibvs::Inversion::joint, ibvs::Inversion::factored})
      for (double v : values) {
        Config c = o.config;
        c.start = st.pose;
        c.law.inversion = inv;
        apply(c, v);
        configs.push_back(c);
        keys.push_back({st.name, inv, v});
      }
  const auto results = run_all(configs, o.threads, name);
  std::ostringstream csv;
  csv << "start,inversion,value," << summary_columns() << "\n";
  std::printf("%-7s %-8s %8s %-10s %10s %10s %8s %8s\n", "start", "law", "value", "verdict",
              "e_final", "pixel_err", "lateral", "t_1%");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    csv << keys[i].start << "," << ibvs::to_string(keys[i].inv) << "," << keys[i].value << ","
        << summary_values(r) << "\n";
    std::printf("%-7s %-8s %8.3g %-10s %10.3g %10.3g %8.3f %8.2f\n", keys[i].start.c_str(),
                ibvs::to_string(keys[i].inv), keys[i].value, verdict(r).c_str(),
                r.summary.final_error, final_pixel_error(r), r.summary.final_pose_error.lateral,
                r.summary.time_to_1_percent);
  }
  write_text(dir + "/" + name + ".csv", csv.str());
  if (!plots) return;
  // columns: 1 start, 2 inversion, 3 value, 4 verdict, 5 e0, 6 e_final, 7 pixel_error, 8 t_1pct
  std::ostringstream g;
  g << terminal(900, 420) << "set output '" << name << ".png'\nset multiplot layout 1,2 title '"
    << xlabel << ": final pixel error and time to 1% of the initial error'\n"
    << "set xlabel '" << xlabel
    << "'\nset ylabel 'final RMS pixel error [pixel]'\nset logscale y\n"
       "set format y '%.0e'\nset key below\n"
    << "f(s,i) = (strcol(1) eq s && strcol(2) eq i) ? 1 : NaN\n"
    << "plot for [st in 'behind paper'] for [inv in 'joint factored'] '" << name
    << ".csv' skip 1 u 3:($7*f(st,inv)) w lp lw 2 t st.' '.inv\n"
    << "unset logscale y\nset format y '%g'\nset ylabel 'time to 1% [s] (missing: never)'\n"
    << "plot for [st in 'behind paper'] for [inv in 'joint factored'] '" << name
    << ".csv' skip 1 u 3:($8*f(st,inv)) w lp lw 2 t st.' '.inv\nunset multiplot\n";
  run_gnuplot(dir, name + ".gp", g.str());
}

inline void study_focal(const Options& o, bool plots) {
  std::vector<double> v;
  for (int i = -5; i <= 10; ++i) v.push_back(0.1 * i);
  sweep(o, plots, "focal", "focal length error (assumed/true - 1)", v, [](Config& c, double f) {
    c.assumed.intrinsics.px = c.truth.intrinsics.px * (1 + f);
    c.assumed.intrinsics.py = c.truth.intrinsics.py * (1 + f);
  });
}

inline void study_principal(const Options& o, bool plots) {
  std::vector<double> v;
  for (int i = 0; i <= 10; ++i) v.push_back(5.0 * i);
  sweep(o, plots, "principal", "principal point error du = dv [pixel]", v, [](Config& c, double d) {
    c.assumed.intrinsics.u0 = c.truth.intrinsics.u0 + d;
    c.assumed.intrinsics.v0 = c.truth.intrinsics.v0 + d;
  });
}

/// Sec III: wheel radius and separation errors, each alone, then both on a grid (heat map).
inline void study_kinematics(const Options& o, bool plots) {
  std::vector<double> v;
  for (int i = -5; i <= 5; ++i) v.push_back(0.1 * i);
  sweep(o, plots, "wheel_radius", "wheel radius error (assumed/true - 1)", v,
        [](Config& c, double f) {
          c.assumed.drive.wheel_radius = c.truth.drive.wheel_radius * (1 + f);
        });
  sweep(o, plots, "wheel_separation", "wheel separation error (assumed/true - 1)", v,
        [](Config& c, double f) {
          c.assumed.drive.wheel_separation = c.truth.drive.wheel_separation * (1 + f);
        });
}

/// Pixel noise: residual ‖e‖ and wheel-speed jitter over the last 5 s, 3 seeds per σ.
inline void study_noise(const Options& o, bool plots) {
  const std::string dir = o.out_dir;
  const double sigmas[] = {0, 0.1, 0.25, 0.5, 1, 2, 4};
  std::vector<Config> configs;
  for (double s : sigmas)
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      Config c = o.config;
      c.start = {-1.0, 0.0, 0.0};
      c.pixel_noise = s;
      c.seed = seed;
      configs.push_back(c);
    }
  const auto results = run_all(configs, o.threads, "noise");
  std::ostringstream csv;
  csv << "sigma,seed,verdict,residual_e,residual_pixel,jitter_wheel,jitter_step,lost,residual_"
         "position\n";
  std::printf("%6s %5s %-10s %12s %12s %12s %12s %12s\n", "sigma", "seed", "verdict", "resid_e",
              "resid_px", "jitter", "step_jitter", "resid_pos_m");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    const double window = 5.0, t_end = configs[i].duration;
    double se = 0, sp = 0, sw = 0, sw2 = 0, sd = 0, sq = 0;
    int n = 0;
    const ibvs::sim::StepRecord<S, 4>* prev = nullptr;
    for (const auto& rec : r.log) {
      if (rec.t < t_end - window || !std::isfinite(rec.error_norm)) continue;
      se += rec.V;
      sp += (rec.pixels - r.desired_pixels).squaredNorm() / 4.0;
      const auto pe = ibvs::sim::pose_error<S>(rec.pose, configs[i].goal);
      sq += pe.along * pe.along + pe.lateral * pe.lateral;
      sw += rec.command(0);
      sw2 += rec.command(0) * rec.command(0);
      if (prev) sd += (rec.command - prev->command).squaredNorm() / 2.0;
      prev = &rec;
      ++n;
    }
    const double mean_w = sw / n;
    const double resid_e = std::sqrt(se / n), resid_px = std::sqrt(sp / n),
                 resid_pose = std::sqrt(sq / n);
    const double jitter = std::sqrt(std::max(0.0, sw2 / n - mean_w * mean_w)),
                 step_jitter = std::sqrt(sd / (n - 1));
    csv << configs[i].pixel_noise << "," << configs[i].seed << "," << verdict(r) << "," << resid_e
        << "," << resid_px << "," << jitter << "," << step_jitter << ","
        << (r.summary.target_lost ? 1 : 0) << "," << resid_pose << "\n";
    std::printf("%6.2f %5u %-10s %12.4g %12.4g %12.4g %12.4g %12.4g\n", configs[i].pixel_noise,
                configs[i].seed, verdict(r).c_str(), resid_e, resid_px, jitter, step_jitter,
                resid_pose);
  }
  write_text(dir + "/noise.csv", csv.str());
  if (!plots) return;
  std::ostringstream g;
  g << terminal(900, 420)
    << "set output 'noise.png'\nset multiplot layout 1,2 title 'Pixel noise (start behind, "
       "last 5 s of the run, 3 seeds)'\nset xlabel 'noise sigma [pixel]'\nset key top left\n"
       "set ylabel 'RMS ||e|| (normalized)'\nset y2label 'RMS position error [mm]'\nset y2tics\n"
       "plot 'noise.csv' skip 1 u 1:4 w p pt 7 t 'residual ||e|| (measured)', '' skip 1 u "
       "1:($9*1000) axes x1y2 w p pt 6 "
       "t 'true position error (right axis)'\nunset y2tics\nunset y2label\n"
       "set ylabel 'wheel command jitter [rad/s]'\nplot 'noise.csv' skip 1 u 1:6 w p pt 7 t 'std "
       "of omega_r', "
       "'' skip 1 u 1:7 w p pt 6 t 'RMS step change'\nunset multiplot\n";
  run_gnuplot(dir, "noise.gp", g.str());
}

/// A grid of starts (x, y, θ) → final ‖e‖ and final pose error for both inversions.
inline void study_map(const Options& o, bool plots) {
  const std::string dir = o.out_dir;
  const double thetas[] = {-0.3, 0.0, 0.3};
  std::vector<Config> configs;
  for (auto inv : {ibvs::Inversion::joint, ibvs::Inversion::factored})
    for (double th : thetas)
      for (int ix = 0; ix <= 8; ++ix)
        for (int iy = -5; iy <= 5; ++iy) {
          Config c = o.config;
          c.law.inversion = inv;
          c.start = {-2.0 + 0.2 * ix, 0.1 * iy, th};
          configs.push_back(c);
        }
  const auto results = run_all(configs, o.threads, "map");
  std::ostringstream csv;
  csv << "inversion,x0,y0,theta0," << summary_columns() << ",distance\n";
  int counts[2][6] = {};
  const char* verdicts[] = {"converged", "stalled", "converging", "diverging", "lost", "unseen"};
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& c = configs[i];
    const auto& r = results[i];
    csv << ibvs::to_string(c.law.inversion) << "," << c.start.x << "," << c.start.y << ","
        << c.start.theta << "," << summary_values(r) << "," << r.summary.final_pose_error.distance()
        << "\n";
    const std::string v = verdict(r);
    for (int k = 0; k < 6; ++k)
      if (v == verdicts[k]) ++counts[c.law.inversion == ibvs::Inversion::joint ? 0 : 1][k];
  }
  write_text(dir + "/map.csv", csv.str());
  for (int j = 0; j < 2; ++j) {
    std::printf("%-8s", j == 0 ? "joint" : "factored");
    for (int k = 0; k < 6; ++k) std::printf(" %s=%d", verdicts[k], counts[j][k]);
    std::printf("\n");
  }
  if (!plots) return;
  // columns: 1 inversion, 2 x0, 3 y0, 4 theta0, 5 verdict, 6 e0, 7 e_final, ..., 10 along, 11
  // lateral, 13 max w, 14 distance
  for (const std::string what : {"error", "pose"}) {
    std::ostringstream g;
    g << terminal(1100, 640) << "set output 'map_" << what << ".png'\n"
      << "set multiplot layout 2,3 title '"
      << (what == "error" ? "log10 final ||e|| (grey: target lost or unseen)"
                          : "final distance to the goal [m] (grey: target lost or unseen)")
      << " by start (x0, y0)'\nset xlabel 'x0 [m]'\nset ylabel 'y0 [m]'\nset xrange [-2.1:-0.3]\n"
         "set yrange [-0.55:0.55]\nset xtics 0.4\nset palette rgbformulae 33,13,10\n"
      << (what == "error" ? "set cbrange [-4:0]\n" : "set cbrange [0:0.5]\n")
      << "ok(v) = (v eq 'lost' || v eq 'unseen') ? 0 : 1\n";
    for (const std::string inv : {"joint", "factored"})
      for (double th : thetas) {
        char sel[160];
        std::snprintf(sel, sizeof sel, "(strcol(1) eq '%s' && abs($4-(%g))<1e-9)", inv.c_str(), th);
        const std::string value = what == "error" ? "log10($7)" : "$14";
        g << "set title '" << inv << ", theta0 = " << th << " rad'\n"
          << "plot 'map.csv' skip 1 u 2:($3*(" << sel << " && ok(strcol(5)) ? 1 : NaN)):(" << value
          << ") w p pt 5 ps 2.6 lc palette notitle, '' skip 1 u 2:($3*(" << sel
          << " && !ok(strcol(5)) ? 1 : NaN)) w p pt 5 ps 2.6 lc rgb 'grey70' notitle\n";
      }
    g << "unset multiplot\n";
    run_gnuplot(dir, "map_" + what + ".gp", g.str());
  }
}

/// The map's starts again, the joint IBVS law next to the parking law, both judged on the TRUE
/// final pose (< 1 cm, < 1°, every dot ≥ 10 px inside the image on every frame). With --noise,
/// start i draws its noise from seed + i.
inline void study_park(const Options& o, bool plots) {
  const std::string dir = o.out_dir;
  const double thetas[] = {-0.3, 0.0, 0.3};
  std::vector<Config> configs;
  for (auto law : {ibvs::sim::LawType::ibvs, ibvs::sim::LawType::park})
    for (double th : thetas)
      for (int ix = 0; ix <= 8; ++ix)
        for (int iy = -5; iy <= 5; ++iy) {
          Config c = o.config;
          c.law_type = law;
          c.law.inversion = ibvs::Inversion::joint;
          c.duration = 30;
          c.start = {-2.0 + 0.2 * ix, 0.1 * iy, th};
          c.seed = o.config.seed + std::uint32_t(configs.size() % 297);
          configs.push_back(c);
        }
  const auto results = run_all(configs, o.threads, "park");
  std::ostringstream csv;
  csv << "law,x0,y0,theta0,seen,reached,distance,heading,min_border,t_parked,passes,outcome\n";
  struct Tally {
    int seen = 0, reached = 0, lost = 0;
    std::vector<double> times, distances, headings;
  } tally[2];
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& c = configs[i];
    const auto& s = results[i].summary;
    // A start can meet the criterion only if it sees every dot 10 px inside the image.
    const bool seen = !results[i].log.empty() && results[i].log.front().border >= 10;
    const bool reached = seen && ibvs::sim::reached_goal(s);
    const bool park = c.law_type == ibvs::sim::LawType::park;
    Tally& k = tally[park ? 1 : 0];
    if (seen) {
      ++k.seen;
      if (reached) {
        ++k.reached;
        if (park && std::isfinite(s.time_parked)) k.times.push_back(s.time_parked);
      }
      if (s.target_lost) ++k.lost;
      k.distances.push_back(s.final_pose_error.distance());
      k.headings.push_back(std::abs(s.final_pose_error.heading));
    }
    csv << ibvs::to_string(c.law_type) << "," << c.start.x << "," << c.start.y << ","
        << c.start.theta << "," << seen << "," << reached << "," << s.final_pose_error.distance()
        << "," << s.final_pose_error.heading << "," << s.min_border << "," << s.time_parked << ","
        << s.passes << ","
        << (park ? ibvs::park::to_string(s.final_park_outcome) : verdict(results[i]).c_str())
        << "\n";
  }
  write_text(dir + "/park.csv", csv.str());
  auto quantile = [](std::vector<double> v, double q) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
  };
  std::printf("%-6s %5s %8s %6s %6s %10s %10s %10s %10s\n", "law", "seen", "reached", "%", "lost",
              "t_med [s]", "t_max [s]", "d_med [m]", "d_p95 [m]");
  for (int j = 0; j < 2; ++j) {
    const Tally& k = tally[j];
    std::printf("%-6s %5d %8d %6.1f %6d %10.2f %10.2f %10.4f %10.4f\n", j ? "park" : "ibvs", k.seen,
                k.reached, 100.0 * k.reached / std::max(1, k.seen), k.lost, quantile(k.times, 0.5),
                quantile(k.times, 1.0), quantile(k.distances, 0.5), quantile(k.distances, 0.95));
  }
  if (!plots) return;
  // columns: 1 law, 2 x0, 3 y0, 4 theta0, 5 seen, 6 reached, 7 distance, ...
  std::ostringstream g;
  g << terminal(1100, 640) << "set output 'park_map.png'\n"
    << "set multiplot layout 2,3 title 'Final distance to the goal [m] by start, true pose "
       "(circled: parked < 1 cm, < 1 deg, dots in view; grey: unseen)'\n"
       "set xlabel 'x0 [m]'\nset ylabel 'y0 [m]'\nset xrange [-2.1:-0.3]\n"
       "set yrange [-0.55:0.55]\nset xtics 0.4\nset palette rgbformulae 33,13,10\n"
       "set logscale cb\nset cbrange [0.001:0.5]\n";
  for (const std::string law : {"ibvs", "park"})
    for (double th : thetas) {
      char sel[160];
      std::snprintf(sel, sizeof sel, "(strcol(1) eq '%s' && abs($4-(%g))<1e-9)", law.c_str(), th);
      g << "set title '" << (law == "ibvs" ? "joint IBVS" : "parking law") << ", theta0 = " << th
        << " rad'\n"
        << "plot 'park.csv' skip 1 u 2:($3*(" << sel
        << " && $5 > 0 ? 1 : NaN)):($7 > 0.001 ? $7 : 0.001) w p pt 5 ps 2.6 lc palette notitle, "
        << "'' skip 1 u 2:($3*(" << sel << " && $6 > 0 ? 1 : NaN)) w p pt 6 ps 2.8 lc rgb 'black' "
        << "notitle, '' skip 1 u 2:($3*(" << sel
        << " && $5 < 1 ? 1 : NaN)) w p pt 5 ps 2.6 lc rgb 'grey70' notitle\n";
    }
  g << "unset multiplot\n";
  run_gnuplot(dir, "park_map.gp", g.str());
}

inline void run_study(const Options& o) {
  std::filesystem::create_directories(o.out_dir);
  if (o.plots) require_gnuplot();
  const std::string& n = o.study;
  const bool all = n == "all";
  bool any = false;
  auto want = [&](const char* s) {
    const bool w = all || n == s;
    if (w) std::printf("== study %s\n", s);
    any = any || w;
    return w;
  };
  if (want("inversion")) study_inversion(o, o.plots);
  if (want("interaction")) study_interaction(o, o.plots);
  if (want("focal")) study_focal(o, o.plots);
  if (want("principal")) study_principal(o, o.plots);
  if (want("kinematics")) study_kinematics(o, o.plots);
  if (want("noise")) study_noise(o, o.plots);
  if (want("map")) study_map(o, o.plots);
  if (want("park")) study_park(o, o.plots);
  if (!any)
    throw UsageError("unknown study '" + n +
                     "' (inversion, interaction, focal, principal, kinematics, noise, map, park, "
                     "all)");
}

}  // namespace paper_sim
