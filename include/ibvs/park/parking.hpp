// Parking as one object: each frame, the pose from the dots (planar_pose.hpp), fused with the
// wheel odometry (pose_filter.hpp), drives the parking law (park_law.hpp). When the law stands
// still to settle, the estimate starts afresh from the frames seen at rest: the filter averages
// them without odometry noise, and what it fused while driving (on odometry that motor lag and
// calibration errors make inconsistent) no longer sways the decision.
#pragma once

#include <array>
#include <cstddef>

#include "ibvs/kinematics.hpp"
#include "ibvs/park/park_law.hpp"
#include "ibvs/pose/planar_pose.hpp"
#include "ibvs/pose/pose_filter.hpp"
#include "ibvs/pose/target_layout.hpp"

namespace ibvs::park {

template <class S, int N> struct ParkingConfig {
  pose::TargetLayout<S, N> layout;  ///< the dots in metres, in the frame the goal is given in
  DiffDrive<S> robot{S(0.03), S(0.20)};
  CameraMount<S> mount = CameraMount<S>::forward_looking(Vec3<S>(S(0.1), S(0), S(0.2)));
  Intrinsics<S> camera{S(600), S(600), S(320), S(240)};
  pose::PlanarPoseOptions<S> pose{};
  pose::PoseFilterOptions<S> filter{};
  ParkOptions<S> law{};
  int command_delay_frames = 1;  ///< periods between a command and the wheels following it (0..7)
  int stop_frames = 2;  ///< periods the wheels take to stop once a stop reaches them (0..30)
};

/// One period of parking.
template <class S, int N> struct [[nodiscard]] ParkingStep {
  ParkCommand<S> park{};
  pose::PlanarPoseEstimate<S> measurement{};  ///< this frame's fit (status no_convergence if none)
  pose::PoseUpdate update = pose::PoseUpdate::rejected_fit;
  PoseBelief<S> belief{};  ///< the filter after this frame
  const Command<S>& command() const { return park.command; }
};

template <class S, int N> class Parking {
 public:
  static constexpr int max_delay = 7;
  static constexpr int max_stop_frames = 30;

  /// Parks at `goal`, a pose in the layout's frame.
  Parking(const ParkingConfig<S, N>& config, const Pose2<S>& goal)
      : config_(config),
        estimator_(config.layout, config.mount, config.camera, config.pose),
        filter_(config.robot, config.filter),
        law_(config.robot, config.mount, config.camera, config.layout, goal, config.law) {
    if (estimator_.configuration_problem() != Status::ok)
      problem_ = estimator_.configuration_problem();
    else if (filter_.configuration_problem() != Status::ok)
      problem_ = filter_.configuration_problem();
    else if (law_.configuration_problem() != Status::ok)
      problem_ = law_.configuration_problem();
    else if (config.command_delay_frames < 0 || config.command_delay_frames > max_delay ||
             config.stop_frames < 0 || config.stop_frames > max_stop_frames)
      problem_ = Status::invalid_configuration;
    sent_.fill(WheelSpeeds<S>::Zero());
  }

  /// Teach by showing: the goal is where the pose estimate of the desired image puts the robot,
  /// so that the same model judges the goal and the current pose and calibration errors of the
  /// model cancel at the goal.
  static pose::PlanarPoseEstimate<S> goal_from_pixels(const ParkingConfig<S, N>& config,
                                                      const Features<S, N>& desired_pixels) {
    return pose::PlanarPoseEstimator<S, N>(config.layout, config.mount, config.camera, config.pose)
        .estimate(desired_pixels);
  }

  Status configuration_problem() const { return problem_; }

  /// One frame: `pixels` of the N dots in the layout's order, or nullptr when the frame has none.
  ParkingStep<S, N> step(const Features<S, N>* pixels) {
    ParkingStep<S, N> out;
    if (problem_ != Status::ok) {
      out.park.command = {WheelSpeeds<S>::Zero(), problem_, false};
      return out;
    }
    // The wheels followed, over the last period, the command sent delay + 1 periods ago.
    const int delay = config_.command_delay_frames;
    if (restart_in_ > 0 && --restart_in_ == 0) filter_.reset();  // at rest since the last frame
    filter_.predict(sent_[index(k_ - 1 - delay)], config_.law.period);
    if (pixels) {
      out.measurement = filter_.started() ? estimator_.estimate(*pixels, filter_.pose())
                                          : estimator_.estimate(*pixels);
      if (!out.measurement.ok() && filter_.started())
        out.measurement = estimator_.estimate(*pixels);
      out.update = filter_.update(out.measurement);
    }
    coasting_ =
        (out.update == pose::PoseUpdate::accepted || out.update == pose::PoseUpdate::started)
            ? 0
            : coasting_ + 1;
    out.belief = {filter_.pose(), filter_.covariance(), filter_.started(), coasting_};
    Features<S, N> predicted;
    S nearest = S(0);
    if (filter_.started()) predicted = estimator_.predicted_pixels(filter_.pose(), &nearest);
    const ParkMode before = law_.mode();
    out.park = law_.step(out.belief, pixels, nearest > S(0) ? &predicted : nullptr);
    if (out.park.mode == ParkMode::settle && before != ParkMode::settle)
      restart_in_ = delay + config_.stop_frames + 1;
    sent(out.park.command.wheels);
    return out;
  }

  /// A period in which the caller stopped the wheels instead of calling step() (a servo loop
  /// that lost the dots): the filter coasts on what the wheels did, the command on record is zero
  /// and the next one starts from rest. The estimate, the mode and the passes are kept.
  void wheels_stopped() {
    if (problem_ != Status::ok) return;
    filter_.predict(sent_[index(k_ - 1 - config_.command_delay_frames)], config_.law.period);
    ++coasting_;
    law_.wheels_stopped();
    sent(WheelSpeeds<S>::Zero());
  }

  /// Forgets the estimate and the passes (a kidnapped robot, a new run).
  void reset() {
    filter_.reset();
    law_.reset();
    sent_.fill(WheelSpeeds<S>::Zero());
    coasting_ = restart_in_ = 0;
  }

  const pose::PlanarPoseEstimator<S, N>& estimator() const { return estimator_; }
  const pose::PoseFilter<S>& filter() const { return filter_; }
  const ParkLaw<S, N>& law() const { return law_; }

 private:
  void sent(const WheelSpeeds<S>& wheels) {
    sent_[index(k_)] = wheels;
    ++k_;
  }

  static std::size_t index(long k) {
    return static_cast<std::size_t>(((k % (max_delay + 1)) + (max_delay + 1)) % (max_delay + 1));
  }

  ParkingConfig<S, N> config_;
  pose::PlanarPoseEstimator<S, N> estimator_;
  pose::PoseFilter<S> filter_;
  ParkLaw<S, N> law_;
  Status problem_ = Status::ok;
  std::array<WheelSpeeds<S>, max_delay + 1> sent_{};
  long k_ = 0;
  int coasting_ = 0;
  int restart_in_ = 0;  ///< frames until the estimate restarts at rest (0: none due)
};

}  // namespace ibvs::park
