// A law that parks the robot at a planar goal pose and keeps the dots in view: path following
// towards the goal's line (the goal's x axis), reverse passes that remove what lateral offset is
// left, a final turn in place, and a field-of-view guard. It acts on a pose estimate with its
// covariance (pose_filter.hpp), so it can wait until the estimate is good enough to decide.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "ibvs/angle.hpp"
#include "ibvs/camera.hpp"
#include "ibvs/ibvs_law.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/limits.hpp"
#include "ibvs/nodiscard.hpp"
#include "ibvs/pose/target_layout.hpp"
#include "ibvs/status.hpp"
#include "ibvs/twist.hpp"
#include "ibvs/types.hpp"

namespace ibvs::park {

/// What the law is doing.
enum class ParkMode : std::uint8_t {
  wait,      ///< no usable estimate yet: stand still and gather frames
  approach,  ///< drive to the goal along its line (forward, or back if past it)
  reverse,   ///< back out along the line for another pass
  settle,    ///< stand still until the estimate is sharp enough to decide
  turn,      ///< turn in place to the goal's heading
  centre,    ///< a dot came near the border: turn (or back off) to re-centre the target
  parked,    ///< within tolerance: hold
  stalled,   ///< out of passes: stopped
};

/// What a monitor reports.
enum class IBVS_NODISCARD_ENUM ParkOutcome : std::uint8_t {
  converging,       ///< on the way
  parked,           ///< the estimate has been within tolerance for hold_time
  fov_guard,        ///< re-centring the target
  pose_unreliable,  ///< no estimate, or one too uncertain or too old to drive on
  stalled,          ///< max_passes used and still off the goal
};

constexpr const char* to_string(ParkMode m) {
  switch (m) {
    case ParkMode::wait: return "wait";
    case ParkMode::approach: return "approach";
    case ParkMode::reverse: return "reverse";
    case ParkMode::settle: return "settle";
    case ParkMode::turn: return "turn";
    case ParkMode::centre: return "centre";
    case ParkMode::parked: return "parked";
    case ParkMode::stalled: return "stalled";
  }
  return "unknown";
}

constexpr const char* to_string(ParkOutcome o) {
  switch (o) {
    case ParkOutcome::converging: return "converging";
    case ParkOutcome::parked: return "parked";
    case ParkOutcome::fov_guard: return "fov_guard";
    case ParkOutcome::pose_unreliable: return "pose_unreliable";
    case ParkOutcome::stalled: return "stalled";
  }
  return "unknown";
}

template <class S> struct ParkOptions {
  S period = S(1) / S(30);              ///< control period [s]
  S position_tolerance = S(0.005);      ///< |along|, |lateral| of the estimate to park [m]
  S heading_tolerance = S(0.0087);      ///< |heading| of the estimate to park [rad] (0.5°)
  S settle_sigma_position = S(0.0015);  ///< 1σ the estimate needs before a decision [m]
  S settle_sigma_heading = S(0.002);    ///< [rad]
  S settle_timeout = S(3);              ///< decide anyway after this long at rest [s]
  S pass_confidence = S(2);       ///< a pass needs |lateral| > tolerance + this·1σ of it, or
  S max_settle_time = S(15);      ///< this long at rest [s]
  S hold_time = S(0.5);           ///< within tolerance this long is parked [s]
  S max_speed = S(0.2);           ///< forward or backward speed [m/s]
  S creep_speed = S(0.03);        ///< the slowest approach [m/s]
  S slow_distance = S(0.1);       ///< the speed falls linearly within this of the end [m]
  S line_gain = S(4);             ///< k of the heading reference −atan(k·lateral) [1/m]
  S heading_gain = S(2.5);        ///< ω = gain·heading error [1/s]
  S max_turn_rate = S(0.8);       ///< [rad/s]
  S min_turn_rate = S(0.03);      ///< the slowest turn in place [rad/s]
  S stop_distance = S(0.002);     ///< a drive ends this close to its end point [m]
  S min_reverse = S(0.15);        ///< a reverse pass backs out at least this far [m]
  S max_reverse = S(1.0);         ///< and at most this far [m]
  S max_sigma_position = S(0.3);  ///< a larger 1σ of the estimate is pose_unreliable [m]
  int max_passes = 6;             ///< reverse passes before stalled
  int max_coast_frames = 15;      ///< frames without an accepted fit before pose_unreliable
  S guard_margin = S(15);         ///< a dot this close to the border [px] starts centring
  /// Centring ends with every dot this far inside [px]. Without a reliable estimate a dot this
  /// close starts it, and it ends with the target centred: nothing predicts the dots then.
  S clear_margin = S(50);
  S reference_margin = S(45);  ///< the heading reference keeps the dots this far inside
  int image_width = 640;
  int image_height = 480;
  WheelLimits<S> limits{S(10), S(20)};

  bool valid() const {
    const S values[] = {period,
                        position_tolerance,
                        heading_tolerance,
                        settle_sigma_position,
                        settle_sigma_heading,
                        settle_timeout,
                        pass_confidence,
                        max_settle_time,
                        hold_time,
                        max_speed,
                        creep_speed,
                        slow_distance,
                        line_gain,
                        heading_gain,
                        max_turn_rate,
                        min_turn_rate,
                        stop_distance,
                        min_reverse,
                        max_reverse,
                        max_sigma_position,
                        guard_margin,
                        clear_margin,
                        reference_margin};
    for (const S v : values)
      if (!(v > S(0)) || !std::isfinite(v)) return false;
    return max_passes >= 0 && max_coast_frames >= 1 && image_width > 0 && image_height > 0 &&
           creep_speed <= max_speed && min_reverse <= max_reverse &&
           settle_timeout <= max_settle_time && guard_margin < clear_margin && limits.valid();
  }
};

/// What the law knows of the robot each period.
template <class S> struct PoseBelief {
  Pose2<S> pose{};  ///< the robot in the layout's frame
  Mat3<S> covariance = Mat3<S>::Zero();
  bool started = false;     ///< the filter has an estimate at all
  int coasting_frames = 0;  ///< frames since the last accepted measurement
};

template <class S> struct [[nodiscard]] ParkCommand {
  Command<S> command{};
  ParkMode mode = ParkMode::wait;
  ParkOutcome outcome = ParkOutcome::pose_unreliable;
  Pose2<S> error{};  ///< the estimate in the goal's frame: along, lateral, heading
  int passes = 0;
};

template <class S, int N> class ParkLaw {
 public:
  /// The goal is a pose in the layout's frame (taught: the estimate from the desired image).
  ParkLaw(const DiffDrive<S>& robot, const CameraMount<S>& mount, const Intrinsics<S>& camera,
          const pose::TargetLayout<S, N>& layout, const Pose2<S>& goal,
          const ParkOptions<S>& options = {})
      : robot_(robot),
        mount_(mount),
        floor_points_(layout.points.template topRows<2>()),
        options_(options) {
    if (!robot.valid())
      problem_ = Status::invalid_robot;
    else if (!mount.valid())
      problem_ = Status::invalid_camera_mount;
    else if (layout.check() != Status::ok)
      problem_ = Status::invalid_layout;
    else if (!options.limits.valid())
      problem_ = Status::invalid_wheel_limits;
    else if (!options.valid() || !valid_model(camera, goal))
      problem_ = Status::invalid_configuration;
    const Vec3<S> axis = mount.rotation.col(2);  // the optical axis in the robot frame
    axis_azimuth_ = std::atan2(axis.y(), axis.x());
    set_model(camera, goal);
  }

  Status configuration_problem() const { return problem_; }

  /// A new camera model and the goal it puts the taught image at (the focal length re-estimated,
  /// focal_scale.hpp). The mode and the passes are kept. False, and nothing changed, when either
  /// is invalid.
  bool recalibrate(const Intrinsics<S>& camera, const Pose2<S>& goal) {
    if (problem_ != Status::ok || !valid_model(camera, goal)) return false;
    set_model(camera, goal);
    return true;
  }

  /// One period. `pixels` are this frame's measured dots, or nullptr when none were seen; the
  /// field-of-view guard checks them and the pixels predicted from the belief.
  ParkCommand<S> step(const PoseBelief<S>& belief, const Features<S, N>* pixels,
                      const Features<S, N>* predicted) {
    ParkCommand<S> out;
    out.passes = passes_;
    if (problem_ != Status::ok) return stop(out, problem_);
    if (pixels && !pixels->allFinite()) return stop(out, Status::non_finite_input);
    out.error = relative_pose<S>(goal_, belief.pose);
    out.error.theta = wrap_angle<S>(out.error.theta);
    const Pose2<S>& e = out.error;
    if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.theta) ||
        !belief.covariance.allFinite())
      return stop(out, Status::non_finite_input);

