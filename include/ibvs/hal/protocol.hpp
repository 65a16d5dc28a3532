// The wheel-command wire protocol between the servo computer and the motor controller
// (specified byte by byte in docs/protocol.md). Encoder and decoder allocate nothing and never
// throw; the decoder is a streaming state machine that finds frames in any byte stream. The
// bytes, the CRC and the decoder come from protocol_core.h, which the ATmega8 firmware compiles
// too; this header gives them C++ types.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "ibvs/hal/protocol_core.h"
#include "ibvs/nodiscard.hpp"
#include "ibvs/types.hpp"

namespace ibvs::hal::protocol {

// Frame: A5 5A | type | length=6 | sequence | flags | right (i16 LE) | left (i16 LE) | CRC (u16 LE)
inline constexpr std::uint8_t start_byte_0 = IBVS_WIRE_START_0;
inline constexpr std::uint8_t start_byte_1 = IBVS_WIRE_START_1;
inline constexpr std::size_t header_size = IBVS_WIRE_HEADER_SIZE;    ///< start bytes, type, length
inline constexpr std::size_t payload_size = IBVS_WIRE_PAYLOAD_SIZE;  ///< sequence, flags, speeds
inline constexpr std::size_t crc_size = IBVS_WIRE_CRC_SIZE;
inline constexpr std::size_t frame_size = IBVS_WIRE_FRAME_SIZE;  // 12
static_assert(frame_size == header_size + payload_size + crc_size);

using FrameBytes = std::array<std::uint8_t, frame_size>;

enum class FrameType : std::uint8_t {
  wheel_command = IBVS_WIRE_TYPE_WHEEL_COMMAND,  ///< servo computer → motor controller
  telemetry = IBVS_WIRE_TYPE_TELEMETRY,          ///< motor controller → servo computer
};

/// Flag bits. Bits not listed must be zero.
namespace flag {
inline constexpr std::uint8_t stop = IBVS_WIRE_FLAG_STOP;  ///< wheel_command: stop now (speeds 0)
inline constexpr std::uint8_t stopped = IBVS_WIRE_FLAG_STOPPED;  ///< telemetry: stop holds wheels
inline constexpr std::uint8_t watchdog_tripped =
    IBVS_WIRE_FLAG_WATCHDOG_TRIPPED;  ///< telemetry: the watchdog stopped the wheels
inline constexpr std::uint8_t command_mask = IBVS_WIRE_COMMAND_FLAGS;
inline constexpr std::uint8_t telemetry_mask = IBVS_WIRE_TELEMETRY_FLAGS;
}  // namespace flag

/// Speeds are signed 16-bit counts of milliradians per second: ±32.767 rad/s in steps of
/// 0.001 rad/s. The count −32768 (0x8000) is not a speed and is rejected.
inline constexpr std::int16_t max_raw_speed = IBVS_WIRE_MAX_COUNT;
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
enum class IBVS_NODISCARD_ENUM FrameCheck : std::uint8_t {
  ok = IBVS_WIRE_OK,
  unknown_type = IBVS_WIRE_UNKNOWN_TYPE,  ///< type byte is neither wheel_command nor telemetry
  bad_length = IBVS_WIRE_BAD_LENGTH,      ///< length byte is not payload_size
  bad_crc = IBVS_WIRE_BAD_CRC,            ///< the CRC does not match the bytes
  out_of_range = IBVS_WIRE_OUT_OF_RANGE,  ///< a speed is −32768 or beyond the limit, or not finite
  bad_flags = IBVS_WIRE_BAD_FLAGS,  ///< a reserved flag bit is set, or stop with a non-zero speed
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
  std::uint16_t crc = IBVS_WIRE_CRC_INITIAL;
  for (const std::uint8_t b : bytes) crc = ibvs_wire_crc16_update(crc, b);
  return crc;
}

constexpr bool known_type(std::uint8_t type) { return ibvs_wire_known_type(type) != 0; }

namespace detail {
constexpr ibvs_wire_frame to_wire(const Frame& f) {
  return {std::uint8_t(f.type), f.sequence, f.flags, f.right, f.left};
}
constexpr Frame from_wire(const ibvs_wire_frame& f) {
  return {FrameType(f.type), f.sequence, f.flags, f.right, f.left};
}
}  // namespace detail

/// Checks the fields of a frame; |speed| above max_abs (in counts) is out of range.
constexpr FrameCheck check_fields(const Frame& f, std::int16_t max_abs = max_raw_speed) {
  const ibvs_wire_frame w = detail::to_wire(f);
  return FrameCheck(ibvs_wire_check_fields(&w, max_abs));
}

/// Writes the 12 bytes of `f` into `out`, or leaves `out` untouched and says why not.
constexpr FrameCheck encode(const Frame& f, std::span<std::uint8_t, frame_size> out) {
  const ibvs_wire_frame w = detail::to_wire(f);
  return FrameCheck(ibvs_wire_encode(&w, out.data()));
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
  (void)encode(Frame{FrameType::wheel_command, sequence, flag::stop, 0, 0}, out);  // always valid
}

/// Counts of what the decoder saw (frames, garbage_bytes, unknown_type, bad_length, bad_crc,
/// out_of_range, bad_flags).
struct DecoderStats : ibvs_wire_stats {
  constexpr DecoderStats() : ibvs_wire_stats{} {}
  constexpr std::uint32_t rejected() const {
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
  constexpr explicit Decoder(std::int16_t max_abs_speed = max_raw_speed) {
    ibvs_wire_decoder_init(&state_, max_abs_speed);
  }

  /// Feeds one byte. Returns true when it completed a valid frame, which is then in `out`.
  /// At most one frame completes per byte.
  [[nodiscard]] constexpr bool push(std::uint8_t byte, Frame& out) {
    ibvs_wire_frame f{};
    if (!ibvs_wire_decoder_push(&state_, &stats_, byte, &f)) return false;
    out = detail::from_wire(f);
    return true;
  }

  /// Forgets a partly received frame (e.g. after a long silence on the line).
  constexpr void reset() { state_.count = 0; }

  constexpr const DecoderStats& stats() const { return stats_; }
  /// Why the most recent candidate was refused (ok if none was).
  constexpr FrameCheck last_rejection() const { return FrameCheck(state_.last); }
  /// Bytes held of a frame not yet complete.
  constexpr std::size_t pending() const { return state_.count; }

 private:
  ibvs_wire_decoder state_{};
  DecoderStats stats_{};
};

}  // namespace ibvs::hal::protocol
