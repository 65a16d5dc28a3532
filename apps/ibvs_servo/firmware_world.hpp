// `ibvs_servo --serial avr`: the simulated world with the real motor controller. The ATmega8
// firmware runs cycle by cycle in simavr (firmware/sim/avr_board.hpp) on the far end of a
// pseudo-terminal: the servo side opens the slave like any UART, the bytes it writes reach the
// firmware's USART, the firmware's telemetry comes back, and the robot moves by the simulated
// motors that the firmware's PWM drives.
#pragma once

#include <chrono>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <ibvs/linux/pseudo_terminal.hpp>

#include "avr_board.hpp"
#include "firmware_robot.hpp"
#include "servo_config.hpp"

namespace ibvs::servo {

class FirmwareMotorLink {
 public:
  using ns = std::chrono::nanoseconds;

  FirmwareMotorLink() = default;
  FirmwareMotorLink(const FirmwareMotorLink&) = delete;
  FirmwareMotorLink& operator=(const FirmwareMotorLink&) = delete;

  /// Loads `elf` into a board at power-up and opens the terminal. False, with `why`, if either
  /// fails.
  [[nodiscard]] bool open(const ServoConfig& c, const std::string& elf, std::string& why) {
    try {
      board_.emplace(elf);
    } catch (const std::exception& e) {
      why = e.what();
      return false;
    }
    if (const hal::IoStatus s = pty_.open(); s != hal::IoStatus::ok) {
      why = std::string("cannot create the pseudo-terminal: ") + hal::to_string(s);
      return false;
    }
    robot_.emplace(*board_, c.robot, c.sim_start);
    return true;
  }

  const std::string& device() const { return pty_.slave_path(); }

  /// Hands the firmware what the servo side wrote since the last call, runs the board and the
  /// robot to `t`, and passes the firmware's telemetry back (dropped if the servo side's input
  /// is full).
  Pose2<double> pose_at(ns t) {
    board_->send_from(pty_.master());
    robot_->advance_to(t);
    const std::vector<std::uint8_t>& out = board_->sent_bytes();
    if (!out.empty()) {
      // What does not fit is dropped, as on a full line.
      (void)pty_.master().write(std::span<const std::uint8_t>(out), ns(0));
      board_->clear_sent_bytes();
    }
    return robot_->pose();
  }

  /// The motors' true speeds [rad/s].
  WheelSpeeds<double> wheel_speeds() const {
    return {board_->wheel_speed(firmware_sim::AvrBoard::right),
            board_->wheel_speed(firmware_sim::AvrBoard::left)};
  }

 private:
  linux_hal::PseudoTerminal pty_;
  std::optional<firmware_sim::AvrBoard> board_;
  std::optional<firmware_sim::FirmwareRobot> robot_;
};

}  // namespace ibvs::servo