    const S sigma_position = std::sqrt(std::max(belief.covariance(0, 0), belief.covariance(1, 1)));
    const S sigma_heading = std::sqrt(belief.covariance(2, 2));
    const bool reliable = belief.started && belief.coasting_frames <= options_.max_coast_frames &&
                          sigma_position <= options_.max_sigma_position;

    if (mode_ == ParkMode::stalled) return hold(out, ParkOutcome::stalled);
    if (!reliable) {
      if (mode_ != ParkMode::wait && mode_ != ParkMode::centre) resume_ = mode_;
      // The guard needs no pose: the measured dots alone turn the target back into view.
      if (pixels) {
        const Vec2<S> turn = centring(*pixels);
        const bool centred = std::abs(turn(1)) < options_.min_turn_rate && turn(0) == S(0);
        if (border_distance(*pixels) < options_.clear_margin ||
            (mode_ == ParkMode::centre && !centred)) {
          mode_ = ParkMode::centre;
          return drive(out, turn, ParkOutcome::fov_guard);
        }
      }
      mode_ = ParkMode::wait;
      return hold(out, ParkOutcome::pose_unreliable);
    }
    if (mode_ == ParkMode::wait) {
      mode_ = resume_;
      // Too near the goal's x for the lateral offset to shrink on the way in: back out first.
      // Driving in over a distance d shrinks it by about e^(−k·d).
      if (!started_ && mode_ == ParkMode::approach && passes_ < options_.max_passes &&
          std::abs(e.y) > options_.position_tolerance) {
        const S room =
            std::log(std::abs(e.y) / (options_.position_tolerance / S(3))) / options_.line_gain;
        const S out_to = reverse_target(e.y);
        if (-e.x < room && e.x > out_to + options_.stop_distance) {  // not already that far out
          ++passes_;
          reverse_to_ = out_to;
          mode_ = ParkMode::reverse;
        }
      }
      started_ = true;
    }

