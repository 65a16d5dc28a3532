// The IBVS law as a configured object: robot, camera mount and desired features given once,
// then one call per image. This is what a servo loop holds.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "ibvs/camera.hpp"
#include "ibvs/feature_check.hpp"
#include "ibvs/gain.hpp"
#include "ibvs/interaction.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/law.hpp"
#include "ibvs/limits.hpp"
#include "ibvs/status.hpp"
#include "ibvs/twist.hpp"

namespace ibvs {

/// Which L̂ the law inverts (Chaumette & Hutchinson's options, ViSP's DESIRED/CURRENT/MEAN).
enum class InteractionModel : std::uint8_t {
  desired,  ///< L(s*, Z*): constant, so the whole law is a constant 2×2N matrix (eq 36/37)
  current,  ///< L(s, Z) at every step
  mean,     ///< (L(s, Z) + L(s*, Z*)) / 2 at every step
};

constexpr const char* to_string(InteractionModel m) {
  switch (m) {
    case InteractionModel::desired: return "desired";
    case InteractionModel::current: return "current";
    case InteractionModel::mean: return "mean";
  }
  return "unknown";
}

template <class S> struct LawOptions {
  InteractionModel interaction = InteractionModel::desired;
  Inversion inversion = Inversion::joint;
  Gain<S> gain = Gain<S>::constant(S(0.5));
  WheelLimits<S> limits{};
  S period = S(1) / S(30);  ///< control period [s], for the acceleration limit and smooth start
  S smooth_start = S(0);  ///< μ [1/s] of ω − ω(0)·exp(−μt), which starts from rest; 0 is off
  S rank_threshold = S(1e-6);  ///< relative σ threshold of every pseudo-inverse (as ViSP)
  FeatureCheckOptions<S> feature_check{};

  template <class T> LawOptions<T> cast() const {
    return {
        interaction, inversion,       gain.template cast<T>(), limits.template cast<T>(),
        T(period),   T(smooth_start), T(rank_threshold),       feature_check.template cast<T>()};
  }
};

/// One control step's output. Whenever status is not ok the wheel speeds are zero: stop.
template <class S> struct [[nodiscard]] Command {
  WheelSpeeds<S> wheels = WheelSpeeds<S>::Zero();
  Status status = Status::ok;
  bool limited = false;  ///< the wheel limits changed the command

  bool ok() const { return status == Status::ok; }
  S right() const { return wheels(0); }  ///< ω_r [rad/s]
  S left() const { return wheels(1); }   ///< ω_l [rad/s]
};

/// ω = −λ(e)·M·e with e = s − s* and M from task_inverse(), then smooth start and wheel limits.
///
/// Nothing here allocates, throws or prints once constructed. Bad input (non-finite, Z ≤ 0,
/// out-of-range, coincident or collinear points, a rank-deficient task) returns its Status with
/// zero wheel speeds, and the next good step starts again from rest (smooth start and
/// acceleration limit restart from zero).
template <class S, int N> class IbvsLaw {
 public:
  using Scalar = S;
  static constexpr int points = N;

  IbvsLaw(const DiffDrive<S>& robot, const CameraMount<S>& mount,
          const Features<S, N>& desired_features, const Depths<S, N>& desired_depths,
          const LawOptions<S>& options = {})
      : robot_(robot),
        mount_(mount),
        options_(options),
        s_star_(desired_features),
        Z_star_(desired_depths),
        cVe_(mount.robot_to_camera_twist()),
        J_(robot.body_jacobian()) {
    problem_ = check_configuration();
    if (problem_ != Status::ok) return;
    L_star_ = stacked_interaction<S, N>(s_star_, Z_star_);
    const auto inverse =
        task_inverse<S, N>(L_star_, cVe_, J_, options_.inversion, options_.rank_threshold);
    if (!inverse.full_rank) {
      problem_ = Status::rank_deficient;
      return;
    }
    M_star_ = inverse.matrix;
    M_star_rows_ = M_star_.transpose();
  }

  /// ok, or why the law refuses to run: invalid_robot, invalid_camera_mount, invalid_period,
  /// invalid_smooth_start, invalid_gain, invalid_wheel_limits or invalid_rank_threshold for bad
  /// parameters (the first found, in that order); a feature or depth status for bad s* or Z*;
  /// rank_deficient for an uninvertible desired task. Every step then returns it.
  Status configuration_problem() const { return problem_; }

  /// A step with the desired depths Z* standing in for the current ones (all the desired
  /// model needs; an approximation for current and mean).
  Command<S> step(const Features<S, N>& s) { return step(s, Z_star_); }

  /// A step with the current features s and, for current and mean, the current depths Z.
  Command<S> step(const Features<S, N>& s, const Depths<S, N>& Z) {
    if (problem_ != Status::ok) return stop(problem_);
    Status status = check_features<S, N>(s, options_.feature_check);
    if (status != Status::ok) return stop(status);
    if (options_.interaction != InteractionModel::desired) {
      status = check_depths<S, N>(Z);
      if (status != Status::ok) return stop(status);
    }

    const Features<S, N> e = s - s_star_;
    WheelSpeeds<S> Me;
    if (options_.interaction == InteractionModel::desired) {
      Me = times_desired_gain(e);
    } else {
      Interaction<S, N> L = stacked_interaction<S, N>(s, Z);
      if (options_.interaction == InteractionModel::mean) L = (L + L_star_) / S(2);
      if (!L.allFinite()) return stop(Status::numerical_failure);  // 1/Z overflowed
      const auto inverse =
          task_inverse<S, N>(L, cVe_, J_, options_.inversion, options_.rank_threshold);
      if (!inverse.full_rank) return stop(Status::rank_deficient);
      Me = inverse.matrix * e;
    }

    const S lambda = options_.gain(e.template lpNorm<Eigen::Infinity>());
    WheelSpeeds<S> wanted = -lambda * Me;
    if (options_.smooth_start > S(0)) {
      if (steps_ == 0) first_ = wanted;
      wanted -= first_ * std::exp(-options_.smooth_start * S(steps_) * options_.period);
    }
    const WheelSpeeds<S> sent = options_.limits.apply(wanted, previous_, options_.period);
    if (!sent.allFinite()) return stop(Status::numerical_failure);

    ++steps_;
    previous_ = sent;
    return {sent, Status::ok, sent != wanted};
  }

  /// Forget the motion so far: the next step starts from rest.
  void reset() {
    steps_ = 0;
    previous_.setZero();
  }

  /// e = s − s* (eq 18).
  Features<S, N> error(const Features<S, N>& s) const { return s - s_star_; }

  /// M of ω = −λ·M·e for the desired model: the constant part of the law.
  const ControlGain<S, N>& desired_task_inverse() const { return M_star_; }
  const Interaction<S, N>& desired_interaction() const { return L_star_; }
  const Features<S, N>& desired_features() const { return s_star_; }
  const Depths<S, N>& desired_depths() const { return Z_star_; }
  const Mat6<S>& robot_to_camera_twist() const { return cVe_; }
  const RobotJacobian<S>& robot_jacobian() const { return J_; }
  const LawOptions<S>& options() const { return options_; }
  const DiffDrive<S>& robot() const { return robot_; }
  const CameraMount<S>& mount() const { return mount_; }

 private:
  Command<S> stop(Status why) {
    reset();
    return {WheelSpeeds<S>::Zero(), why, false};
  }

  /// M*·e as two dot products with M*'s rows, stored as contiguous columns that Eigen vectorizes
  /// (Eigen's own product on the column-major 2-row matrix is slower).
  WheelSpeeds<S> times_desired_gain(const Features<S, N>& e) const {
    return {M_star_rows_.col(0).dot(e), M_star_rows_.col(1).dot(e)};
  }

  Status check_configuration() const {
    if (!robot_.valid()) return Status::invalid_robot;
    if (!mount_.valid()) return Status::invalid_camera_mount;
    if (!(options_.period > S(0) && std::isfinite(options_.period))) return Status::invalid_period;
    if (!(options_.smooth_start >= S(0) && std::isfinite(options_.smooth_start)))
      return Status::invalid_smooth_start;
    if (!options_.gain.valid()) return Status::invalid_gain;
    if (!options_.limits.valid()) return Status::invalid_wheel_limits;
    if (!(options_.rank_threshold >= S(0))) return Status::invalid_rank_threshold;
    const Status s = check_features<S, N>(s_star_, options_.feature_check);
    return s != Status::ok ? s : check_depths<S, N>(Z_star_);
  }

  DiffDrive<S> robot_;
  CameraMount<S> mount_;
  LawOptions<S> options_;
  Features<S, N> s_star_;
  Depths<S, N> Z_star_;
  Mat6<S> cVe_;
  RobotJacobian<S> J_;
  Interaction<S, N> L_star_ = Interaction<S, N>::Zero();
  ControlGain<S, N> M_star_ = ControlGain<S, N>::Zero();
  Eigen::Matrix<S, 2 * N, 2> M_star_rows_ = Eigen::Matrix<S, 2 * N, 2>::Zero();  ///< M*ᵀ
  Status problem_ = Status::ok;
  WheelSpeeds<S> previous_ = WheelSpeeds<S>::Zero();
  WheelSpeeds<S> first_ = WheelSpeeds<S>::Zero();
  long steps_ = 0;
};

template <int N> using IbvsLawf = IbvsLaw<float, N>;
template <int N> using IbvsLawd = IbvsLaw<double, N>;

/// An IbvsLaw for the desired features given in pixels (u_1, v_1, …, u_N, v_N), normalized with
/// `camera` (eq 20-21), point i at depth Z*_i [m]. N comes from the pixels' type.
template <class S, class Pixels> IbvsLaw<S, Pixels::RowsAtCompileTime / 2> law_from_pixels(
    const DiffDrive<S>& robot, const CameraMount<S>& mount, const Intrinsics<S>& camera,
    const Eigen::MatrixBase<Pixels>& desired_pixels,
    const Depths<std::type_identity_t<S>, Pixels::RowsAtCompileTime / 2>& desired_depths,
    const LawOptions<std::type_identity_t<S>>& options = {}) {
  return IbvsLaw<S, Pixels::RowsAtCompileTime / 2>(
      robot, mount, camera.normalized_features(desired_pixels), desired_depths, options);
}

/// law_from_pixels with every point at `desired_depth` [m].
template <class S, class Pixels> IbvsLaw<S, Pixels::RowsAtCompileTime / 2> law_from_pixels(
    const DiffDrive<S>& robot, const CameraMount<S>& mount, const Intrinsics<S>& camera,
    const Eigen::MatrixBase<Pixels>& desired_pixels, std::type_identity_t<S> desired_depth,
    const LawOptions<std::type_identity_t<S>>& options = {}) {
  constexpr int N = Pixels::RowsAtCompileTime / 2;
  return law_from_pixels(robot, mount, camera, desired_pixels,
                         Depths<S, N>::Constant(desired_depth), options);
}

}  // namespace ibvs
