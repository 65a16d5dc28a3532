// The UART backend over a real pseudo-terminal, the protocol wheel driver, and the simulated
// motor controller on the pty's far end: bytes arrive intact, errors have names, timeouts end,
// the watchdog stops the wheels (on an injected clock, so a busy machine cannot make it flaky).
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <ibvs/hal/protocol_wheel_driver.hpp>
#include <ibvs/sim/simulated_motor_controller.hpp>
#include <ibvs/hal/wheel_driver.hpp>
#include <ibvs/linux/pseudo_terminal.hpp>
#include <ibvs/linux/uart.hpp>

#include "allocation_counter.hpp"
#include "memory_port.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using namespace std::chrono_literals;
using hal::IoStatus;
using linux_hal::FdPort;
using linux_hal::PseudoTerminal;
using linux_hal::UartPort;
namespace p = hal::protocol;

static_assert(hal::SerialPort<UartPort>);
static_assert(hal::SerialPort<FdPort>);
static_assert(hal::WheelDriver<hal::ProtocolWheelDriver<float, UartPort>>);
static_assert(hal::WheelDriver<hal::ProtocolWheelDriver<double, MemoryPort>>);
static_assert(!hal::SerialPort<int>);

// Generous wall-clock bounds: reached only when something is broken, never on the passing path.
constexpr auto kPatience = 2s;

/// Reads from `port` until `n` bytes came or kPatience passed.
template <class Port> std::vector<std::uint8_t> read_exactly(Port& port, std::size_t n) {
  std::vector<std::uint8_t> got;
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (got.size() < n && std::chrono::steady_clock::now() < deadline) {
    std::array<std::uint8_t, 512> chunk{};
    const hal::IoResult r = port.read(chunk, 100ms);
    if (r.status == IoStatus::timeout) continue;
    if (r.status != IoStatus::ok) break;
    got.insert(got.end(), chunk.begin(), chunk.begin() + long(r.bytes));
  }
  return got;
}

struct PtyFixture : ::testing::Test {
  void SetUp() override {
    ASSERT_EQ(pty.open(), IoStatus::ok);
    ASSERT_EQ(uart.open(pty.slave_path().c_str(), 115200), IoStatus::ok);
  }
  PseudoTerminal pty;
  UartPort uart;
};

std::string temporary_file() {
  char name[] = "/tmp/ibvs_hal_testXXXXXX";
  const int fd = ::mkstemp(name);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(::write(fd, "not a tty\n", 10), 10);
  ::close(fd);
  return name;
}

TEST(Uart, OpenErrorsHaveNames) {
  UartPort port;
  EXPECT_EQ(port.open("/dev/ibvs-no-such-serial-port", 115200), IoStatus::no_such_device);
  const std::string file = temporary_file();
  EXPECT_EQ(port.open(file.c_str(), 115200), IoStatus::not_a_device);
  ::unlink(file.c_str());
  EXPECT_EQ(port.open("/tmp", 115200), IoStatus::not_a_device);
  EXPECT_EQ(port.open("/dev/null", 115200), IoStatus::not_a_tty);
  EXPECT_EQ(port.open("/dev/null", 12345), IoStatus::unsupported_baud_rate);
  EXPECT_FALSE(port.is_open());
  std::array<std::uint8_t, 4> buf{};
  EXPECT_EQ(port.read(buf, 0ms).status, IoStatus::not_open);
  EXPECT_EQ(port.write(buf, 0ms).status, IoStatus::not_open);
}

TEST_F(PtyFixture, ConfiguresRaw8N1AtTheBaudRate) {
  termios t{};
  ASSERT_EQ(::tcgetattr(uart.native_handle(), &t), 0);
  EXPECT_EQ(::cfgetospeed(&t), B115200);
  EXPECT_EQ(::cfgetispeed(&t), B115200);
  EXPECT_EQ(t.c_cflag & CSIZE, tcflag_t(CS8));
  EXPECT_EQ(t.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u);
  EXPECT_EQ(t.c_iflag & (IXON | IXOFF | ICRNL | INLCR | ISTRIP), 0u);
  EXPECT_EQ(t.c_oflag & OPOST, 0u);
  UartPort other;
  uart.close();
  ASSERT_EQ(other.open(pty.slave_path().c_str(), 460800), IoStatus::ok);
  ASSERT_EQ(::tcgetattr(other.native_handle(), &t), 0);
  EXPECT_EQ(::cfgetospeed(&t), B460800);
}

