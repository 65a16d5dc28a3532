// The core library, timed: the control step IbvsLaw<S,N>::step in every mode, building the law,
// and each piece the step is made of, so a regression can be located. Every benchmark reports
// "allocs_per_step", the heap allocations of its timed loop divided by its iterations.
//
// Names: step/<scalar>/N<points>/<interaction>/<inversion>/<extras>, construct/..., piece/....
#include <string>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "wall_scene.hpp"

namespace ibvs::bench {
namespace {

using support::kViews;
using support::ServoViews;

template <class S, int N> const ServoViews<S, N>& scenario() {
  static const ServoViews<S, N> instance;
  return instance;
}

/// The wheel limits of the limited variants: tight enough to act on part of the views.
template <class S> WheelLimits<S> bench_limits() { return {S(10), S(60)}; }

template <class S, int N>
LawOptions<S> law_options(InteractionModel model, Inversion inversion, bool limits) {
  LawOptions<S> o;
  o.interaction = model;
  o.inversion = inversion;
  if (limits) o.limits = bench_limits<S>();
  return o;
}

// --- the control step --------------------------------------------------------------------

/// One call of IbvsLaw::step per iteration on the next view of the scenario, and with `Monitor`
/// the LyapunovMonitor update a servo loop makes after it (V = eᵀe, eq 38).
template <class S, int N, bool Monitor>
void step(benchmark::State& state, InteractionModel model, Inversion inversion, bool limits) {
  const ServoViews<S, N>& sc = scenario<S, N>();
  const LawOptions<S> options = law_options<S, N>(model, inversion, limits);
  IbvsLaw<S, N> law(sc.scene.robot, sc.scene.mount, sc.desired_features, sc.desired_depths,
                    options);
  if (law.configuration_problem() != Status::ok) {
    state.SkipWithError(to_string(law.configuration_problem()));
    return;
  }
  LyapunovMonitor<S> monitor;
  int k = 0;
  long not_ok = 0;
  long limited = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const Features<S, N>& s = sc.views[k];
    // The desired model needs no depth; the others get the view's true depths.
    const Command<S> command =
        model == InteractionModel::desired ? law.step(s) : law.step(s, sc.depths[k]);
    if constexpr (Monitor) {
      const Convergence c = monitor.update(law.error(s).squaredNorm(), options.period);
      benchmark::DoNotOptimize(c);
    }
    not_ok += !command.ok();
    limited += command.limited;
    benchmark::DoNotOptimize(command);
    k = (k + 1) % kViews;
  }
  allocations.report();
  if (not_ok != 0) state.SkipWithError("a step did not return ok: the timing is of the stop path");
  state.counters["limited_share"] =
      benchmark::Counter(static_cast<double>(limited), benchmark::Counter::kAvgIterations);
}

/// Building the law: configuration checks, L(s*, Z*) and its task inverse (the constant gain).
template <class S, int N> void construct(benchmark::State& state, Inversion inversion) {
  const ServoViews<S, N>& sc = scenario<S, N>();
  const LawOptions<S> options = law_options<S, N>(InteractionModel::desired, inversion, false);
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    IbvsLaw<S, N> law(sc.scene.robot, sc.scene.mount, sc.desired_features, sc.desired_depths,
                      options);
    benchmark::DoNotOptimize(law);
  }
  allocations.report();
}

// --- the pieces --------------------------------------------------------------------------

template <class S> void point_interaction_bench(benchmark::State& state) {
  const ServoViews<S, 4>& sc = scenario<S, 4>();
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const auto& s = sc.views[k / 4];
    const int i = k % 4;
    auto l = point_interaction<S>(s(2 * i), s(2 * i + 1), sc.depths[k / 4](i));
    benchmark::DoNotOptimize(l);
    k = (k + 1) % (4 * kViews);
  }
  allocations.report();
}

template <class S, int N> void stacked_interaction_bench(benchmark::State& state) {
  const ServoViews<S, N>& sc = scenario<S, N>();
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    auto l = stacked_interaction<S, N>(sc.views[k], sc.depths[k]);
    benchmark::DoNotOptimize(l);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

/// Camera mounts turned by a few degrees each, so the twist inputs change every iteration.
template <class S> struct Mounts {
  std::array<CameraMount<S>, kViews> mounts;
  Mounts() {
    for (int k = 0; k < kViews; ++k) {
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d(0.2, 0.3, 0.93).normalized())
              .toRotationMatrix();
      const auto base = CameraMount<double>::forward_looking({0.10, 0.001 * k, 0.20});
      mounts[k] = CameraMount<double>{turn * base.rotation, base.translation}.template cast<S>();
    }
  }
};

