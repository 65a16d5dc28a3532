// A byte stream with deadlines: the UART to the motor controller, or anything that acts like one.
#pragma once

#include <chrono>
#include <concepts>
#include <cstdint>
#include <span>

#include "ibvs/hal/io_status.hpp"

namespace ibvs::hal {

/// A serial port.
/// - write(bytes, timeout): writes all bytes, or stops at the deadline with IoStatus::timeout
///   and the count that went out.
/// - read(buffer, timeout): waits at most `timeout` for at least one byte, then returns what is
///   there (up to buffer.size()) with IoStatus::ok; IoStatus::timeout with 0 bytes if none came.
///   A zero timeout polls.
/// Either returns IoStatus::disconnected when the device or the far end went away.
/// Implementations: linux::UartPort (termios), linux::FdPort (e.g. a pty master).
template <class P>
concept SerialPort = requires(P& port, std::span<const std::uint8_t> out,
                              std::span<std::uint8_t> in, std::chrono::nanoseconds timeout) {
  { port.write(out, timeout) } -> std::same_as<IoResult>;
  { port.read(in, timeout) } -> std::same_as<IoResult>;
};

}  // namespace ibvs::hal
