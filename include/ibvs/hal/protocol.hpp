// The wheel-command wire protocol between the servo computer and the motor controller
// (specified byte by byte in docs/protocol.md). Encoder and decoder allocate nothing and never
// throw; the decoder is a streaming state machine that finds frames in any byte stream.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "ibvs/types.hpp"

namespace ibvs::hal::protocol {

// Frame: A5 5A | type | length=6 | sequence | flags | right (i16 LE) | left (i16 LE) | CRC (u16 LE)
inline constexpr std::uint8_t start_byte_0 = 0xA5;
inline constexpr std::uint8_t start_byte_1 = 0x5A;
inline constexpr std::size_t header_size = 4;   ///< start bytes, type, length
inline constexpr std::size_t payload_size = 6;  ///< sequence, flags, right, left
inline constexpr std::size_t crc_size = 2;
inline constexpr std::size_t frame_size = header_size + payload_size + crc_size;  // 12

using FrameBytes = std::array<std::uint8_t, frame_size>;

enum class FrameType : std::uint8_t {
  wheel_command = 0x01,  ///< servo computer → motor controller: wanted wheel speeds
  telemetry = 0x02,      ///< motor controller → servo computer: measured wheel speeds
};

/// Flag bits. Bits not listed must be zero.
namespace flag {
inline constexpr std::uint8_t stop = 0x01;     ///< wheel_command: stop now (speeds must be 0)
inline constexpr std::uint8_t stopped = 0x01;  ///< telemetry: a stop command holds the wheels
inline constexpr std::uint8_t watchdog_tripped =
    0x02;  ///< telemetry: the watchdog stopped the wheels
inline constexpr std::uint8_t command_mask = stop;
inline constexpr std::uint8_t telemetry_mask = stopped | watchdog_tripped;
}  // namespace flag

/// Speeds are signed 16-bit counts of milliradians per second: ±32.767 rad/s in steps of
/// 0.001 rad/s. The count −32768 (0x8000) is not a speed and is rejected.
inline constexpr std::int16_t max_raw_speed = 32767;
inline constexpr int counts_per_rad_s = 1000;

/// A frame's fields with speeds as raw counts.
struct Frame {
  FrameType type = FrameType::wheel_command;
  std::uint8_t sequence = 0;
  std::uint8_t flags = 0;
  std::int16_t right = 0;  ///< ω_r [mrad/s]
  std::int16_t left = 0;   ///< ω_l [mrad/s]

  friend constexpr bool operator==(const Frame&, const Frame&) = default;
};

/// Why a frame was refused (by encode() or by the decoder).
enum class FrameCheck : std::uint8_t {
  ok,
  unknown_type,  ///< type byte is neither wheel_command nor telemetry
  bad_length,    ///< length byte is not payload_size
  bad_crc,       ///< the CRC does not match the bytes
  out_of_range,  ///< a speed is −32768 or beyond the receiver's limit, or not finite
  bad_flags,     ///< a reserved flag bit is set, or stop comes with a non-zero speed
};

constexpr const char* to_string(FrameCheck c) {
  switch (c) {
    case FrameCheck::ok: return "ok";
    case FrameCheck::unknown_type: return "unknown_type";
    case FrameCheck::bad_length: return "bad_length";
    case FrameCheck::bad_crc: return "bad_crc";
    case FrameCheck::out_of_range: return "out_of_range";
    case FrameCheck::bad_flags: return "bad_flags";
  }
  return "unknown";
}

/// CRC-16/CCITT-FALSE (a.k.a. CRC-16/IBM-3740): polynomial 0x1021, initial value 0xFFFF, no bit
/// reflection, no final XOR. check("123456789") = 0x29B1.
constexpr std::uint16_t crc16(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (std::uint16_t(b) << 8));
    for (int bit = 0; bit < 8; ++bit)
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}

