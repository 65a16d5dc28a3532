// The ATmega8 firmware against docs/protocol.md's "What the motor controller must do", run
// cycle by cycle in simavr (avr_board.hpp): the bytes on its UART are the library's own.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "avr_board.hpp"
#include "ibvs/hal/protocol.hpp"

namespace {

namespace p = ibvs::hal::protocol;
using ibvs::firmware_sim::AvrBoard;

constexpr double loop_period = 0.010;  // firmware/board.h: LOOP_TICKS at 1 kHz
constexpr double command_period = 0.033;
constexpr double top_speed = 20.0;  // MAX_WHEEL_MRAD [rad/s]

/// Sends (right, left) [mrad/s] every camera frame for `seconds`, as ibvs_servo does.
std::uint8_t drive(AvrBoard& board, double seconds, std::int16_t right, std::int16_t left,
                   std::uint8_t sequence = 0) {
  const double end = board.time() + seconds;
  while (board.time() < end) {
    board.send_command(sequence++, right, left);
    board.run_for(std::min(command_period, end - board.time()));
  }
  return sequence;
}

/// The wheels' angles [rad] as the motor model's encoders count them (two quadrature steps per
/// channel-A edge).
std::array<double, 2> encoder_angles(const AvrBoard& board) {
  const double per_step = std::numbers::pi / ibvs::firmware_sim::MotorModel{}.edges_per_rev;
  return {double(board.encoder_position(AvrBoard::right)) * per_step,
          double(board.encoder_position(AvrBoard::left)) * per_step};
}

/// The wheels' mean speeds [rad/s] since `start` (encoder_angles then) over `seconds`.
std::array<double, 2> mean_speeds_since(const AvrBoard& board, const std::array<double, 2>& start,
                                        double seconds) {
  const std::array<double, 2> now = encoder_angles(board);
  return {(now[0] - start[0]) / seconds, (now[1] - start[1]) / seconds};
}

/// The wheels' mean speeds [rad/s] over `seconds` of driving at (right, left).
std::array<double, 2> mean_speeds(AvrBoard& board, double seconds, std::int16_t right,
                                  std::int16_t left, std::uint8_t& sequence) {
  const std::array<double, 2> start = encoder_angles(board);
  sequence = drive(board, seconds, right, left, sequence);
  return mean_speeds_since(board, start, seconds);
}

/// Time (since power-up) at which the firmware accepted the frame whose last byte was decoded
/// most recently: the end of the decoder probe's latest span.
double last_decode_time(const AvrBoard& board) {
  return double(board.decoder().last_end) / AvrBoard::frequency;
}

TEST(Firmware, FitsTheBudgetsOfAnAtmega8) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  EXPECT_LE(board.flash_bytes(), 6u * 1024u) << "of 8 KB flash";
  EXPECT_LE(board.static_ram_bytes(), 512u) << ".data + .bss, of 1 KB RAM";
  drive(board, 0.5, 3000, -3000);
  // The stack grows down from RAMEND (0x45F); what it used comes on top of .data + .bss.
  const unsigned stack = 0x45Fu - board.lowest_stack_pointer();
  EXPECT_LE(board.static_ram_bytes() + stack, 768u) << "static RAM + the deepest stack seen";
  RecordProperty("flash_bytes", int(board.flash_bytes()));
  RecordProperty("static_ram_bytes", int(board.static_ram_bytes()));
  RecordProperty("stack_bytes", int(stack));
}

TEST(Firmware, StartsStoppedAndTripsTheWatchdog200msAfterPowerUp) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.5);
  EXPECT_EQ(board.max_abs_duty_seen(), 0.0);
  EXPECT_EQ(board.encoder_position(AvrBoard::right), 0);
  ASSERT_GE(board.telemetry().size(), 8u) << "telemetry every 50 ms";
  for (const auto& t : board.telemetry()) {
    EXPECT_EQ(t.frame.type, p::FrameType::telemetry);
    EXPECT_EQ(t.frame.right, 0);
    EXPECT_EQ(t.frame.left, 0);
    EXPECT_TRUE(t.frame.flags & p::flag::stopped) << "power-up holds the wheels like a stop";
    const bool tripped = (t.frame.flags & p::flag::watchdog_tripped) != 0;
    if (t.time < 0.199) {
      EXPECT_FALSE(tripped) << "at " << t.time << " s";
    } else if (t.time > 0.212) {
      EXPECT_TRUE(tripped) << "at " << t.time << " s";
    }
  }
}

