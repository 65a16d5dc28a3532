// gnuplot figures: the paper's Figs 9-15 for one run, and the helpers the studies share.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <ibvs/sim/sim.hpp>

namespace paper_sim {

struct PlotError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Throws with an explicit message when there is no gnuplot to run: never a silent no-figure.
inline void require_gnuplot() {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    throw PlotError(
        "gnuplot not found on PATH: the figures cannot be drawn. Install it (Debian: "
        "apt-get install -y gnuplot-nox) or pass --no-plots to write the CSV only.");
}

/// Writes `script` to dir/name and runs gnuplot on it from dir. Throws when gnuplot fails.
inline void run_gnuplot(const std::string& dir, const std::string& name,
                        const std::string& script) {
  require_gnuplot();
  const std::string path = dir + "/" + name;
  {
    std::ofstream f(path);
    f << script;
    if (!f) throw PlotError("cannot write " + path);
  }
  const std::string cmd = "cd '" + dir + "' && gnuplot '" + name + "'";
  if (std::system(cmd.c_str()) != 0) throw PlotError("gnuplot failed on " + path);
}

/// 1-based gnuplot column of a CSV header field.
inline int column(const std::string& header, const std::string& name) {
  std::stringstream ss(header);
  std::string field;
  for (int i = 1; std::getline(ss, field, ','); ++i)
    if (field == name) return i;
  throw std::logic_error("no column " + name);
}

inline std::string terminal(int w, int h) {
  std::string t = "set terminal pngcairo size ";
  t += std::to_string(w);
  t += ",";
  t += std::to_string(h);
  return t + " font 'DejaVu Sans,10'\nset datafile separator ','\nset grid\n";
}

/// Figs 9-15 of the paper, plus the image-plane trajectories, from log.csv in `dir`.
template <int N>
void plot_run(const std::string& dir, const ibvs::sim::SimulationConfig<double, N>& c,
              const ibvs::Features<double, N>& desired_pixels, std::size_t records) {
  const std::string h = ibvs::sim::csv_header<N>();
  auto col = [&](const std::string& n) { return std::to_string(column(h, n)); };
  auto coli = [&](const char* prefix, int i) {
    std::string n(prefix);
    n += std::to_string(i);
    return col(n);
  };
  std::ostringstream g;
  g << terminal(800, 500);
  // Fig 9: robot velocities in the robot frame.
  g << "set output 'fig09_velocities.png'\nset title 'Robot velocities (Fig 9)'\nset xlabel 't "
       "[s]'\n"
       "set ylabel 'v [m/s], omega [rad/s]'\n"
    << "plot 'log.csv' skip 1 u " << col("t") << ":" << col("v")
    << " w l lw 2 t 'v [m/s]', 'log.csv' skip 1 u " << col("t") << ":" << col("omega")
    << " w l lw 2 t 'omega [rad/s]'\n";
  // Fig 10: trajectory from above, target, start and goal.
  g << "set output 'fig10_trajectory.png'\nset title 'Robot trajectory seen from above (Fig 10)'\n"
       "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\n";
  g << "$target << EOD\n";
  for (int i = 0; i < N; ++i) g << c.target.points(0, i) << "," << c.target.points(1, i) << "\n";
  g << "EOD\n$poses << EOD\n";
  const double a = 0.15;
  for (const auto& p : {c.start, c.goal})
    g << p.x << "," << p.y << "," << a * std::cos(p.theta) << "," << a * std::sin(p.theta) << "\n";
  g << "EOD\n";
  g << "plot 'log.csv' skip 1 u " << col("x") << ":" << col("y")
    << " w l lw 2 t 'axle centre path', $target u 1:2 w p pt 5 ps 1.5 t 'target dots (wall)', "
       "$poses every ::0::0 u 1:2:3:4 w vectors lw 2 lc rgb 'dark-green' t 'start', "
       "$poses every ::1::1 u 1:2:3:4 w vectors lw 2 lc rgb 'red' t 'goal'\nset size noratio\n";
  // Fig 11: feature error.
  g << "set output 'fig11_feature_error.png'\nset title 'Image feature error e = s - s* (Fig 11)'\n"
       "set xlabel 't [s]'\nset ylabel 'e (normalized image units)'\nplot ";
  for (int i = 1; i <= 2 * N; ++i)
    g << (i > 1 ? ", " : "") << "'log.csv' skip 1 u " << col("t") << ":" << coli("e", i)
      << " w l lw 1.5 t 'e" << i << "'";
  g << "\n";
  // Figs 12-13: the image at the initial and desired poses.
  const auto& im = c.image;
  g << "set xrange [0:" << im.width << "]\nset yrange [" << im.height
    << ":0]\nset size ratio -1\n"
       "set xlabel 'u [pixel]'\nset ylabel 'v [pixel]'\n";
  g << "$desired << EOD\n";
  for (int i = 0; i < N; ++i)
    g << desired_pixels(2 * i) << "," << desired_pixels(2 * i + 1) << "," << i + 1 << "\n";
  g << "EOD\n";
  g << "set output 'fig12_image_initial.png'\nset title 'Image at the initial pose (Fig "
       "12)'\nplot ";
  for (int i = 1; i <= N; ++i)
    g << (i > 1 ? ", " : "") << "'log.csv' skip 1 every ::0::0 u " << coli("u", i) << ":"
      << coli("v", i) << " w p pt 7 ps 2 t 'dot " << i << "'";
  g << ", $desired u 1:2 w p pt 6 ps 2 lc rgb 'black' t 'desired s*'\n";
  g << "set output 'fig13_image_desired.png'\nset title 'Image at the end of the run and desired "
       "image (Fig 13)'\n";
  g << "last = " << records - 1 << "\nplot ";
  for (int i = 1; i <= N; ++i)
    g << (i > 1 ? ", " : "") << "'log.csv' skip 1 every ::last::last u " << coli("u", i) << ":"
      << coli("v", i) << " w p pt 7 ps 2 t 'dot " << i << " (final)'";
  g << ", $desired u 1:2 w p pt 6 ps 2.5 lc rgb 'black' t 'desired s*'\n";
  g << "set output 'image_trajectories.png'\nset title 'Image-plane trajectories of the "
       "dots'\nplot ";
  for (int i = 1; i <= N; ++i)
    g << (i > 1 ? ", " : "") << "'log.csv' skip 1 u " << coli("u", i) << ":" << coli("v", i)
      << " w l lw 2 t 'dot " << i << "'";
  g << ", 'log.csv' skip 1 every ::0::0 u " << col("u1") << ":" << col("v1")
    << " w p pt 4 ps 1.5 lc rgb 'dark-green' notitle";
  for (int i = 2; i <= N; ++i)
    g << ", 'log.csv' skip 1 every ::0::0 u " << coli("u", i) << ":" << coli("v", i)
      << " w p pt 4 ps 1.5 lc rgb 'dark-green' notitle";
  g << ", $desired u 1:2 w p pt 6 ps 2.5 lc rgb 'black' t 'desired s*'\n";
  g << "set autoscale\nset size noratio\nunset yrange\nunset xrange\n";
  // Fig 14: error norm, log scale.
  g << "set output 'fig14_error_norm.png'\nset title 'Norm of the image feature error (Fig 14)'\n"
       "set xlabel 't [s]'\nset ylabel '||e||'\nset logscale y\nset format y '%.0e'\n"
    << "plot 'log.csv' skip 1 u " << col("t") << ":" << col("e_norm") << " w l lw 2 t '||e||'\n"
    << "unset logscale y\nset format y '%g'\n";
  // Fig 15: wheel angular speeds.
  g << "set output 'fig15_wheel_speeds.png'\nset title 'Wheel angular speeds (Fig 15)'\nset xlabel "
       "'t [s]'\n"
       "set ylabel '[rad/s]'\n"
    << "plot 'log.csv' skip 1 u " << col("t") << ":" << col("wr")
    << " w l lw 2 t 'omega_r (motor)', 'log.csv' skip 1 u " << col("t") << ":" << col("wl")
    << " w l lw 2 t 'omega_l (motor)', 'log.csv' skip 1 u " << col("t") << ":" << col("wr_cmd")
    << " w l dt 2 t 'omega_r (law)', 'log.csv' skip 1 u " << col("t") << ":" << col("wl_cmd")
    << " w l dt 2 t 'omega_l (law)'\n";
  run_gnuplot(dir, "figures.gp", g.str());
}

}  // namespace paper_sim
