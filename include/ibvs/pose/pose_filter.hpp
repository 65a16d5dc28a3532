// Fusion over time: an extended Kalman filter over the robot's planar pose (x, y, θ) with wheel
// odometry as the process model (eq 11-13 along the exact arc) and the pose estimates of
// planar_pose.hpp as measurements, behind a reprojection gate and an innovation gate.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ibvs/angle.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/nodiscard.hpp"
#include "ibvs/pose/planar_pose.hpp"
#include "ibvs/pose/pose_difference.hpp"
#include "ibvs/status.hpp"
#include "ibvs/types.hpp"

namespace ibvs::pose {

template <class S> struct PoseFilterOptions {
  S wheel_noise = S(0.5);        ///< σ of each wheel's speed as a fraction of it (slip, radius)
  S wheel_noise_floor = S(0.1);  ///< plus this for a turning wheel; a stopped one adds none [rad/s]
  S innovation_gate =
      S(16.27);        ///< Mahalanobis² of a measurement above this is rejected (χ²₃, 0.999)
  S max_rms = S(1.5);  ///< a measurement with a reprojection RMS above this [px] is rejected
  int restart_after = 30;  ///< this many rejections in a row restart the filter from the next fit

  bool valid() const {
    return wheel_noise >= S(0) && std::isfinite(wheel_noise) && wheel_noise_floor > S(0) &&
           std::isfinite(wheel_noise_floor) && innovation_gate > S(0) && max_rms > S(0) &&
           restart_after >= 1;
  }
};

/// What update() did with a measurement.
enum class IBVS_NODISCARD_ENUM PoseUpdate : std::uint8_t {
  started,              ///< the first measurement (or the first after a restart) set the state
  accepted,             ///< fused
  rejected_fit,         ///< the estimate failed, or its reprojection RMS is above max_rms
  rejected_innovation,  ///< too far from the prediction for its covariance
};

/// Whether the measurement went into the state (it started it or was fused).
constexpr bool measurement_used(PoseUpdate u) {
  return u == PoseUpdate::started || u == PoseUpdate::accepted;
}

constexpr const char* to_string(PoseUpdate u) {
  switch (u) {
    case PoseUpdate::started: return "started";
    case PoseUpdate::accepted: return "accepted";
    case PoseUpdate::rejected_fit: return "rejected_fit";
    case PoseUpdate::rejected_innovation: return "rejected_innovation";
  }
  return "unknown";
}

template <class S> class PoseFilter {
 public:
  PoseFilter(const DiffDrive<S>& robot, const PoseFilterOptions<S>& options = {})
      : robot_(robot), options_(options) {
    if (!robot.valid())
      problem_ = Status::invalid_robot;
    else if (!options.valid())
      problem_ = Status::invalid_filter_options;
  }

  /// ok, invalid_robot or invalid_filter_options (then the filter never starts).
  Status configuration_problem() const { return problem_; }

  /// Moves the state along the arc the wheels drive for dt (eq 11-13), and grows the covariance
  /// by the wheels' speed noise. A wheel commanded to stand still adds none: a robot at rest
  /// stays where it is, so the frames it sees average down. Non-finite wheels or dt leave the
  /// state as it is.
  void predict(const WheelSpeeds<S>& wheels, S dt) {
    if (!started_ || !wheels.allFinite() || !(dt >= S(0)) || !std::isfinite(dt)) return;
    const Vec2<S> u = robot_.unicycle_from_wheels(wheels);
    const S heading = x_.theta + u(1) * dt / S(2);
    const Pose2<S> next = odometry_step<S>(x_, u(0), u(1), dt);
    const S c = std::cos(heading), s = std::sin(heading);
    Mat3<S> F = Mat3<S>::Identity();  // ∂next/∂(x, y, θ)
    F(0, 2) = -(next.y - x_.y);
    F(1, 2) = next.x - x_.x;
    Eigen::Matrix<S, 3, 2> G;  // ∂next/∂(v, ω), to first order in dt
    G << c * dt, S(0), s * dt, S(0), S(0), dt;
    WheelSpeeds<S> sigma;
    for (int i = 0; i < 2; ++i)
      sigma(i) = wheels(i) == S(0)
                     ? S(0)
                     : options_.wheel_noise * std::abs(wheels(i)) + options_.wheel_noise_floor;
    const Mat2<S> T = robot_.T();
    const Mat2<S> Qu = T * sigma.cwiseAbs2().asDiagonal() * T.transpose();
    P_ = F * P_ * F.transpose() + G * Qu * G.transpose();
    x_ = next;
    x_.theta = wrap_angle<S>(x_.theta);
  }

  /// Fuses one pose estimate, or rejects it (the filter then coasts on odometry).
  PoseUpdate update(const PlanarPoseEstimate<S>& m) {
    if (problem_ != Status::ok || !m.ok() || !(m.rms <= options_.max_rms) ||
        !m.covariance.allFinite()) {
      ++rejections_;
      return PoseUpdate::rejected_fit;
    }
    if (starts_afresh()) {
      x_ = m.pose;
      P_ = m.covariance;
      started_ = true;
      rejections_ = 0;
      return PoseUpdate::started;
    }
    const Vec3<S> nu = pose_difference(m.pose, x_);
    const Mat3<S> Sigma = P_ + m.covariance;
    const Eigen::LDLT<Mat3<S>> ldlt(Sigma);
    const S d2 = nu.dot(ldlt.solve(nu));
    if (ldlt.info() != Eigen::Success || !(d2 <= options_.innovation_gate)) {
      ++rejections_;
      last_d2_ = d2;
      return PoseUpdate::rejected_innovation;
    }
    const Mat3<S> K = ldlt.solve(P_).transpose();  // P Σ⁻¹, Σ and P symmetric
    const Vec3<S> dx = K * nu;
    x_ = {x_.x + dx(0), x_.y + dx(1), wrap_angle<S>(x_.theta + dx(2))};
    const Mat3<S> IK = Mat3<S>::Identity() - K;
    P_ = IK * P_ * IK.transpose() + K * m.covariance * K.transpose();  // Joseph form
    P_ = (P_ + P_.transpose()) / S(2);
    rejections_ = 0;
    last_d2_ = d2;
    return PoseUpdate::accepted;
  }

  /// Forgets the state: the next accepted fit starts the filter again.
  void reset() {
    started_ = false;
    rejections_ = 0;
  }

  bool started() const { return started_; }
  /// Whether the next accepted measurement sets the state instead of being fused: not started,
  /// or restart_after rejections in a row.
  bool starts_afresh() const { return !started_ || rejections_ >= options_.restart_after; }
  const Pose2<S>& pose() const { return x_; }
  const Mat3<S>& covariance() const { return P_; }
  int rejections_in_a_row() const { return rejections_; }
  S last_innovation() const { return last_d2_; }  ///< Mahalanobis² of the last measurement

 private:
  DiffDrive<S> robot_;
  PoseFilterOptions<S> options_;
  Status problem_ = Status::ok;
  Pose2<S> x_{};
  Mat3<S> P_ = Mat3<S>::Zero();
  bool started_ = false;
  int rejections_ = 0;
  S last_d2_ = S(0);
};

}  // namespace ibvs::pose