// Rates above 460800 baud. Excluded from the armhf run under qemu-arm (CMakePresets.json, test
// preset bbb): qemu-user 7.2 translates termios speeds only up to B460800 and reads every higher
// one back as B0, whatever the program set (docs/bbb.md). On the board and natively this runs.
TEST_F(PtyFixture, ConfiguresRatesAbove460800) {
  uart.close();
  for (const auto& [baud, code] :
       {std::pair{500000, speed_t(B500000)}, std::pair{921600, speed_t(B921600)},
        std::pair{2000000, speed_t(B2000000)}}) {
    UartPort other;
    ASSERT_EQ(other.open(pty.slave_path().c_str(), baud), IoStatus::ok) << baud;
    termios t{};
    ASSERT_EQ(::tcgetattr(other.native_handle(), &t), 0);
    EXPECT_EQ(::cfgetospeed(&t), code) << baud;
    EXPECT_EQ(::cfgetispeed(&t), code) << baud;
  }
}

/// A serial port with an output queue that a peer drains, or not: what UartPort reports through
/// TIOCOUTQ for a UART whose peer pushes back (a USB CDC-ACM device that stopped reading). A
/// pseudo-terminal's slave always reports 0, so this stands in for it.
struct QueuedPort {
  std::vector<std::uint8_t> queue;
  hal::IoResult write(std::span<const std::uint8_t> bytes, std::chrono::nanoseconds) {
    queue.insert(queue.end(), bytes.begin(), bytes.end());
    return {IoStatus::ok, bytes.size()};
  }
  hal::IoResult read(std::span<std::uint8_t>, std::chrono::nanoseconds) {
    return {IoStatus::timeout, 0};
  }
  std::size_t pending_output() const { return queue.size(); }
  void discard_output() { queue.clear(); }
};
static_assert(hal::SerialPort<QueuedPort>);

// A peer that stops reading: the queue never holds more than the newest frame, the stop is the
// next frame the peer would read, and after max_undrained frames in a row the driver says
// timeout. (Before, 57 s of commands piled up ahead of the stop.)
TEST(ProtocolWheelDriver, AStalledPeerNeverHasStaleCommandsAheadOfTheStop) {
  QueuedPort port;
  hal::ProtocolWheelDriverd<QueuedPort> driver(port, 20ms);
  using D = decltype(driver);
  for (int k = 1; k < D::max_undrained; ++k) {
    ASSERT_EQ(driver.send(WheelSpeeds<double>(1.0, 1.0)), IoStatus::ok) << k;
    EXPECT_EQ(port.pending_output(), hal::protocol::frame_size) << k;
  }
  EXPECT_EQ(driver.stale_frames(), std::uint32_t(D::max_undrained - 2));
  EXPECT_EQ(driver.stop(), IoStatus::ok);
  EXPECT_EQ(driver.send(WheelSpeeds<double>(1.0, 1.0)), IoStatus::timeout)
      << "the peer has not read for max_undrained frames";
  EXPECT_EQ(driver.stop(), IoStatus::timeout);
  // What the peer would read now: one frame, the stop.
  ASSERT_EQ(port.queue.size(), hal::protocol::frame_size);
  hal::protocol::Decoder d;
  hal::protocol::Frame f;
  bool complete = false;
  for (const std::uint8_t b : port.queue) complete = d.push(b, f);
  ASSERT_TRUE(complete);
  EXPECT_EQ(f.flags, hal::protocol::flag::stop);
  port.queue.clear();  // the peer reads again: the driver counts afresh
  EXPECT_EQ(driver.send(WheelSpeeds<double>(0.5, 0.5)), IoStatus::ok);
  EXPECT_EQ(driver.stale_frames(), std::uint32_t(D::max_undrained + 1));
}

TEST_F(PtyFixture, EveryByteValueArrivesIntactInBothDirections) {
  std::vector<std::uint8_t> pattern;
  for (int round = 0; round < 8; ++round)
    for (int b = 0; b < 256; ++b)
      pattern.push_back(std::uint8_t(b ^ (round * 37)));  // incl. \n \r ^C ^D XON XOFF DEL
  ASSERT_EQ(uart.write(pattern, kPatience).status, IoStatus::ok);
  EXPECT_EQ(read_exactly(pty.master(), pattern.size()), pattern);
  const hal::IoResult w = pty.master().write(pattern, kPatience);
  ASSERT_EQ(w.status, IoStatus::ok);
  EXPECT_EQ(w.bytes, pattern.size());
  EXPECT_EQ(read_exactly(uart, pattern.size()), pattern);
}