// A reset while driving (reset pin, brown-out, hardware watchdog): the firmware starts again
// stopped, and only a new command moves the wheels.
TEST(Firmware, AResetWhileDrivingLeavesTheWheelsStopped) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.01);
  std::uint8_t seq = drive(board, 0.5, 5000, 5000);
  ASSERT_GT(board.duty(AvrBoard::right), 0.0);
  board.reset();
  const std::size_t telemetry_before = board.telemetry().size();
  board.run_for(0.3);
  EXPECT_EQ(board.duty(AvrBoard::right), 0.0);
  EXPECT_EQ(board.duty(AvrBoard::left), 0.0);
  EXPECT_LT(std::abs(board.wheel_speed(AvrBoard::right)), 0.05) << "coasted to rest";
  ASSERT_GT(board.telemetry().size(), telemetry_before);
  EXPECT_TRUE(board.telemetry().back().frame.flags & p::flag::stopped);
  EXPECT_TRUE(board.telemetry().back().frame.flags & p::flag::watchdog_tripped);
  drive(board, 0.5, 1000, 1000, seq);
  EXPECT_GT(board.duty(AvrBoard::right), 0.0) << "it listens again";
}

TEST(Firmware, SendsTheBytesTheLibraryEncodes) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.06);
  ASSERT_GE(board.sent_bytes().size(), p::frame_size);
  p::FrameBytes expected{};
  ASSERT_EQ(p::encode({p::FrameType::telemetry, 0, p::flag::stopped, 0, 0}, expected),
            p::FrameCheck::ok);
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), board.sent_bytes().begin()))
      << "the first telemetry frame, byte for byte";
  EXPECT_EQ(board.telemetry_stats().rejected(), 0u);
  EXPECT_EQ(board.telemetry_stats().garbage_bytes, 0u);
}

TEST(Firmware, AppliesACommandAndReportsTheMeasuredSpeeds) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.01);
  std::uint8_t next = drive(board, 1.0, 1500, -250);
  const auto mean = mean_speeds(board, 0.99, 1500, -250, next);
  EXPECT_NEAR(mean[0], 1.5, 0.015);
  EXPECT_NEAR(mean[1], -0.25, 0.015);
  board.run_for(0.06);  // one more telemetry period, well inside the watchdog
  ASSERT_FALSE(board.telemetry().empty());
  const p::Frame& last = board.telemetry().back().frame;
  EXPECT_EQ(last.sequence, std::uint8_t(next - 1)) << "the last command it accepted";
  EXPECT_EQ(last.flags, 0);
  EXPECT_NEAR(last.right, 1500, 80) << "measured over 50 ms: one edge is 63 mrad/s";
  EXPECT_NEAR(last.left, -250, 80);
}

TEST(Firmware, TripsTheWatchdog200msAfterTheLastAcceptedFrameAndNotBefore) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.01);
  drive(board, 0.6, 4000, 4000);
  const double accepted = last_decode_time(board);
  // No more commands: the wheels hold their speed until the watchdog, then stop.
  board.run_for(accepted + 0.199 - board.time());
  EXPECT_NEAR(board.wheel_speed(AvrBoard::right), 4.0, 0.08) << "still driving at 199 ms";
  double stopped_at = -1;
  while (board.time() < accepted + 0.3) {
    board.run_for(0.0005);
    if (stopped_at < 0 && board.duty(AvrBoard::right) <= 0.0) stopped_at = board.time();
  }
  ASSERT_GT(stopped_at, 0) << "the wheels were never stopped";
  EXPECT_GT(stopped_at - accepted, 0.200);
  EXPECT_LE(stopped_at - accepted, 0.200 + loop_period + 0.001) << "200 ms ± one loop period";
  board.run_for(0.5);
  EXPECT_LT(std::abs(board.wheel_speed(AvrBoard::right)), 0.05);
  ASSERT_FALSE(board.telemetry().empty());
  EXPECT_TRUE(board.telemetry().back().frame.flags & p::flag::watchdog_tripped);
}

