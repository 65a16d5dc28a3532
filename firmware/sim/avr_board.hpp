// The motor controller's board, simulated cycle by cycle: the firmware ELF runs in simavr's
// atmega8 core; two DC motors with encoders are driven by its Timer1 PWM and direction pins and
// answer with quadrature edges on its encoder pins; its USART talks to the caller (the tests in
// tests/firmware/, and `ibvs_servo --serial avr` through a pseudo-terminal).
//
// The H-bridges read the duty from Timer1's registers (OCR1x / ICR1 in fast PWM mode 14, output
// connected, pin an output) instead of timing the OC1x pin: simavr 1.6 raises the pin at TOP and
// clears it a few cycles later whatever OCR1x holds.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "ibvs/hal/io_status.hpp"
#include "ibvs/hal/protocol.hpp"
#include "ibvs/hal/serial_port.hpp"

struct avr_t;
struct avr_irq_t;

namespace ibvs::firmware_sim {

/// A wheel's DC motor behind its H-bridge, and its encoder.
struct MotorModel {
  double top_speed = 20.0;      ///< wheel speed at full duty, no load [rad/s]
  double time_constant = 0.08;  ///< mechanical time constant [s]
  double deadband = 0.05;       ///< duty below which static friction holds the wheel
  int edges_per_rev = 2000;     ///< channel-A edges per wheel revolution (firmware/board.h)
};

/// Cycle counts of a code section: an interrupt vector (entry to reti) or a probe pin's high time.
struct CycleSpans {
  std::uint64_t count = 0;
  std::uint64_t max = 0;
  std::uint64_t total = 0;
  std::uint64_t last_end = 0;  ///< cycle at which the latest span ended
  void add(std::uint64_t begin, std::uint64_t end);
};

class AvrBoard {
 public:
  static constexpr int right = 0;
  static constexpr int left = 1;
  static constexpr std::uint32_t frequency = 8'000'000;

  /// Loads the ELF into a fresh atmega8 at 8 MHz, at power-up. Throws on a bad file.
  explicit AvrBoard(const std::string& elf_path, const MotorModel& motor = {});
  ~AvrBoard();
  AvrBoard(const AvrBoard&) = delete;
  AvrBoard& operator=(const AvrBoard&) = delete;

  /// A reset of the chip (its reset pin, a brown-out, the hardware watchdog): the firmware starts
  /// again from its reset vector; the motors keep turning and slow down by themselves.
  void reset();
  /// Runs the firmware for `seconds` of simulated time. Throws if the core crashed or stopped.
  void run_for(double seconds);
  double time() const;  ///< simulated seconds since power-up
  std::uint64_t cycle() const;

  /// Queues bytes for the USART's input; they arrive at the line rate the firmware set.
  void send(const std::uint8_t* bytes, std::size_t n);
  void send(const hal::protocol::FrameBytes& frame) { send(frame.data(), frame.size()); }
  /// Sends whatever `port` has to read now (the far end of the servo side's link).
  template <hal::SerialPort Port> void send_from(Port& port) {
    std::array<std::uint8_t, 64> chunk{};
    for (int reads = 0; reads < 64; ++reads) {  // bounded even when flooded
      const hal::IoResult r = port.read(chunk, std::chrono::nanoseconds(0));
      if (r.status != hal::IoStatus::ok || r.bytes == 0) break;
      send(chunk.data(), r.bytes);
    }
  }
  /// Sends a wheel command [mrad/s] encoded by the library.
  void send_command(std::uint8_t sequence, std::int16_t right_mrad, std::int16_t left_mrad,
                    std::uint8_t flags = 0);
  std::size_t bytes_waiting() const { return to_send_.size(); }

  /// Telemetry frames the firmware sent, decoded by the library's decoder, with their times.
  struct Received {
    double time;
    hal::protocol::Frame frame;
  };
  const std::vector<Received>& telemetry() const { return telemetry_; }
  const std::vector<std::uint8_t>& sent_bytes() const { return sent_bytes_; }
  void clear_sent_bytes() { sent_bytes_.clear(); }
  const hal::protocol::DecoderStats& telemetry_stats() const { return decoder_.stats(); }

  double wheel_speed(int wheel) const { return motors_[wheel].speed; }  ///< true [rad/s]
  double wheel_angle(int wheel) const { return motors_[wheel].angle; }  ///< true [rad]
  double duty(int wheel) const;  ///< what the H-bridge applies, −1 … 1 (negative: backwards)
  long encoder_position(int wheel) const { return motors_[wheel].quadrature; }
  double max_abs_duty_seen() const { return max_abs_duty_; }
  /// Cycle at which the H-bridges' duty last changed (sampled every 25 µs).
  std::uint64_t last_duty_change() const { return duty_changed_at_; }

  const CycleSpans& rx_interrupt() const { return rx_isr_; }  ///< USART RX complete vector
  const CycleSpans& speed_loop() const { return probe_[0]; }  ///< PC0 high
  const CycleSpans& decoder() const { return probe_[1]; }     ///< PC1 high: one byte decoded
  std::uint16_t lowest_stack_pointer() const { return lowest_sp_; }

  std::uint32_t flash_bytes() const { return flash_bytes_; }
  std::uint32_t static_ram_bytes() const { return static_ram_bytes_; }  ///< .data + .bss

 private:
  struct Motor {
    double speed = 0.0;   ///< [rad/s]
    double angle = 0.0;   ///< [rad]
    long quadrature = 0;  ///< quadrature state count on the pins (two per channel-A edge)
  };

  static void on_uart_output(avr_irq_t*, std::uint32_t value, void* self);
  static void on_xon(avr_irq_t*, std::uint32_t, void* self);
  static void on_xoff(avr_irq_t*, std::uint32_t, void* self);
  static void on_rx_vector(avr_irq_t*, std::uint32_t running, void* self);
  static void on_probe(avr_irq_t*, std::uint32_t value, void* self);
  static std::uint64_t on_motor_tick(avr_t*, std::uint64_t when, void* self);
  void feed();
  void step_motors(double dt);
  void write_encoder(int wheel);

  avr_t* avr_ = nullptr;
  MotorModel model_;
  std::array<Motor, 2> motors_{};
  avr_irq_t* uart_in_ = nullptr;
  std::array<avr_irq_t*, 4> encoder_pins_{};  // right A, right B, left A, left B
  std::array<std::uint32_t, 4> pin_level_{};
  std::deque<std::uint8_t> to_send_;
  bool xoff_ = false;
  std::vector<std::uint8_t> sent_bytes_;
  std::vector<Received> telemetry_;
  hal::protocol::Decoder decoder_{};
  CycleSpans rx_isr_;
  std::uint64_t rx_isr_begin_ = 0;
  struct ProbeHook {
    AvrBoard* board;
    int index;
  };
  std::array<CycleSpans, 2> probe_{};
  std::array<std::uint64_t, 2> probe_begin_{};
  std::array<ProbeHook, 2> probe_hooks_{};
  std::uint16_t lowest_sp_ = 0xFFFF;
  double max_abs_duty_ = 0.0;
  std::array<double, 2> last_duty_{};
  std::uint64_t duty_changed_at_ = 0;
  std::uint32_t flash_bytes_ = 0;
  std::uint32_t static_ram_bytes_ = 0;
};

}  // namespace ibvs::firmware_sim