TEST_F(PtyFixture, ASecondOpenOfTheSamePortIsBusy) {
  UartPort second;
  EXPECT_EQ(second.open(pty.slave_path().c_str(), 115200), IoStatus::busy);
  uart.close();
  EXPECT_EQ(second.open(pty.slave_path().c_str(), 115200), IoStatus::ok);
}

TEST_F(PtyFixture, ReadAndWriteTimeoutsEnd) {
  std::array<std::uint8_t, 16> buf{};
  const hal::IoResult r = uart.read(buf, 20ms);
  EXPECT_EQ(r.status, IoStatus::timeout);
  EXPECT_EQ(r.bytes, 0u);
  EXPECT_EQ(uart.read(buf, 0ms).status, IoStatus::timeout);  // a poll
  // Nobody reads the master: the kernel's buffers fill and the write stops at its deadline.
  const std::vector<std::uint8_t> lots(4u << 20, 0x55);
  const hal::IoResult w = uart.write(lots, 50ms);
  EXPECT_EQ(w.status, IoStatus::timeout);
  EXPECT_GT(w.bytes, 0u);
  EXPECT_LT(w.bytes, lots.size());
}

TEST_F(PtyFixture, AClosedPeerIsReportedAsDisconnected) {
  pty.close_master();  // what killing the motor controller looks like
  std::array<std::uint8_t, 12> buf{};
  EXPECT_EQ(uart.write(buf, 100ms).status, IoStatus::disconnected);
  EXPECT_EQ(uart.read(buf, 100ms).status, IoStatus::disconnected);
}

TEST_F(PtyFixture, TheMasterSeesTheServoSideClose) {
  pty.release_slave();
  uart.close();
  std::array<std::uint8_t, 12> buf{};
  EXPECT_EQ(pty.master().read(buf, 100ms).status, IoStatus::disconnected);
}

template <class S> class OverPty : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(pty.open(), IoStatus::ok);
    ASSERT_EQ(uart.open(pty.slave_path().c_str(), 115200), IoStatus::ok);
  }
  PseudoTerminal pty;
  UartPort uart;
};
TYPED_TEST_SUITE(OverPty, Scalars);

TYPED_TEST(OverPty, CommandsReachTheSimulatedMotorController) {
  using S = TypeParam;
  hal::ProtocolWheelDriver<S, UartPort> driver(this->uart);
  sim::MotorControllerConfig<S> config;
  sim::SimulatedMotorController<S, FdPort> mcu(this->pty.master(), config);

  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(2.5), S(-1.25))), IoStatus::ok);
  ASSERT_EQ(mcu.wait_for_command(0ns, kPatience), IoStatus::ok);
  EXPECT_NEAR(double(mcu.target()(0)), 2.5, 1e-6);
  EXPECT_NEAR(double(mcu.target()(1)), -1.25, 1e-6);
  EXPECT_FALSE(mcu.stopped());
  EXPECT_EQ(mcu.last_sequence(), 0);

  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(0.0004), S(32.767))), IoStatus::ok);
  ASSERT_EQ(mcu.wait_for_command(0ns, kPatience), IoStatus::ok);
  EXPECT_EQ(mcu.target()(0), S(0));  // rounded to the nearest mrad/s
  EXPECT_NEAR(double(mcu.target()(1)), 32.767, 1e-5);
  EXPECT_EQ(mcu.last_sequence(), 1);

  ASSERT_EQ(driver.stop(), IoStatus::ok);
  ASSERT_EQ(mcu.wait_for_command(0ns, kPatience), IoStatus::ok);
  EXPECT_TRUE(mcu.stopped());
  EXPECT_EQ(mcu.target(), WheelSpeeds<S>::Zero());

  // A speed the wire cannot carry is never sent: the driver sends stop instead.
  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(1), S(1))), IoStatus::ok);
  ASSERT_EQ(mcu.wait_for_command(0ns, kPatience), IoStatus::ok);
  EXPECT_FALSE(mcu.stopped());
  EXPECT_EQ(driver.send(WheelSpeeds<S>(std::numeric_limits<S>::quiet_NaN(), S(1))),
            IoStatus::invalid_argument);
  ASSERT_EQ(mcu.wait_for_command(0ns, kPatience), IoStatus::ok);
  EXPECT_TRUE(mcu.stopped());
  EXPECT_EQ(mcu.target(), WheelSpeeds<S>::Zero());
  EXPECT_EQ(driver.send(WheelSpeeds<S>(S(40), S(0))), IoStatus::invalid_argument);
  ASSERT_EQ(mcu.wait_for_command(0ns, kPatience), IoStatus::ok);
  EXPECT_TRUE(mcu.stopped());
  EXPECT_EQ(mcu.sequence_gaps(), 0u);
  EXPECT_EQ(mcu.decoder_stats().rejected(), 0u);
}

