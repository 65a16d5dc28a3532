// A differential-drive robot whose wheels are the simulated board's (avr_board.hpp): the
// firmware's PWM drives the motor models, and the robot moves by their angles, in exact arcs
// between 1 ms samples (eq 11-13).
#pragma once

#include <algorithm>
#include <chrono>

#include <ibvs/kinematics.hpp>

#include "avr_board.hpp"

namespace ibvs::firmware_sim {

class FirmwareRobot {
 public:
  using ns = std::chrono::nanoseconds;

  FirmwareRobot(AvrBoard& board, const DiffDrive<double>& robot, const Pose2<double>& start)
      : board_(&board), robot_(robot), pose_(start) {}

  /// Runs the board, and moves the robot, from the last time to `t` (this robot's clock starts
  /// at 0 when it is made).
  const Pose2<double>& advance_to(ns t) {
    while (time_ < t) {
      const ns h = std::min<ns>(std::chrono::milliseconds(1), t - time_);
      const double dt = std::chrono::duration<double>(h).count();
      const double r0 = board_->wheel_angle(AvrBoard::right);
      const double l0 = board_->wheel_angle(AvrBoard::left);
      board_->run_for(dt);
      const WheelSpeeds<double> mean((board_->wheel_angle(AvrBoard::right) - r0) / dt,
                                     (board_->wheel_angle(AvrBoard::left) - l0) / dt);
      const Vec2<double> u = robot_.unicycle_from_wheels(mean);  // eq 5, 8
      pose_ = odometry_step(pose_, u(0), u(1), dt);
      time_ += h;
    }
    return pose_;
  }

  const Pose2<double>& pose() const { return pose_; }
  AvrBoard& board() { return *board_; }
  const AvrBoard& board() const { return *board_; }

 private:
  AvrBoard* board_;
  DiffDrive<double> robot_;
  Pose2<double> pose_;
  ns time_{0};
};

}  // namespace ibvs::firmware_sim