constexpr bool known_type(std::uint8_t type) {
  return type == std::uint8_t(FrameType::wheel_command) ||
         type == std::uint8_t(FrameType::telemetry);
}

/// Checks the fields of a frame; |speed| above max_abs (in counts) is out of range.
constexpr FrameCheck check_fields(const Frame& f, std::int16_t max_abs = max_raw_speed) {
  if (!known_type(std::uint8_t(f.type))) return FrameCheck::unknown_type;
  const std::uint8_t mask =
      f.type == FrameType::wheel_command ? flag::command_mask : flag::telemetry_mask;
  if ((f.flags & ~mask) != 0) return FrameCheck::bad_flags;
  const int limit = max_abs < 0 ? 0 : max_abs;
  if (f.right < -limit || f.right > limit || f.left < -limit || f.left > limit)
    return FrameCheck::out_of_range;
  if (f.type == FrameType::wheel_command && (f.flags & flag::stop) && (f.right != 0 || f.left != 0))
    return FrameCheck::bad_flags;
  return FrameCheck::ok;
}

/// Writes the 12 bytes of `f` into `out`, or leaves `out` untouched and says why not.
constexpr FrameCheck encode(const Frame& f, std::span<std::uint8_t, frame_size> out) {
  if (const FrameCheck c = check_fields(f); c != FrameCheck::ok) return c;
  const auto r = static_cast<std::uint16_t>(f.right);
  const auto l = static_cast<std::uint16_t>(f.left);
  out[0] = start_byte_0;
  out[1] = start_byte_1;
  out[2] = std::uint8_t(f.type);
  out[3] = std::uint8_t(payload_size);
  out[4] = f.sequence;
  out[5] = f.flags;
  out[6] = std::uint8_t(r & 0xFF);
  out[7] = std::uint8_t(r >> 8);
  out[8] = std::uint8_t(l & 0xFF);
  out[9] = std::uint8_t(l >> 8);
  const std::uint16_t crc =
      crc16(std::span<const std::uint8_t>(out.data() + 2, header_size - 2 + payload_size));
  out[10] = std::uint8_t(crc & 0xFF);
  out[11] = std::uint8_t(crc >> 8);
  return FrameCheck::ok;
}

/// rad/s → counts, rounded to nearest. False (and `raw` untouched) for NaN, ±∞ and speeds that
/// round beyond ±32767 counts.
template <class S> bool to_counts(S speed, std::int16_t& raw) {
  const S scaled = speed * S(counts_per_rad_s);
  if (!(std::abs(scaled) < S(max_raw_speed) + S(0.5))) return false;  // NaN fails too
  raw = static_cast<std::int16_t>(std::lround(scaled));
  return true;
}

/// counts → rad/s.
template <class S> S from_counts(std::int16_t raw) { return S(raw) / S(counts_per_rad_s); }

/// Encodes a wheel command (ω_r, ω_l) [rad/s]. On out_of_range nothing is written: the caller
/// sends encode_stop() instead.
template <class S> FrameCheck encode_wheel_command(std::uint8_t sequence,
                                                   const WheelSpeeds<S>& speeds,
                                                   std::span<std::uint8_t, frame_size> out) {
  Frame f{FrameType::wheel_command, sequence, 0, 0, 0};
  if (!to_counts(speeds(0), f.right) || !to_counts(speeds(1), f.left))
    return FrameCheck::out_of_range;
  return encode(f, out);
}

/// Encodes the stop command: stop flag, both speeds zero.
constexpr void encode_stop(std::uint8_t sequence, std::span<std::uint8_t, frame_size> out) {
  encode(Frame{FrameType::wheel_command, sequence, flag::stop, 0, 0}, out);
}

/// Counts of what the decoder saw.
struct DecoderStats {
  std::uint32_t frames = 0;         ///< frames accepted
  std::uint32_t garbage_bytes = 0;  ///< bytes skipped while looking for a start
  std::uint32_t unknown_type = 0;
  std::uint32_t bad_length = 0;
  std::uint32_t bad_crc = 0;
  std::uint32_t out_of_range = 0;
  std::uint32_t bad_flags = 0;