TYPED_TEST(OverPty, TelemetryComesBackWithMeasuredSpeedsAndFlags) {
  using S = TypeParam;
  hal::ProtocolWheelDriver<S, UartPort> driver(this->uart);
  sim::MotorControllerConfig<S> config;
  config.telemetry_period = 50ms;
  sim::SimulatedMotorController<S, FdPort> mcu(this->pty.master(), config);
  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(3), S(1))), IoStatus::ok);
  ASSERT_EQ(mcu.wait_for_command(0ns, kPatience), IoStatus::ok);
  ASSERT_EQ(mcu.step(60ms), IoStatus::ok);  // due: sends one frame
  hal::Telemetry<S> t;
  ASSERT_EQ(driver.receive_telemetry(kPatience, t), IoStatus::ok);
  EXPECT_EQ(t.sequence, 0);
  EXPECT_FALSE(t.stopped);
  EXPECT_FALSE(t.watchdog_tripped);
  // After 60 ms of a 50 ms lag each wheel is at 1 − e^(−1.2) of its target.
  const double reached = 1.0 - std::exp(-1.2);
  EXPECT_NEAR(double(t.measured(0)), 3.0 * reached, 1e-3);
  EXPECT_NEAR(double(t.measured(1)), 1.0 * reached, 1e-3);
  EXPECT_EQ(driver.receive_telemetry(20ms, t), IoStatus::timeout);  // nothing more was sent

  ASSERT_EQ(mcu.step(500ms), IoStatus::ok);  // the watchdog tripped meanwhile
  ASSERT_EQ(driver.receive_telemetry(kPatience, t), IoStatus::ok);
  EXPECT_TRUE(t.watchdog_tripped);
}

TYPED_TEST(OverPty, TheWatchdogStopsTheWheelsWhenCommandsStop) {
  using S = TypeParam;
  hal::ProtocolWheelDriver<S, UartPort> driver(this->uart);
  sim::MotorControllerConfig<S> config;  // 200 ms watchdog, τ = 50 ms
  sim::SimulatedMotorController<S, FdPort> mcu(this->pty.master(), config);
  const WheelSpeeds<S> command(S(4), S(2));

  // Commands every 100 ms (simulated time) for 2 s keep the wheels turning.
  for (int k = 0; k <= 20; ++k) {
    const auto now = k * 100ms;
    mcu.advance(now);
    ASSERT_FALSE(mcu.watchdog_tripped()) << k;
    ASSERT_EQ(driver.send(command), IoStatus::ok);
    ASSERT_EQ(mcu.wait_for_command(now, kPatience), IoStatus::ok);
  }
  EXPECT_NEAR(double(mcu.wheel_speeds()(0)), 4.0, 1e-4);
  // The last command came at 2.0 s; nothing after it.
  mcu.advance(2200ms);
  EXPECT_FALSE(mcu.watchdog_tripped()) << "200 ms without a frame is still within the watchdog";
  EXPECT_EQ(mcu.target(), command);
  mcu.advance(2201ms);
  EXPECT_TRUE(mcu.watchdog_tripped());
  EXPECT_EQ(mcu.target(), WheelSpeeds<S>::Zero());
  // From 2.2 s on the wheels decay with τ: after 1 s they are at e^(−20) of their speed.
  mcu.advance(3200ms);
  EXPECT_LT(std::abs(double(mcu.wheel_speeds()(0))), 1e-6);
  EXPECT_LT(std::abs(double(mcu.wheel_speeds()(1))), 1e-6);
  // A new valid command clears it.
  ASSERT_EQ(driver.send(command), IoStatus::ok);
  ASSERT_EQ(mcu.wait_for_command(3200ms, kPatience), IoStatus::ok);
  EXPECT_FALSE(mcu.watchdog_tripped());
  EXPECT_EQ(mcu.target(), command);
}

