// ViSP 3.5's vpServo on the same 4-point task, timed in the same binary as ibvs's IbvsLaw::step,
// so their ratio comes from one run on one machine.
//
// The ViSP side (visp_servo.cpp) is what a ViSP user writes for this robot: four vpFeaturePoint
// (normalized x, y and depth Z, the same convention as ibvs::point_interaction, e = s − s*),
// EYEINHAND_L_cVe_eJe with cVe built by ViSP from the camera's pose (cMe) and eJe = the body
// Jacobian H(0)·T, whose two columns are the right and left wheels, so ViSP's 2-vector comes
// out as (ω_r, ω_l) in ibvs's order. Per step the four current features are rebuilt from the
// new view, eJe is set again (vpServo expects it every iteration) and computeControlLaw()
// returns v = −λ·(L·cVe·eJe)⁺·e: exactly ibvs's Inversion::joint. ViSP has no factored
// inversion, no limits and no monitor, so the ibvs side here runs the joint inversion with
// neither. ViSP computes in double only; ibvs's float step is shown next to it as well.
//
// Before timing, each benchmark runs both laws over all views and compares the commands
// (counter "max_abs_diff" [rad/s]) and the two cVe; a disagreement fails the benchmark instead
// of timing it.
#include <algorithm>
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "wall_scene.hpp"
#include "visp_servo.hpp"