template <class S> const Mounts<S>& mounts() {
  static const Mounts<S> instance;
  return instance;
}

enum class TwistKind { forward, inverse_from_pose, inverse_from_matrix };

template <class S> void twist_bench(benchmark::State& state, TwistKind kind) {
  const Mounts<S>& m = mounts<S>();
  std::array<Mat6<S>, kViews> twists;
  for (int k = 0; k < kViews; ++k) twists[k] = m.mounts[k].robot_to_camera_twist();
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const CameraMount<S>& mount = m.mounts[k];
    Mat6<S> v;
    switch (kind) {
      case TwistKind::forward: v = velocity_twist<S>(mount.rotation, mount.translation); break;
      case TwistKind::inverse_from_pose:
        v = inverse_velocity_twist<S>(mount.rotation, mount.translation);
        break;
      case TwistKind::inverse_from_matrix: v = inverse_velocity_twist<S>(twists[k]); break;
    }
    benchmark::DoNotOptimize(v);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

/// pseudo_inverse of the 2N×6 interaction matrix, the 2N×2 task L·V·J, or the 6×2 J.
enum class PinvOf { interaction, task, robot_jacobian };

template <class S, int N> void pseudo_inverse_bench(benchmark::State& state, PinvOf what) {
  const ServoViews<S, N>& sc = scenario<S, N>();
  const Mat6<S> cVe = sc.scene.mount.robot_to_camera_twist();
  const RobotJacobian<S> J = sc.scene.robot.body_jacobian();
  std::array<Interaction<S, N>, kViews> L;
  std::array<Eigen::Matrix<S, 2 * N, 2>, kViews> task;
  std::array<RobotJacobian<S>, kViews> robots;
  for (int k = 0; k < kViews; ++k) {
    L[k] = stacked_interaction<S, N>(sc.views[k], sc.depths[k]);
    task[k] = L[k] * cVe * J;
    robots[k] = DiffDrive<S>{S(0.03) + S(0.0001) * S(k), S(0.20)}.body_jacobian();
  }
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    switch (what) {
      case PinvOf::interaction: {
        auto p = pseudo_inverse<S, 2 * N, 6>(L[k]);
        benchmark::DoNotOptimize(p);
      } break;
      case PinvOf::task: {
        auto p = pseudo_inverse<S, 2 * N, 2>(task[k]);
        benchmark::DoNotOptimize(p);
      } break;
      case PinvOf::robot_jacobian: {
        auto p = pseudo_inverse<S, 6, 2>(robots[k]);
        benchmark::DoNotOptimize(p);
      } break;
    }
    k = (k + 1) % kViews;
  }
  allocations.report();
}

