// What a hardware call did. Errors are values: every backend call returns one of these, none
// throws, so the control loop can stop the robot and say why.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ibvs/nodiscard.hpp"

namespace ibvs::hal {

enum class IBVS_NODISCARD_ENUM IoStatus : std::uint8_t {
  ok,                     ///< done
  timeout,                ///< nothing (or not everything) happened before the deadline
  no_such_device,         ///< the path does not exist (ENOENT)
  permission_denied,      ///< EACCES / EPERM: e.g. the user is not in group dialout / video
  busy,                   ///< another process holds the device (EBUSY, or its exclusive lock)
  not_a_device,           ///< the path exists but is not a character device (a regular file, ...)
  not_a_tty,              ///< a character device that is not a terminal (no termios)
  not_a_capture_device,   ///< a character device that is not a V4L2 video capture device
  no_streaming,           ///< a V4L2 capture device without streaming (mmap) I/O
  format_not_supported,   ///< the camera offers neither GREY nor YUYV at the asked size
  unsupported_baud_rate,  ///< the baud rate has no termios constant
  disconnected,           ///< the device went away: unplugged (ENODEV), hung up, or the far end
                          ///< of a pseudo-terminal closed (EIO)
  not_open,               ///< the object holds no open device
  invalid_argument,       ///< a value the call cannot represent (e.g. a NaN wheel speed)
  io_error,               ///< any other operating-system error
};

constexpr const char* to_string(IoStatus s) {
  switch (s) {
    case IoStatus::ok: return "ok";
    case IoStatus::timeout: return "timeout";
    case IoStatus::no_such_device: return "no_such_device";
    case IoStatus::permission_denied: return "permission_denied";
    case IoStatus::busy: return "busy";
    case IoStatus::not_a_device: return "not_a_device";
    case IoStatus::not_a_tty: return "not_a_tty";
    case IoStatus::not_a_capture_device: return "not_a_capture_device";
    case IoStatus::no_streaming: return "no_streaming";
    case IoStatus::format_not_supported: return "format_not_supported";
    case IoStatus::unsupported_baud_rate: return "unsupported_baud_rate";
    case IoStatus::disconnected: return "disconnected";
    case IoStatus::not_open: return "not_open";
    case IoStatus::invalid_argument: return "invalid_argument";
    case IoStatus::io_error: return "io_error";
  }
  return "unknown";
}

/// A status and how many bytes moved before it happened (a partial transfer before a timeout
/// or a hang-up still reports the bytes that went through).
struct [[nodiscard]] IoResult {
  IoStatus status = IoStatus::ok;
  std::size_t bytes = 0;

  constexpr bool ok() const { return status == IoStatus::ok; }
};

}  // namespace ibvs::hal