TYPED_TEST(OverPty, TheWatchdogIsNotFedByDamagedFrames) {
  using S = TypeParam;
  sim::MotorControllerConfig<S> config;
  sim::SimulatedMotorController<S, FdPort> mcu(this->pty.master(), config);
  p::FrameBytes good{};
  ASSERT_EQ(p::encode_wheel_command<S>(0, WheelSpeeds<S>(S(1), S(1)), good), p::FrameCheck::ok);
  ASSERT_EQ(this->uart.write(good, kPatience).status, IoStatus::ok);
  ASSERT_EQ(mcu.wait_for_command(0ns, kPatience), IoStatus::ok);
  // Every 50 ms a frame with one bit flipped: 300 ms later the watchdog has tripped.
  for (int k = 1; k <= 6; ++k) {
    p::FrameBytes bad{};
    ASSERT_EQ(p::encode_wheel_command<S>(std::uint8_t(k), WheelSpeeds<S>(S(1), S(1)), bad),
              p::FrameCheck::ok);
    bad[std::size_t(k) + 4] ^= 0x10;
    ASSERT_EQ(this->uart.write(bad, kPatience).status, IoStatus::ok);
    const auto deadline = std::chrono::steady_clock::now() + kPatience;
    while (mcu.decoder_stats().rejected() < std::uint32_t(k) &&
           std::chrono::steady_clock::now() < deadline)
      ASSERT_EQ(mcu.receive(k * 50ms, 100ms), IoStatus::ok);
    mcu.advance(k * 50ms);
  }
  EXPECT_EQ(mcu.decoder_stats().rejected(), 6u);
  EXPECT_EQ(mcu.decoder_stats().frames, 1u);
  EXPECT_TRUE(mcu.watchdog_tripped());
  EXPECT_EQ(mcu.target(), WheelSpeeds<S>::Zero());
}

TYPED_TEST(OverPty, KillingTheMotorControllerFailsTheNextSend) {
  using S = TypeParam;
  hal::ProtocolWheelDriver<S, UartPort> driver(this->uart);
  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(1), S(1))), IoStatus::ok);
  this->pty.close_master();
  EXPECT_EQ(driver.send(WheelSpeeds<S>(S(1), S(1))), IoStatus::disconnected);
  EXPECT_EQ(driver.stop(), IoStatus::disconnected);
}

TYPED_TEST(OverPty, TheMotorControllerSeesTheServoSideGo) {
  using S = TypeParam;
  sim::MotorControllerConfig<S> config;
  sim::SimulatedMotorController<S, FdPort> mcu(this->pty.master(), config);
  this->pty.release_slave();
  this->uart.close();
  EXPECT_EQ(mcu.step(10ms, 100ms), IoStatus::disconnected);
}

TYPED_TEST(OverPty, SendingAndReceivingAllocateNothing) {
  using S = TypeParam;
  hal::ProtocolWheelDriver<S, UartPort> driver(this->uart);
  sim::MotorControllerConfig<S> config;
  config.telemetry_period = 10ms;
  sim::SimulatedMotorController<S, FdPort> mcu(this->pty.master(), config);
  std::size_t allocations = 0;
  int accepted = 0, stepped = 0, telemetry = 0;
  {
    AllocationCounter counter;
    for (int k = 0; k < 50; ++k) {
      const auto now = k * 33ms;
      if (driver.send(WheelSpeeds<S>(S(k) * S(0.1), S(1))) != IoStatus::ok) break;
      if (mcu.wait_for_command(now, kPatience) == IoStatus::ok) ++accepted;
      stepped += mcu.step(now) == IoStatus::ok;
      hal::Telemetry<S> t;
      telemetry += driver.receive_telemetry(0ns, t) == IoStatus::ok;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(accepted, 50);
  EXPECT_EQ(stepped, 50);
  EXPECT_GT(telemetry, 0);
  EXPECT_EQ(allocations, 0u);
}

// The controller's physics, over the in-memory link (no pty needed).
template <class S> class MotorController : public ::testing::Test {};
TYPED_TEST_SUITE(MotorController, Scalars);

TYPED_TEST(MotorController, WheelsFollowAFirstOrderLagAndTheRobotTheExactArc) {
  using S = TypeParam;
  MemoryLink link;
  hal::ProtocolWheelDriver<S, MemoryPort> driver(link.a);
  sim::MotorControllerConfig<S> config;
  config.robot = {S(0.035), S(0.24)};
  config.wheel_time_constant = S(0.08);
  const Pose2<S> start{S(0.5), S(-0.2), S(0.3)};
  sim::SimulatedMotorController<S, MemoryPort> mcu(link.b, config, start);

  const S w = S(5);  // both wheels: straight ahead
  ASSERT_EQ(driver.send(WheelSpeeds<S>(w, w)), IoStatus::ok);
  ASSERT_EQ(mcu.step(0ns), IoStatus::ok);
  mcu.advance(150ms);
  const double t = 0.15, tau = 0.08;
  const double wheel = 5.0 * (1.0 - std::exp(-t / tau));
  const double distance = 0.035 * 5.0 * (t - tau * (1.0 - std::exp(-t / tau)));
  const double tol = std::is_same_v<S, float> ? 1e-5 : 1e-9;
  EXPECT_NEAR(double(mcu.wheel_speeds()(0)), wheel, tol);
  EXPECT_NEAR(double(mcu.wheel_speeds()(1)), wheel, tol);
  EXPECT_NEAR(double(mcu.pose().x), 0.5 + distance * std::cos(0.3), tol);
  EXPECT_NEAR(double(mcu.pose().y), -0.2 + distance * std::sin(0.3), tol);
  EXPECT_NEAR(double(mcu.pose().theta), 0.3, tol);

  // Opposite wheels: the robot turns on the spot by (r/L)(ω_r − ω_l)·∫(lag) (eq 8).
  sim::SimulatedMotorController<S, MemoryPort> spin(link.b, config, start);
  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(2), S(-2))), IoStatus::ok);
  ASSERT_EQ(spin.step(0ns), IoStatus::ok);
  spin.advance(150ms);
  const double turned = 0.035 / 0.24 * 4.0 * (t - tau * (1.0 - std::exp(-t / tau)));
  EXPECT_NEAR(double(spin.pose().theta), 0.3 + turned, tol);
  EXPECT_NEAR(double(spin.pose().x), 0.5, tol);
  EXPECT_NEAR(double(spin.pose().y), -0.2, tol);
}