    // The field-of-view guard, on the measured and the predicted dots.
    const S worst =
        std::min(pixels ? border_distance(*pixels) : std::numeric_limits<S>::infinity(),
                 predicted ? border_distance(*predicted) : std::numeric_limits<S>::infinity());
    if (mode_ != ParkMode::centre && worst < options_.guard_margin && mode_ != ParkMode::parked) {
      resume_ = mode_;
      mode_ = ParkMode::centre;
    }
    if (mode_ == ParkMode::centre) {
      if (worst >= options_.clear_margin) {
        mode_ = resume_;
      } else if (const Features<S, N>* seen = pixels ? pixels : predicted) {
        return drive(out, centring(*seen), ParkOutcome::fov_guard);
      } else {
        return hold(out, ParkOutcome::fov_guard);
      }
    }

    const bool inside = std::abs(e.x) <= options_.position_tolerance &&
                        std::abs(e.y) <= options_.position_tolerance &&
                        std::abs(e.theta) <= options_.heading_tolerance;
    const bool sharp = sigma_position <= options_.settle_sigma_position &&
                       sigma_heading <= options_.settle_sigma_heading;

    switch (mode_) {
      case ParkMode::wait:
      case ParkMode::approach: {
        if (std::abs(e.x) <= options_.stop_distance) return enter_settle(out);
        return drive(out, along_line(e, S(0)), ParkOutcome::converging);
      }
      case ParkMode::reverse: {
        if (e.x <= reverse_to_ + options_.stop_distance) {
          mode_ = ParkMode::approach;
          return drive(out, along_line(e, S(0)), ParkOutcome::converging);
        }
        return drive(out, along_line(e, reverse_to_), ParkOutcome::converging);
      }
      case ParkMode::turn: {
        if (std::abs(e.theta) <= options_.heading_tolerance / S(2)) return enter_settle(out);
        S w = -options_.heading_gain * e.theta;
        w = std::copysign(std::clamp(std::abs(w), options_.min_turn_rate, options_.max_turn_rate),
                          w);
        return drive(out, {S(0), w}, ParkOutcome::converging);
      }
      case ParkMode::parked: {
        // Hold while the estimate stays within 1.5× the tolerance; otherwise look again.
        const bool holds = std::abs(e.x) <= S(1.5) * options_.position_tolerance &&
                           std::abs(e.y) <= S(1.5) * options_.position_tolerance &&
                           std::abs(e.theta) <= S(1.5) * options_.heading_tolerance;
        if (!holds) return enter_settle(out);
        return hold(out, ParkOutcome::parked);
      }
      case ParkMode::settle: {
        settle_time_ += options_.period;
        inside_time_ = inside ? inside_time_ + options_.period : S(0);
        // Clearly off the line: no need to wait for a sharper estimate to go round again.
        const bool clearly_off = std::abs(e.y) > S(2) * options_.position_tolerance +
                                                     S(3) * std::sqrt(belief.covariance(1, 1));
        if (!sharp && !clearly_off && settle_time_ < options_.settle_timeout)
          return hold(out, ParkOutcome::converging);
        if (inside) {
          if (inside_time_ >= options_.hold_time) {
            mode_ = ParkMode::parked;
            return hold(out, ParkOutcome::parked);
          }
          return hold(out, ParkOutcome::converging);
        }
        const bool placed = std::abs(e.x) <= options_.position_tolerance &&
                            std::abs(e.y) <= options_.position_tolerance;
        if (placed) {
          mode_ = ParkMode::turn;
        } else if (std::abs(e.y) <= options_.position_tolerance) {
          mode_ = ParkMode::approach;  // only along the line: drive to the goal's x
        } else if (std::abs(e.y) <=
                       options_.position_tolerance +
                           options_.pass_confidence * std::sqrt(belief.covariance(1, 1)) &&
                   settle_time_ < options_.max_settle_time) {
          // Maybe inside: a pass costs more than waiting for the estimate to tell.
          return hold(out, ParkOutcome::converging);
        } else if (passes_ >= options_.max_passes) {
          mode_ = ParkMode::stalled;
          return hold(out, ParkOutcome::stalled);
        } else {
          ++passes_;
          reverse_to_ = reverse_target(e.y);
          mode_ = ParkMode::reverse;
        }
        out.passes = passes_;
        return hold(out, ParkOutcome::converging);
      }
      default: break;
    }
    return hold(out, ParkOutcome::converging);
  }

  /// Back to the start: the next step waits for an estimate; the passes are counted again.
  void reset() {
    mode_ = ParkMode::wait;
    resume_ = ParkMode::approach;
    passes_ = 0;
    started_ = false;
    settle_time_ = inside_time_ = S(0);
    previous_.setZero();
  }

  /// The wheels were stopped outside the law (a frame without dots): the next command starts from
  /// rest under the acceleration limit. The mode and the passes are kept.
  void wheels_stopped() { previous_.setZero(); }

  ParkMode mode() const { return mode_; }
  const Pose2<S>& goal() const { return goal_; }
  const ParkOptions<S>& options() const { return options_; }

 private:
  /// Each pass of length d along the line shrinks the offset by about e^(−k·d) going out and
  /// again coming back: the along position to back out to so that the offset comes under a
  /// third of the tolerance.
  S reverse_target(S lateral) const {
    const S shrink =
        std::log(std::max(std::abs(lateral) / (options_.position_tolerance / S(3)), S(1)));
    return -std::clamp(shrink / (S(2) * options_.line_gain), options_.min_reverse,
                       options_.max_reverse);
  }

  ParkCommand<S>& enter_settle(ParkCommand<S>& out) {
    mode_ = ParkMode::settle;
    settle_time_ = inside_time_ = S(0);
    return hold(out, ParkOutcome::converging);
  }

  /// Zero wheels, reached within the acceleration limit.
  ParkCommand<S>& hold(ParkCommand<S>& out, ParkOutcome outcome) {
    return drive(out, Vec2<S>::Zero(), outcome);
  }

  ParkCommand<S>& stop(ParkCommand<S>& out, Status why) {
    out.command = {WheelSpeeds<S>::Zero(), why, false};
    out.mode = mode_;
    out.outcome = ParkOutcome::pose_unreliable;
    previous_.setZero();
    return out;
  }

  /// (v, ω) → wheels, limited in speed and acceleration from the last command (curvature kept).
  ParkCommand<S>& drive(ParkCommand<S>& out, const Vec2<S>& vw, ParkOutcome outcome) {
    const WheelSpeeds<S> wanted = robot_.wheels_from_unicycle(vw(0), vw(1));
    const WheelSpeeds<S> limited = options_.limits.apply(wanted, previous_, options_.period);
    out.command = {limited, Status::ok, !(limited - wanted).isZero(S(0))};
    if (!limited.allFinite())
      out.command = {WheelSpeeds<S>::Zero(), Status::numerical_failure, false};
    previous_ = out.command.wheels;
    out.mode = mode_;
    out.outcome = outcome;
    out.passes = passes_;
    return out;
  }

  /// Follows the goal's line y = 0 towards along = `end`, forward or backward: the heading
  /// reference is −sign(v)·atan(k·y), narrowed so that every dot stays reference_margin inside
  /// the image's width.
  Vec2<S> along_line(const Pose2<S>& e, S end) const {
    const S to_go = end - e.x;
    const S speed = std::clamp(options_.max_speed * std::abs(to_go) / options_.slow_distance,
                               options_.creep_speed, options_.max_speed);
    const S direction = to_go >= S(0) ? S(1) : S(-1);
    S reference = -direction * std::atan(options_.line_gain * e.y);
    // Visibility: dot i at bearing φ_i from the camera centre is inside the margins when
    // φ_i − θ − azimuth lies in [−right_limit, left_limit].
    const S c = std::cos(e.theta), s = std::sin(e.theta);
    const Vec3<S>& t = mount_.translation;
    const S cx = e.x + c * t.x() - s * t.y(), cy = e.y + s * t.x() + c * t.y();
    S lo = -std::numeric_limits<S>::infinity(), hi = std::numeric_limits<S>::infinity();
    for (int i = 0; i < N; ++i) {
      const S phi = std::atan2(dots_(1, i) - cy, dots_(0, i) - cx) - axis_azimuth_;
      lo = std::max(lo, phi - left_limit_);
      hi = std::min(hi, phi + right_limit_);
    }
    reference = lo <= hi ? std::clamp(reference, lo, hi) : (lo + hi) / S(2);
    const S heading_error = wrap_angle<S>(reference - e.theta);
    const S w = std::clamp(options_.heading_gain * heading_error, -options_.max_turn_rate,
                           options_.max_turn_rate);
    // Turn before driving when the heading is far off.
    const S v = direction * speed * std::max(S(0), std::cos(heading_error));
    return {v, w};
  }

  /// Turns the dots' mean towards the image centre; backs off slowly when a dot is near the
  /// top or bottom (too close to the target).
  Vec2<S> centring(const Features<S, N>& uv) const {
    S mean_u = S(0), top = std::numeric_limits<S>::infinity();
    for (int i = 0; i < N; ++i) {
      mean_u += uv(2 * i) / S(N);
      top = std::min({top, uv(2 * i + 1), S(options_.image_height) - uv(2 * i + 1)});
    }
    const S bearing = std::atan((camera_.u0 - mean_u) / camera_.px);  // > 0: target to the left
    const S w = std::clamp(options_.heading_gain * bearing, -options_.max_turn_rate,
                           options_.max_turn_rate);
    const S v = top < options_.clear_margin ? -options_.creep_speed : S(0);
    return {v, w};
  }

  static bool valid_model(const Intrinsics<S>& camera, const Pose2<S>& goal) {
    return camera.valid() && std::isfinite(goal.x) && std::isfinite(goal.y) &&
           std::isfinite(goal.theta);
  }

  void set_model(const Intrinsics<S>& camera, const Pose2<S>& goal) {
    camera_ = camera;
    goal_ = goal;
    for (int i = 0; i < N; ++i) {
      const Pose2<S> d = relative_pose<S>(goal, {floor_points_(0, i), floor_points_(1, i), S(0)});
      dots_(0, i) = d.x;
      dots_(1, i) = d.y;
    }
    left_limit_ = std::atan((camera.u0 - options_.reference_margin) / camera.px);
    right_limit_ =
        std::atan((S(options_.image_width) - options_.reference_margin - camera.u0) / camera.px);
  }

  S border_distance(const Features<S, N>& uv) const {
    return ibvs::border_distance<S, N>(uv, options_.image_width, options_.image_height);
  }

  DiffDrive<S> robot_;
  CameraMount<S> mount_;
  Eigen::Matrix<S, 2, N> floor_points_;  ///< the dots' (x, y) in the layout's frame
  ParkOptions<S> options_;
  Intrinsics<S> camera_{};
  Pose2<S> goal_{};
  Status problem_ = Status::ok;
  Eigen::Matrix<S, 2, N> dots_;  ///< the dots' floor positions in the goal's frame
  S axis_azimuth_ = S(0);
  S left_limit_ = S(0), right_limit_ = S(0);
  ParkMode mode_ = ParkMode::wait;
  ParkMode resume_ = ParkMode::approach;
  int passes_ = 0;
  bool started_ = false;  ///< has left wait once
  S reverse_to_ = S(0);
  S settle_time_ = S(0), inside_time_ = S(0);
  WheelSpeeds<S> previous_ = WheelSpeeds<S>::Zero();
};

}  // namespace ibvs::park
