// The run log as CSV (columns documented in docs/results.md). Output, so never on the control path.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "ibvs/sim/simulation.hpp"

namespace ibvs::sim {

/// The header line, without the newline: t,x,y,theta,v,omega,wr,wl,wr_cmd,wl_cmd,wr_applied,
/// wl_applied, then u1,v1..uN,vN (pixels), s1..s2N (normalized, eq 47), e1..e2N, e_norm, V,
/// V_rate, visible, limited, outcome, law_status, monitor, border, then for the parking law
/// park_mode, park_outcome, est_along, est_lateral, est_heading (the estimate in the goal frame),
/// focal_scale (the parking law's focal lengths over the assumed ones).
template <int N> std::string csv_header() {
  std::string h = "step,t,x,y,theta,v,omega,wr,wl,wr_cmd,wl_cmd,wr_applied,wl_applied";
  auto add = [&h](const char* name, int i) {
    h += name;
    h += std::to_string(i);
  };
  for (int i = 1; i <= N; ++i) add(",u", i), add(",v", i);
  for (int i = 1; i <= 2 * N; ++i) add(",s", i);
  for (int i = 1; i <= 2 * N; ++i) add(",e", i);
  h += ",e_norm,V,V_rate,visible,limited,outcome,law_status,monitor,border";
  h += ",park_mode,park_outcome,est_along,est_lateral,est_heading,focal_scale";
  return h;
}

/// Writes the header and one line per record. Numbers use %.9g (lossless enough for plots and
/// for comparing runs); a point without an image is written as nan. False when writing fails.
template <class S, int N> bool write_csv(std::FILE* out, const std::vector<StepRecord<S, N>>& log) {
  if (std::fprintf(out, "%s\n", csv_header<N>().c_str()) < 0) return false;
  for (const auto& r : log) {
    std::fprintf(out, "%ld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", r.step,
                 double(r.t), double(r.pose.x), double(r.pose.y), double(r.pose.theta), double(r.v),
                 double(r.omega), double(r.wheels(0)), double(r.wheels(1)), double(r.command(0)),
                 double(r.command(1)), double(r.applied(0)), double(r.applied(1)));
    for (int i = 0; i < 2 * N; ++i) std::fprintf(out, ",%.9g", double(r.pixels(i)));
    for (int i = 0; i < 2 * N; ++i) std::fprintf(out, ",%.9g", double(r.s(i)));
    for (int i = 0; i < 2 * N; ++i) std::fprintf(out, ",%.9g", double(r.e(i)));
    if (std::fprintf(
            out, ",%.9g,%.9g,%.9g,%d,%d,%s,%s,%s,%.9g,%s,%s,%.9g,%.9g,%.9g,%.9g\n",
            double(r.error_norm), double(r.V), double(r.V_rate), r.visible, r.limited ? 1 : 0,
            to_string(r.outcome),
            r.outcome == StepOutcome::target_lost ? "target_lost" : to_string(r.law_status),
            to_string(r.monitor), double(r.border), park::to_string(r.park_mode),
            park::to_string(r.park_outcome), double(r.estimate.x), double(r.estimate.y),
            double(r.estimate.theta), double(r.focal_scale)) < 0)
      return false;
  }
  return std::fflush(out) == 0;
}

template <class S, int N>
[[nodiscard]] bool write_csv(const std::string& path, const std::vector<StepRecord<S, N>>& log) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const bool ok = write_csv<S, N>(f, log);
  return std::fclose(f) == 0 && ok;
}

}  // namespace ibvs::sim
