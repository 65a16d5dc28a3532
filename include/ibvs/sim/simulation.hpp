// The closed loop of the paper's §V-B: camera → IBVS law → motor controller → robot → camera,
// with the truth (what the world is) kept apart from the model (what the law is told).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "ibvs/camera.hpp"
#include "ibvs/ibvs_law.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/monitor.hpp"
#include "ibvs/law_type.hpp"
#include "ibvs/nodiscard.hpp"
#include "ibvs/park/parking.hpp"
#include "ibvs/sim/camera_sensor.hpp"
#include "ibvs/sim/depth_estimate.hpp"
#include "ibvs/sim/target.hpp"
#include "ibvs/sim/wheel_motors.hpp"
#include "ibvs/status.hpp"
#include "ibvs/twist.hpp"

namespace ibvs::sim {

/// A robot as one side of the simulation sees it: the true one moves the world, the assumed one
/// is what the law is configured with (Ĵ of §III, V̂_d^c of eq 37, Ŵ of eq 47).
template <class S> struct RobotModel {
  DiffDrive<S> drive{S(0.03), S(0.20)};  ///< r_w, L [m]
  CameraMount<S> mount = CameraMount<S>::forward_looking(Vec3<S>(S(0.1), S(0), S(0.2)));
  Intrinsics<S> intrinsics{S(600), S(600), S(320), S(240)};  ///< px, py, u0, v0 [pixel]
};

/// In park mode the parking law takes the target's layout from the simulated target.
using ibvs::LawType;

template <class S, int N> struct SimulationConfig {
  Target<S, N> target;
  RobotModel<S> truth{};    ///< the world: moves the robot, takes the images
  RobotModel<S> assumed{};  ///< the law's model: normalizes pixels (eq 47), builds Ĵ and V̂
  ImageSize image{};
  S pixel_noise = S(0);    ///< σ [pixel]
  std::uint32_t seed = 1;  ///< seeds the only random generator of a run
  S frame_rate = S(30);    ///< images (and control steps) per second [Hz]
  int substeps = 10;       ///< physics steps per frame (pose and motors)
  int delay_frames = 1;    ///< frames between an image and the wheels receiving its command (0..7)
  WheelMotorOptions<S> motors{};
  Pose2<S> start{};     ///< the robot's pose at t = 0 in F_w
  Pose2<S> goal{};      ///< where the desired image s* is taken (teach by showing)
  LawOptions<S> law{};  ///< law.period is set to 1/frame_rate
  MonitorOptions<S> monitor{};
  LawType law_type = LawType::ibvs;
  /// The parking law's options. Its period, image size and wheel limits are taken from
  /// frame_rate, image and law.limits; the layout is the target's; the model is `assumed`.
  park::ParkingConfig<S, N> parking{};
  DepthSource depth = DepthSource::apparent_size;  ///< the Z given to the current/mean models
  S duration = S(20);                              ///< [s]
};

/// The paper-like scenario (docs/results.md): four dots at the corners of a 0.2 m square on the
/// wall x = 1.1 m, centred at the camera's height (0.2 m). The goal (0, 0, 0) faces the wall
/// with the camera 1 m from it; the start is 1 m farther back, 0.25 m to the left, turned
/// 0.2 rad to the right.
template <class S> SimulationConfig<S, 4> paper_scenario() {
  SimulationConfig<S, 4> c;
  c.target = Target<S, 4>::four_dot_square(S(1.1), S(0.2), S(0.2));
  c.start = {S(-1), S(0.25), S(-0.2)};
  c.goal = {S(0), S(0), S(0)};
  c.law.gain = Gain<S>::constant(S(0.5));
  c.law.limits.max_speed = S(10);
  c.law.limits.max_acceleration = S(20);
  return c;
}

/// What became of a step's image.
enum class IBVS_NODISCARD_ENUM StepOutcome : std::uint8_t {
  commanded,    ///< all points seen, the law gave a command
  law_stopped,  ///< all points seen, the law refused them (see law_status) and stopped
  target_lost,  ///< a point is behind the camera or out of the image: no features, stop
};

constexpr const char* to_string(StepOutcome o) {
  switch (o) {
    case StepOutcome::commanded: return "commanded";
    case StepOutcome::law_stopped: return "law_stopped";
    case StepOutcome::target_lost: return "target_lost";
  }
  return "unknown";
}

/// One row of the run log, taken at the instant of the step's image.
template <class S, int N> struct StepRecord {
  long step = 0;
  S t = S(0);                                       ///< [s]
  Pose2<S> pose{};                                  ///< true pose (x, y, θ) in F_w
  S v = S(0), omega = S(0);                         ///< true robot velocities (from the wheels)
  WheelSpeeds<S> wheels = WheelSpeeds<S>::Zero();   ///< true (ω_r, ω_l) [rad/s]
  WheelSpeeds<S> command = WheelSpeeds<S>::Zero();  ///< the law's output at this step
  WheelSpeeds<S> applied = WheelSpeeds<S>::Zero();  ///< the command the motors follow now (delayed)
  Features<S, N> pixels = Features<S, N>::Constant(std::numeric_limits<S>::quiet_NaN());
  Features<S, N> s = Features<S, N>::Constant(std::numeric_limits<S>::quiet_NaN());  ///< eq 47
  Features<S, N> e = Features<S, N>::Constant(std::numeric_limits<S>::quiet_NaN());  ///< s − s*
  S error_norm = std::numeric_limits<S>::quiet_NaN();                                ///< ‖e‖
  S V = std::numeric_limits<S>::quiet_NaN();  ///< eᵀe, eq 38
  S V_rate = S(0);                            ///< V̇ over the last step (eq 39)
  StepOutcome outcome = StepOutcome::target_lost;
  Status law_status = Status::ok;
  bool limited = false;  ///< the law's wheel limits changed its command
  Convergence monitor = Convergence::converging;
  int visible = 0;
  S border = S(0);  ///< the smallest distance of a dot to the image's border [px]; < 0 outside
  park::ParkMode park_mode = park::ParkMode::wait;  ///< (parking law only)
  park::ParkOutcome park_outcome = park::ParkOutcome::pose_unreliable;
  int passes = 0;  ///< reverse passes so far
  Pose2<S> estimate{std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::quiet_NaN(),
                    std::numeric_limits<S>::quiet_NaN()};  ///< estimated pose in the goal frame
  S focal_scale = S(1);  ///< the parking law's focal lengths over the assumed ones
};

/// The whole closed loop. Construction does the one-off work (desired image, the law's constant
/// matrices); step() then allocates nothing, throws nothing and prints nothing.
template <class S, int N> class Simulation {
 public:
  static constexpr int max_delay = 7;

  explicit Simulation(const SimulationConfig<S, N>& config)
      : config_(config),
        sensor_(CameraSensorOptions<S>{config.truth.intrinsics, config.image, config.pixel_noise},
                config.seed),
        motors_(config.motors),
        monitor_(config.monitor),
        desired_frame_(sensor_.ideal(config.target, config.goal, config.truth.mount)),
        s_star_(config.assumed.intrinsics.template normalized_features<N>(desired_frame_.pixels)),
        law_(config.assumed.drive, config.assumed.mount, s_star_, desired_frame_.depths,
             with_period(config.law, config.frame_rate)),
        pose_(config.start) {
    if (!(config.frame_rate > S(0)) || !std::isfinite(config.frame_rate) || config.substeps < 1 ||
        config.delay_frames < 0 || config.delay_frames > max_delay || !(config.duration >= S(0)) ||
        !(config.pixel_noise >= S(0)) || !(config.motors.time_constant >= S(0)) ||
        !(config.motors.max_speed > S(0)) || !config.truth.drive.valid())
      problem_ = Status::invalid_configuration;
    else if (!desired_frame_.all_visible())
      problem_ = Status::feature_out_of_range;  // the goal does not see the whole target
    else
      problem_ = law_.configuration_problem();
    if (problem_ == Status::ok && config.law_type == LawType::park) set_up_parking();
    delay_line_.fill(WheelSpeeds<S>::Zero());
    total_steps_ = static_cast<long>(std::llround(config.duration * config.frame_rate));
  }

  /// ok, or why this simulation cannot run (then step() only stops the robot).
  Status configuration_problem() const { return problem_; }

  /// One frame: image at the current pose, the law's command, one frame period of motion.
  StepRecord<S, N> step() {
    const S dt = S(1) / config_.frame_rate;
    StepRecord<S, N> r;
    r.step = k_;
    r.t = S(k_) * dt;
    r.pose = pose_;
    r.wheels = motors_.speed();
    const Vec2<S> u = config_.truth.drive.unicycle_from_wheels(r.wheels);
    r.v = u(0);
    r.omega = u(1);

    const Frame<S, N> frame = sensor_.capture(config_.target, pose_, config_.truth.mount);
    r.visible = frame.visible;
    r.border = border_distance(frame);
    if (problem_ != Status::ok) {
      r.outcome = StepOutcome::law_stopped;
      r.law_status = problem_;
    } else if (parking_) {
      if (frame.all_visible()) record_features(r, frame.pixels);
      const auto p = parking_->step(frame.all_visible() ? &frame.pixels : nullptr);
      r.command = p.command().wheels;
      r.law_status = p.command().status;
      r.limited = p.command().limited;
      r.park_mode = p.park.mode;
      r.park_outcome = p.park.outcome;
      r.passes = p.park.passes;
      r.focal_scale = parking_->focal_scale().scale;
      if (p.belief.started) r.estimate = p.park.error;
      r.outcome = !frame.all_visible() ? StepOutcome::target_lost
                  : p.command().ok()   ? StepOutcome::commanded
                                       : StepOutcome::law_stopped;
    } else if (!frame.all_visible()) {
      law_.reset();  // the next good image starts from rest
      r.outcome = StepOutcome::target_lost;
    } else {
      record_features(r, frame.pixels);
      const Command<S> cmd = law_.step(r.s, depths_for(r.s, frame.depths));
      r.command = cmd.wheels;
      r.law_status = cmd.status;
      r.limited = cmd.limited;
      r.outcome = cmd.ok() ? StepOutcome::commanded : StepOutcome::law_stopped;
      monitor_.update(r.V, dt);
      r.V_rate = monitor_.rate();
    }
    r.monitor = monitor_.status();

    // One command in, the command of delay_frames ago out. The delay is clamped for indexing: an
    // out-of-range delay makes the configuration invalid, and its steps still must not index out.
    const int delay = std::clamp(config_.delay_frames, 0, max_delay);
    delay_line_[static_cast<std::size_t>(k_ % (max_delay + 1))] = r.command;
    r.applied =
        delay_line_[static_cast<std::size_t>((k_ - delay + (max_delay + 1)) % (max_delay + 1))];
    if (k_ < delay) r.applied.setZero();

    const S h = dt / S(config_.substeps);
    for (int i = 0; i < config_.substeps; ++i) {
      const WheelSpeeds<S> mean = motors_.advance(r.applied, h);
      const Vec2<S> vu = config_.truth.drive.unicycle_from_wheels(mean);
      pose_ = odometry_step<S>(pose_, vu(0), vu(1), h);
    }
    ++k_;
    return r;
  }

  /// Moves the robot to `pose` at rest (a kidnapped robot, or a test that needs the target out
  /// of view); the law, the monitor and the delay line keep their state.
  void place(const Pose2<S>& pose) { pose_ = pose; }

  bool finished() const { return k_ >= total_steps_; }
  long total_steps() const { return total_steps_; }
  const Pose2<S>& pose() const { return pose_; }  ///< true pose now (after the last step's motion)
  const Features<S, N>& desired_features() const { return s_star_; }
  const Features<S, N>& desired_pixels() const { return desired_frame_.pixels; }
  const Depths<S, N>& desired_depths() const { return desired_frame_.depths; }
  const IbvsLaw<S, N>& law() const { return law_; }
  const LyapunovMonitor<S>& monitor() const { return monitor_; }
  const WheelMotors<S>& motors() const { return motors_; }
  const SimulationConfig<S, N>& config() const { return config_; }

 private:
  static LawOptions<S> with_period(LawOptions<S> o, S frame_rate) {
    o.period = S(1) / frame_rate;
    return o;
  }

  void set_up_parking() {
    park::ParkingConfig<S, N> p = config_.parking;
    p.layout.points = config_.target.points;
    p.robot = config_.assumed.drive;
    p.mount = config_.assumed.mount;
    p.camera = config_.assumed.intrinsics;
    p.law.period = S(1) / config_.frame_rate;
    p.law.limits = config_.law.limits;
    p.law.image_width = config_.image.width;
    p.law.image_height = config_.image.height;
    p.command_delay_frames = config_.delay_frames;
    // The estimator is told the noise it will see (a robot builder sets the detector's).
    p.pose.pixel_sigma = std::max(config_.pixel_noise, S(0.05));
    parking_.emplace(p, desired_frame_.pixels);
    problem_ = parking_->configuration_problem();
  }

  /// How far inside the image the nearest dot is [px]: negative outside, −∞ behind the camera.
  S border_distance(const Frame<S, N>& f) const {
    if (!(f.depths.array() > S(0)).all()) return -std::numeric_limits<S>::infinity();
    return ibvs::border_distance<S, N>(f.pixels, config_.image.width, config_.image.height);
  }

  /// The image's features in the record: pixels, ŝ (eq 47), e = ŝ − ŝ*, ‖e‖ and V (eq 38).
  void record_features(StepRecord<S, N>& r, const Features<S, N>& pixels) const {
    r.pixels = pixels;
    r.s = config_.assumed.intrinsics.template normalized_features<N>(pixels);
    r.e = r.s - s_star_;
    r.error_norm = r.e.norm();
    r.V = r.e.squaredNorm();
  }

  Depths<S, N> depths_for(const Features<S, N>& s, const Depths<S, N>& true_depths) const {
    switch (config_.depth) {
      case DepthSource::true_depth: return true_depths;
      case DepthSource::desired: return desired_frame_.depths;
      case DepthSource::apparent_size: break;
    }
    return apparent_size_depths<S, N>(s, s_star_, desired_frame_.depths);
  }

  SimulationConfig<S, N> config_;
  CameraSensor<S, N> sensor_;
  WheelMotors<S> motors_;
  LyapunovMonitor<S> monitor_;
  Frame<S, N> desired_frame_;
  Features<S, N> s_star_;
  IbvsLaw<S, N> law_;
  std::optional<park::Parking<S, N>> parking_;
  Pose2<S> pose_;
  std::array<WheelSpeeds<S>, max_delay + 1> delay_line_{};
  Status problem_ = Status::ok;
  long k_ = 0;
  long total_steps_ = 0;
};

template <int N> using Simulationf = Simulation<float, N>;
template <int N> using Simulationd = Simulation<double, N>;

}  // namespace ibvs::sim
