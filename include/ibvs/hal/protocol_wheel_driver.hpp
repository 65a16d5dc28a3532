// The wheel driver of a real robot: wheel speeds → protocol frames → a serial port. Reads the
// motor controller's telemetry frames from the same port.
#pragma once

#include <array>
#include <chrono>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>

#include "ibvs/hal/io_status.hpp"
#include "ibvs/hal/protocol.hpp"
#include "ibvs/hal/serial_port.hpp"
#include "ibvs/types.hpp"

namespace ibvs::hal {

/// What the motor controller reports in a telemetry frame.
template <class S> struct Telemetry {
  std::uint8_t sequence = 0;  ///< sequence number of the last command it accepted
  WheelSpeeds<S> measured = WheelSpeeds<S>::Zero();  ///< (ω_r, ω_l) from the encoders [rad/s]
  bool stopped = false;                              ///< a stop command holds the wheels
  bool watchdog_tripped = false;  ///< no valid command within the watchdog time: wheels stopped
};

/// Satisfies WheelDriver. Each send() or stop() writes one frame with the next sequence number.
/// A speed the protocol cannot carry (NaN, ±∞, |ω| > 32.767 rad/s) is never sent: the driver
/// sends a stop frame instead and returns IoStatus::invalid_argument (or the link's error).
///
/// A port that tells what is still unsent (pending_output(), discard_output(): UartPort) never
/// holds more than the newest frame: a whole earlier frame still waiting is stale and is thrown
/// away, so a stop is never queued behind old commands. When that happened max_undrained times in
/// a row, the peer has stopped reading: the frame is still written, and timeout is returned.
template <class S, SerialPort Port> class ProtocolWheelDriver {
 public:
  using Scalar = S;

  explicit ProtocolWheelDriver(
      Port& port, std::chrono::nanoseconds write_timeout = std::chrono::milliseconds(20))
      : port_(&port), write_timeout_(write_timeout) {}

  IoStatus send(const WheelSpeeds<S>& speeds) {
    protocol::FrameBytes bytes{};
    if (protocol::encode_wheel_command(sequence_, speeds, bytes) != protocol::FrameCheck::ok) {
      const IoStatus s = stop();
      return s == IoStatus::ok ? IoStatus::invalid_argument : s;
    }
    return write(bytes);
  }

  IoStatus stop() {
    protocol::FrameBytes bytes{};
    protocol::encode_stop(sequence_, bytes);
    return write(bytes);
  }

  /// Reads for at most `timeout` until a telemetry frame arrives; ok with `out` filled, timeout
  /// if none came, or the port's error. Bytes of a frame not yet complete are kept for the next
  /// call.
  IoStatus receive_telemetry(std::chrono::nanoseconds timeout, Telemetry<S>& out) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      std::array<std::uint8_t, 64> chunk{};
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
          deadline - std::chrono::steady_clock::now());
      const IoResult r = port_->read(chunk, left.count() > 0 ? left : std::chrono::nanoseconds(0));
      if (r.status != IoStatus::ok) return r.status;
      bool got = false;
      for (std::size_t i = 0; i < r.bytes; ++i) {
        protocol::Frame f;
        if (decoder_.push(chunk[i], f) && f.type == protocol::FrameType::telemetry) {
          out.sequence = f.sequence;
          out.measured =
              WheelSpeeds<S>(protocol::from_counts<S>(f.right), protocol::from_counts<S>(f.left));
          out.stopped = (f.flags & protocol::flag::stopped) != 0;
          out.watchdog_tripped = (f.flags & protocol::flag::watchdog_tripped) != 0;
          got = true;
        }
      }
      if (got) return IoStatus::ok;
      if (std::chrono::steady_clock::now() >= deadline) return IoStatus::timeout;
    }
  }

  /// The sequence number the next frame will carry.
  std::uint8_t next_sequence() const { return sequence_; }
  /// Frames thrown away unsent because a newer one replaced them.
  std::uint32_t stale_frames() const { return stale_frames_; }
  static constexpr int max_undrained = 10;  ///< frames in a row: a third of a second at 30 fps
  const protocol::DecoderStats& telemetry_stats() const { return decoder_.stats(); }

 private:
  IoStatus write(const protocol::FrameBytes& bytes) {
    ++sequence_;  // wraps 255 → 0
    bool peer_stalled = false;
    if constexpr (requires(Port & p) {
                    { p.pending_output() } -> std::convertible_to<std::size_t>;
                    p.discard_output();
                  }) {
      if (port_->pending_output() >= protocol::frame_size) {
        port_->discard_output();
        ++stale_frames_;
        peer_stalled = ++undrained_ >= max_undrained;
      } else {
        undrained_ = 0;
      }
    }
    const IoStatus s = port_->write(std::span<const std::uint8_t>(bytes), write_timeout_).status;
    return s == IoStatus::ok && peer_stalled ? IoStatus::timeout : s;
  }

  Port* port_;
  std::chrono::nanoseconds write_timeout_;
  std::uint8_t sequence_ = 0;
  std::uint32_t stale_frames_ = 0;
  int undrained_ = 0;
  protocol::Decoder decoder_{};
};

using Telemetryf = Telemetry<float>;
using Telemetryd = Telemetry<double>;
template <class Port> using ProtocolWheelDriverf = ProtocolWheelDriver<float, Port>;
template <class Port> using ProtocolWheelDriverd = ProtocolWheelDriver<double, Port>;

}  // namespace ibvs::hal