  std::uint32_t rejected() const {
    return unknown_type + bad_length + bad_crc + out_of_range + bad_flags;
  }
};

/// Finds frames in a byte stream, one byte at a time. Holds at most one frame's bytes. After a
/// refused candidate it drops only that candidate's first byte and rescans the rest, so a real
/// frame that started inside garbage or inside a damaged frame is still found.
class Decoder {
 public:
  /// max_abs_speed: largest |speed| in counts this receiver accepts (its motors' limit);
  /// clamped to [0, 32767].
  constexpr explicit Decoder(std::int16_t max_abs_speed = max_raw_speed)
      : max_abs_(max_abs_speed < 0 ? std::int16_t(0) : max_abs_speed) {}

  /// Feeds one byte. Returns true when it completed a valid frame, which is then in `out`.
  /// At most one frame completes per byte.
  constexpr bool push(std::uint8_t byte, Frame& out) {
    buffer_[count_++] = byte;
    for (;;) {
      if (count_ == 0) return false;
      if (buffer_[0] != start_byte_0) {
        ++stats_.garbage_bytes;
        drop_first();
        continue;
      }
      if (count_ < 2) return false;
      if (buffer_[1] != start_byte_1) {
        ++stats_.garbage_bytes;
        drop_first();
        continue;
      }
      if (count_ < 3) return false;
      if (!known_type(buffer_[2])) {
        ++stats_.unknown_type;
        last_ = FrameCheck::unknown_type;
        drop_first();
        continue;
      }
      if (count_ < 4) return false;
      if (buffer_[3] != payload_size) {
        ++stats_.bad_length;
        last_ = FrameCheck::bad_length;
        drop_first();
        continue;
      }
      if (count_ < frame_size) return false;
      const std::uint16_t crc =
          crc16(std::span<const std::uint8_t>(buffer_.data() + 2, header_size - 2 + payload_size));
      if (buffer_[10] != std::uint8_t(crc & 0xFF) || buffer_[11] != std::uint8_t(crc >> 8)) {
        ++stats_.bad_crc;
        last_ = FrameCheck::bad_crc;
        drop_first();
        continue;
      }
      const Frame f{FrameType(buffer_[2]), buffer_[4], buffer_[5],
                    static_cast<std::int16_t>(std::uint16_t(buffer_[6] | (buffer_[7] << 8))),
                    static_cast<std::int16_t>(std::uint16_t(buffer_[8] | (buffer_[9] << 8)))};
      count_ = 0;  // the bytes are authentic (CRC): a refused frame is dropped whole
      const FrameCheck c = check_fields(f, max_abs_);
      if (c == FrameCheck::out_of_range) {
        ++stats_.out_of_range;
        last_ = c;
        return false;
      }
      if (c != FrameCheck::ok) {
        ++stats_.bad_flags;
        last_ = c;
        return false;
      }
      ++stats_.frames;
      out = f;
      return true;
    }
  }

  /// Forgets a partly received frame (e.g. after a long silence on the line).
  constexpr void reset() { count_ = 0; }

  constexpr const DecoderStats& stats() const { return stats_; }
  /// Why the most recent candidate was refused (ok if none was).
  constexpr FrameCheck last_rejection() const { return last_; }
  /// Bytes held of a frame not yet complete.
  constexpr std::size_t pending() const { return count_; }

 private:
  constexpr void drop_first() {
    for (std::size_t i = 1; i < count_; ++i) buffer_[i - 1] = buffer_[i];
    --count_;
  }

  std::array<std::uint8_t, frame_size> buffer_{};
  std::size_t count_ = 0;
  std::int16_t max_abs_;
  FrameCheck last_ = FrameCheck::ok;
  DecoderStats stats_{};
};

}  // namespace ibvs::hal::protocol