template <class S, int N> void task_inverse_bench(benchmark::State& state, Inversion inversion) {
  const ServoViews<S, N>& sc = scenario<S, N>();
  const Mat6<S> cVe = sc.scene.mount.robot_to_camera_twist();
  const RobotJacobian<S> J = sc.scene.robot.body_jacobian();
  std::array<Interaction<S, N>, kViews> L;
  for (int k = 0; k < kViews; ++k) L[k] = stacked_interaction<S, N>(sc.views[k], sc.depths[k]);
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    auto m = task_inverse<S, N>(L[k], cVe, J, inversion);
    benchmark::DoNotOptimize(m);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

template <class S, int N> void check_features_bench(benchmark::State& state) {
  const ServoViews<S, N>& sc = scenario<S, N>();
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const Status s = check_features<S, N>(sc.views[k]);
    benchmark::DoNotOptimize(s);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

template <class S> void limits_bench(benchmark::State& state) {
  const WheelLimits<S> limits = bench_limits<S>();
  std::array<WheelSpeeds<S>, kViews> wanted;
  for (int k = 0; k < kViews; ++k)
    wanted[k] = WheelSpeeds<S>(S(12) * std::sin(S(0.4) * S(k)), S(8) - S(k) / S(4));
  WheelSpeeds<S> previous = WheelSpeeds<S>::Zero();
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    previous = limits.apply(wanted[k], previous, S(1) / S(30));
    benchmark::DoNotOptimize(previous);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

template <class S> void gain_bench(benchmark::State& state) {
  const Gain<S> gain = Gain<S>::adaptive(S(2), S(0.3), S(30));
  const ServoViews<S, 4>& sc = scenario<S, 4>();
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const S lambda = gain((sc.views[k] - sc.desired_features).template lpNorm<Eigen::Infinity>());
    benchmark::DoNotOptimize(lambda);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

template <class S> void monitor_bench(benchmark::State& state) {
  const ServoViews<S, 4>& sc = scenario<S, 4>();
  LyapunovMonitor<S> monitor;
  int k = 0;
  AllocationsPerStep allocations(state);
  for (auto _ : state) {
    const Convergence c =
        monitor.update((sc.views[k] - sc.desired_features).squaredNorm(), S(1) / S(30));
    benchmark::DoNotOptimize(c);
    k = (k + 1) % kViews;
  }
  allocations.report();
}

// --- registration ------------------------------------------------------------------------

constexpr InteractionModel kModels[] = {InteractionModel::desired, InteractionModel::current,
                                        InteractionModel::mean};
constexpr Inversion kInversions[] = {Inversion::factored, Inversion::joint};

std::string prefix(const char* kind, const char* scalar) {
  return std::string(kind) + "/" + scalar;
}

template <class S, int N> void register_steps(bool with_extras) {
  for (InteractionModel model : kModels)
    for (Inversion inversion : kInversions) {
      const std::string name = prefix("step", scalar_name<S>()) + "/N" + std::to_string(N) + "/" +
                               to_string(model) + "/" + to_string(inversion);
      benchmark::RegisterBenchmark((name + "/plain").c_str(), step<S, N, false>, model, inversion,
                                   false);
      if (!with_extras) continue;
      benchmark::RegisterBenchmark((name + "/limits").c_str(), step<S, N, false>, model, inversion,
                                   true);
      benchmark::RegisterBenchmark((name + "/monitor").c_str(), step<S, N, true>, model, inversion,
                                   false);
      benchmark::RegisterBenchmark((name + "/limits+monitor").c_str(), step<S, N, true>, model,
                                   inversion, true);
    }
}

template <class S, int N> void register_sized_pieces() {
  const std::string p = prefix("piece", scalar_name<S>());
  const std::string rows = std::to_string(2 * N);
  benchmark::RegisterBenchmark((p + "/check_features/N" + std::to_string(N)).c_str(),
                               check_features_bench<S, N>);
  benchmark::RegisterBenchmark((p + "/stacked_interaction/N" + std::to_string(N)).c_str(),
                               stacked_interaction_bench<S, N>);
  benchmark::RegisterBenchmark((p + "/pseudo_inverse/" + rows + "x6").c_str(),
                               pseudo_inverse_bench<S, N>, PinvOf::interaction);
  benchmark::RegisterBenchmark((p + "/pseudo_inverse/" + rows + "x2").c_str(),
                               pseudo_inverse_bench<S, N>, PinvOf::task);
  for (Inversion inversion : kInversions)
    benchmark::RegisterBenchmark(
        (p + "/task_inverse/N" + std::to_string(N) + "/" + to_string(inversion)).c_str(),
        task_inverse_bench<S, N>, inversion);
  for (Inversion inversion : kInversions)
    benchmark::RegisterBenchmark((prefix("construct", scalar_name<S>()) + "/N" + std::to_string(N) +
                                  "/" + to_string(inversion))
                                     .c_str(),
                                 construct<S, N>, inversion);
}

template <class S> void register_scalar() {
  register_steps<S, 4>(true);
  register_sized_pieces<S, 4>();
  const std::string p = prefix("piece", scalar_name<S>());
  benchmark::RegisterBenchmark((p + "/point_interaction").c_str(), point_interaction_bench<S>);
  benchmark::RegisterBenchmark((p + "/velocity_twist").c_str(), twist_bench<S>, TwistKind::forward);
  benchmark::RegisterBenchmark((p + "/inverse_velocity_twist(R,t)").c_str(), twist_bench<S>,
                               TwistKind::inverse_from_pose);
  benchmark::RegisterBenchmark((p + "/inverse_velocity_twist(V)").c_str(), twist_bench<S>,
                               TwistKind::inverse_from_matrix);
  benchmark::RegisterBenchmark((p + "/pseudo_inverse/6x2").c_str(), pseudo_inverse_bench<S, 4>,
                               PinvOf::robot_jacobian);
  benchmark::RegisterBenchmark((p + "/limits_apply").c_str(), limits_bench<S>);
  benchmark::RegisterBenchmark((p + "/adaptive_gain").c_str(), gain_bench<S>);
  benchmark::RegisterBenchmark((p + "/monitor_update").c_str(), monitor_bench<S>);
}

const bool registered = [] {
  register_scalar<float>();
  register_scalar<double>();
  return true;
}();

}  // namespace
}  // namespace ibvs::bench