TYPED_TEST(MotorController, RefusesCommandsBeyondItsMotorsAndCountsSequenceGaps) {
  using S = TypeParam;
  MemoryLink link;
  hal::ProtocolWheelDriver<S, MemoryPort> driver(link.a);
  sim::MotorControllerConfig<S> config;
  config.max_abs_speed = 10000;  // 10 rad/s motors
  sim::SimulatedMotorController<S, MemoryPort> mcu(link.b, config);
  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(9), S(-9))), IoStatus::ok);
  ASSERT_EQ(mcu.step(0ns), IoStatus::ok);
  EXPECT_NEAR(double(mcu.target()(0)), 9.0, 1e-6);
  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(11), S(0))),
            IoStatus::ok);  // fine on the wire, too fast here
  ASSERT_EQ(mcu.step(10ms), IoStatus::ok);
  EXPECT_NEAR(double(mcu.target()(0)), 9.0, 1e-6) << "a refused frame changes nothing";
  EXPECT_EQ(mcu.decoder_stats().out_of_range, 1u);
  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(1), S(1))), IoStatus::ok);  // sequence 2 after 0: a gap
  ASSERT_EQ(mcu.step(20ms), IoStatus::ok);
  EXPECT_EQ(mcu.sequence_gaps(), 1u);
  link.b.close();
  EXPECT_EQ(mcu.step(30ms), IoStatus::disconnected);
}

TYPED_TEST(MotorController, WatchdogExpiryInsideAStepStopsTheWheelsFromThatInstant) {
  using S = TypeParam;
  MemoryLink link;
  hal::ProtocolWheelDriver<S, MemoryPort> driver(link.a);
  sim::MotorControllerConfig<S> config;
  config.wheel_time_constant = S(0);  // no lag: the wheels jump to their target
  sim::SimulatedMotorController<S, MemoryPort> mcu(link.b, config);
  ASSERT_EQ(driver.send(WheelSpeeds<S>(S(10), S(10))), IoStatus::ok);
  ASSERT_EQ(mcu.step(0ns), IoStatus::ok);
  mcu.advance(1s);  // one long step: the robot drove 200 ms at 10 rad/s, then stood
  EXPECT_TRUE(mcu.watchdog_tripped());
  EXPECT_NEAR(double(mcu.pose().x), 0.03 * 10.0 * 0.2, 1e-5);
  EXPECT_EQ(mcu.wheel_speeds(), WheelSpeeds<S>::Zero());
  // Without any command the watchdog also trips 200 ms after start.
  sim::SimulatedMotorController<S, MemoryPort> idle(link.b, config);
  idle.advance(200ms);
  EXPECT_FALSE(idle.watchdog_tripped());
  idle.advance(201ms);
  EXPECT_TRUE(idle.watchdog_tripped());
}

}  // namespace
}  // namespace ibvs::test