TEST(Firmware, RefusedAndDamagedFramesChangeNothingAndDoNotFeedTheWatchdog) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.01);
  drive(board, 0.6, 2000, 1000);
  const double accepted = last_decode_time(board);
  const std::int16_t too_fast = std::int16_t(top_speed * 1000 + 1);
  std::vector<p::FrameBytes> refused;
  p::FrameBytes f{};
  ASSERT_EQ(p::encode({p::FrameType::wheel_command, 1, 0, too_fast, 0}, f),
            p::FrameCheck::ok);  // beyond the motors
  refused.push_back(f);
  ASSERT_EQ(p::encode({p::FrameType::wheel_command, 2, 0, 3000, 3000}, f), p::FrameCheck::ok);
  f[10] ^= 0x01;  // bad CRC
  refused.push_back(f);
  f = {0xA5, 0x5A, 0x01, 0x06, 3, 0x01, 0xE8, 0x03, 0, 0, 0, 0};  // stop with a speed
  const std::uint16_t crc = p::crc16(std::span<const std::uint8_t>(f.data() + 2, 8));
  f[10] = std::uint8_t(crc & 0xFF);
  f[11] = std::uint8_t(crc >> 8);
  refused.push_back(f);
  std::size_t i = 0;
  const double t0 = board.time();
  const std::array<double, 2> start = encoder_angles(board);
  while (board.time() + command_period < accepted + 0.18) {
    board.send(refused[i++ % refused.size()]);
    board.run_for(command_period);
  }
  const std::array<double, 2> mean = mean_speeds_since(board, start, board.time() - t0);
  EXPECT_NEAR(mean[0], 2.0, 0.03) << "the set point stayed";
  EXPECT_NEAR(mean[1], 1.0, 0.03);
  EXPECT_GT(board.duty(AvrBoard::right), 0.0);
  board.run_for(accepted + 0.2 + loop_period + 0.002 - board.time());
  EXPECT_LE(board.duty(AvrBoard::right), 0.0) << "the watchdog ran from the last good frame";
}

TEST(Firmware, AStopFrameStopsTheWheelsAndIsReported) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.01);
  std::uint8_t seq = drive(board, 0.5, 3000, 3000);
  p::FrameBytes stop{};
  p::encode_stop(seq, stop);
  for (int k = 0; k < 20; ++k) {
    board.send(stop);
    board.run_for(command_period);
  }
  EXPECT_LT(std::abs(board.wheel_speed(AvrBoard::right)), 0.05);
  EXPECT_LT(std::abs(board.wheel_speed(AvrBoard::left)), 0.05);
  const p::Frame& last = board.telemetry().back().frame;
  EXPECT_EQ(last.flags, p::flag::stopped);
  EXPECT_EQ(last.sequence, seq);
}

TEST(Firmware, NoWheelMovesOnRandomOrDamagedBytes) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  std::mt19937 rng(20261222);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> stream;
  // Random bytes, then frames with 1 to 3 bits flipped, interleaved with random bytes.
  for (int k = 0; k < 6000; ++k) stream.push_back(std::uint8_t(byte(rng)));
  for (int k = 0; k < 300; ++k) {
    p::FrameBytes f{};
    ASSERT_EQ(p::encode({p::FrameType::wheel_command, std::uint8_t(k), 0, 5000, -5000}, f),
              p::FrameCheck::ok);
    const int flips = 1 + k % 3;
    for (int b = 0; b < flips; ++b)
      f[std::size_t(byte(rng) % 10 + 2)] ^= std::uint8_t(1 << (k + b) % 8);
    stream.insert(stream.end(), f.begin(), f.end());
    for (int g = byte(rng) % 5; g > 0; --g) stream.push_back(std::uint8_t(byte(rng)));
  }
  // The library's decoder finds no frame in this stream (else the test would be wrong).
  p::Decoder reference(std::int16_t(top_speed * 1000));
  p::Frame unused;
  for (const std::uint8_t b : stream) ASSERT_FALSE(reference.push(b, unused));
  board.send(stream.data(), stream.size());
  while (board.bytes_waiting() > 0) board.run_for(0.05);
  board.run_for(0.05);
  EXPECT_EQ(board.max_abs_duty_seen(), 0.0);
  EXPECT_EQ(board.encoder_position(AvrBoard::right), 0);
  EXPECT_EQ(board.encoder_position(AvrBoard::left), 0);
  // It still listens: the next good frame is applied.
  std::uint8_t seq = drive(board, 0.5, 1000, 1000);
  EXPECT_NEAR(mean_speeds(board, 0.5, 1000, 1000, seq)[0], 1.0, 0.015);
}