namespace ibvs::bench {
namespace {

using support::kViews;
using support::ServoViews;

constexpr int kPoints = 4;
constexpr double kLambda = 0.5;

template <class S> const ServoViews<S, kPoints>& scenario() {
  static const ServoViews<S, kPoints> instance;
  return instance;
}

visp::Model visp_model(InteractionModel m) {
  switch (m) {
    case InteractionModel::desired: return visp::Model::desired;
    case InteractionModel::current: return visp::Model::current;
    case InteractionModel::mean: return visp::Model::mean;
  }
  return visp::Model::desired;
}

/// The ViSP task for the double scenario (ViSP is double only).
std::unique_ptr<visp::ServoTask> visp_task(InteractionModel model) {
  const ServoViews<double, kPoints>& sc = scenario<double>();
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = sc.scene.mount.rotation;
  const Eigen::Matrix<double, 6, 2, Eigen::RowMajor> J = sc.scene.robot.body_jacobian();
  return std::make_unique<visp::ServoTask>(
      visp_model(model), kPoints, R.data(), sc.scene.mount.translation.data(), J.data(),
      sc.desired_features.data(), sc.desired_depths.data(), kLambda);
}

template <class S> IbvsLaw<S, kPoints> ibvs_law(InteractionModel model) {
  const ServoViews<S, kPoints>& sc = scenario<S>();
  LawOptions<S> o;
  o.interaction = model;
  o.inversion = Inversion::joint;
  o.gain = Gain<S>::constant(S(kLambda));
  return IbvsLaw<S, kPoints>(sc.scene.robot, sc.scene.mount, sc.desired_features, sc.desired_depths,
                             o);
}

template <class S> Command<S> ibvs_step(IbvsLaw<S, kPoints>& law, InteractionModel model, int k) {
  const ServoViews<S, kPoints>& sc = scenario<S>();
  return model == InteractionModel::desired ? law.step(sc.views[k])
                                            : law.step(sc.views[k], sc.depths[k]);
}

struct Agreement {
  double max_abs_diff = 0;  ///< largest |ω_ibvs − ω_visp| over all views and both wheels [rad/s]
  double max_command = 0;   ///< largest |ω_visp|, for scale
  double twist_diff = 0;    ///< largest |cVe_ibvs − cVe_visp| entry
  bool all_ok = true;       ///< every ibvs step returned ok and every ViSP command had 2 entries
};

/// Runs ibvs (scalar S) and ViSP side by side over every view of the scenario.
template <class S> Agreement compare(InteractionModel model) {
  Agreement a;
  const auto task = visp_task(model);
  IbvsLaw<S, kPoints> law = ibvs_law<S>(model);
  const ServoViews<double, kPoints>& sc = scenario<double>();
  for (int k = 0; k < kViews; ++k) {
    double v[2] = {0, 0};
    const unsigned size = task->step(sc.views[k].data(), sc.depths[k].data(), v);
    const Command<S> c = ibvs_step<S>(law, model, k);
    a.all_ok = a.all_ok && c.ok() && size == 2;
    for (int w = 0; w < 2; ++w) {
      a.max_abs_diff = std::max(a.max_abs_diff, std::abs(double(c.wheels(w)) - v[w]));
      a.max_command = std::max(a.max_command, std::abs(v[w]));
    }
  }
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> visp_cVe;
  task->robot_to_camera_twist(visp_cVe.data());
  a.twist_diff = (visp_cVe - sc.scene.mount.robot_to_camera_twist()).cwiseAbs().maxCoeff();
  return a;
}

/// ibvs and ViSP agree to this relative tolerance: double rounding for double, float's for float.
template <class S> double agreement_tolerance() { return sizeof(S) == sizeof(float) ? 1e-4 : 1e-9; }

/// Fails the benchmark unless ibvs<S> and ViSP give the same commands; reports the difference.
template <class S> bool check_agreement(benchmark::State& state, InteractionModel model) {
  const Agreement a = compare<S>(model);
  state.counters["max_abs_diff"] = a.max_abs_diff;
  state.counters["max_command"] = a.max_command;
  if (!a.all_ok) {
    state.SkipWithError("an ibvs step or a ViSP command failed on the agreement run");
    return false;
  }
  if (!(a.max_abs_diff <= agreement_tolerance<S>() * std::max(1.0, a.max_command)) ||
      !(a.twist_diff <= 1e-12)) {
    state.SkipWithError(
        "ibvs and ViSP disagree: the comparison would not be of the same computation");
    return false;
  }
  return true;
}

void visp_step(benchmark::State& state, InteractionModel model) {
  if (!check_agreement<double>(state, model)) return;
  const auto task = visp_task(model);
  const ServoViews<double, kPoints>& sc = scenario<double>();
  int k = 0;
  double v[2];
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    benchmark::DoNotOptimize(task->step(sc.views[k].data(), sc.depths[k].data(), v));
    benchmark::DoNotOptimize(v);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

/// What the ViSP loop spends outside computeControlLaw: the feature updates and set_eJe.
void visp_inputs_only(benchmark::State& state) {
  const auto task = visp_task(InteractionModel::current);
  const ServoViews<double, kPoints>& sc = scenario<double>();
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    task->set_inputs(sc.views[k].data(), sc.depths[k].data());
    benchmark::ClobberMemory();
    k = (k + 1) % kViews;
  }
  allocations.report();
}

template <class S> void ibvs_step_bench(benchmark::State& state, InteractionModel model) {
  if (!check_agreement<S>(state, model)) return;
  IbvsLaw<S, kPoints> law = ibvs_law<S>(model);
  int k = 0;
  long not_ok = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const Command<S> c = ibvs_step<S>(law, model, k);
    not_ok += !c.ok();
    benchmark::DoNotOptimize(c);
    k = (k + 1) % kViews;
  }
  allocations.report();
  if (not_ok != 0) state.SkipWithError("a step did not return ok");
}

const bool registered = [] {
  constexpr InteractionModel models[] = {InteractionModel::desired, InteractionModel::current,
                                         InteractionModel::mean};
  for (InteractionModel m : models) {
    const std::string suffix = std::string("/N4/") + to_string(m) + "/joint";
    benchmark::RegisterBenchmark(("visp/double" + suffix).c_str(), visp_step, m);
    benchmark::RegisterBenchmark(("ibvs/double" + suffix).c_str(), ibvs_step_bench<double>, m);
    benchmark::RegisterBenchmark(("ibvs/float" + suffix).c_str(), ibvs_step_bench<float>, m);
  }
  benchmark::RegisterBenchmark("visp/double/N4/inputs_only", visp_inputs_only);
  return true;
}();

}  // namespace
}  // namespace ibvs::bench