// Against the motor model of avr_board.hpp (20 rad/s top speed, τ = 80 ms, 5 % static friction):
// from rest to 1, 5 and 15 rad/s, the right wheel's true speed every millisecond.
TEST(Firmware, SpeedLoopStepResponseIsFastWellDampedAndAccurate) {
  for (const double target : {1.0, 5.0, 15.0}) {
    AvrBoard board(IBVS_FIRMWARE_ELF);
    board.run_for(0.01);
    const double start = board.time();
    std::vector<std::pair<double, double>> trace;  // (t, ω_r)
    std::uint8_t seq = 0;
    double next_command = start;
    while (board.time() < start + 1.5) {
      if (board.time() >= next_command) {
        board.send_command(seq++, std::int16_t(std::lround(target * 1000)), 0);
        next_command += command_period;
      }
      board.run_for(0.001);
      trace.emplace_back(board.time() - start, board.wheel_speed(AvrBoard::right));
    }
    auto first_above = [&](double level) {
      for (const auto& [t, w] : trace)
        if (w >= level) return t;
      return 1e9;
    };
    const double rise = first_above(0.9 * target) - first_above(0.1 * target);
    double peak = 0, mean = 0;
    int n = 0;
    for (const auto& [t, w] : trace) {
      peak = std::max(peak, w);
      if (t >= 1.0) {
        mean += w;
        ++n;
      }
    }
    mean /= n;
    const double overshoot = (peak - target) / target;
    EXPECT_LE(rise, 0.100) << target << " rad/s: 10-90 % rise time [s]";
    EXPECT_LE(overshoot, 0.10) << target << " rad/s";
    EXPECT_LE(std::abs(mean - target) / target, 0.01)
        << target << " rad/s: steady-state error, mean over 1.0-1.5 s";
  }
}

TEST(Firmware, MeetsItsCycleBudgets) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.01);
  drive(board, 1.0, 6000, -6000);
  ASSERT_GT(board.rx_interrupt().count, 300u);
  ASSERT_GT(board.speed_loop().count, 90u);
  // Decoding one frame: the 12 bytes' probe spans (each includes any interrupt that came in).
  const double per_frame = double(board.decoder().total) / double(board.decoder().count) * 12.0;
  RecordProperty("rx_isr_max_cycles", int(board.rx_interrupt().max));
  RecordProperty("decode_frame_cycles", int(std::lround(per_frame)));
  RecordProperty("decode_byte_max_cycles", int(board.decoder().max));
  RecordProperty("speed_loop_max_cycles", int(board.speed_loop().max));
  EXPECT_LE(board.rx_interrupt().max, 100u) << "RX interrupt, entry to reti";
  EXPECT_LE(per_frame, 2000.0) << "decoding and applying a frame";
  EXPECT_LE(double(board.speed_loop().max), 0.2 * loop_period * AvrBoard::frequency)
      << "both wheels' speed loop, of its 10 ms period";
}

TEST(Firmware, DrivesTheNewSpeedWithin1msOfTheFramesLastByte) {
  AvrBoard board(IBVS_FIRMWARE_ELF);
  board.run_for(0.01);
  std::uint8_t seq = drive(board, 0.5, 2000, 2000);
  for (int k = 0; k < 5; ++k) {
    // Just after a speed loop, so that the next one (10 ms on) cannot be what changes the duty.
    const std::uint64_t loops = board.speed_loop().count;
    while (board.speed_loop().count == loops) board.run_for(0.0001);
    const double before = board.duty(AvrBoard::right);
    board.send_command(seq++, std::int16_t(4000 + 1000 * k), 2000);
    board.run_for(0.004);
    const double last_byte = double(board.rx_interrupt().last_end) / AvrBoard::frequency;
    const double changed = double(board.last_duty_change()) / AvrBoard::frequency;
    ASSERT_NE(board.duty(AvrBoard::right), before);
    EXPECT_GE(changed, last_byte);
    EXPECT_LE(changed - last_byte, 0.001) << "from the last byte to the new PWM";
    RecordProperty("last_byte_to_pwm_us_" + std::to_string(k),
                   int(std::lround((changed - last_byte) * 1e6)));
  }
}

TEST(Firmware, DecodesCommandsAtEveryBaudRate) {
  for (const char* elf : {IBVS_FIRMWARE_ELF, IBVS_FIRMWARE_ELF_57600, IBVS_FIRMWARE_ELF_38400}) {
    AvrBoard board(elf);
    board.run_for(0.01);
    std::uint8_t seq = drive(board, 0.5, 1200, -1200);
    const auto mean = mean_speeds(board, 0.5, 1200, -1200, seq);
    EXPECT_NEAR(mean[0], 1.2, 0.02) << elf;
    EXPECT_NEAR(mean[1], -1.2, 0.02) << elf;
    EXPECT_EQ(board.telemetry_stats().rejected(), 0u) << elf;
  }
}

}  // namespace
