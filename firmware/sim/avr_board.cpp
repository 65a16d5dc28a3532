#include "avr_board.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>
#include <stdexcept>

extern "C" {
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_cycle_timers.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_interrupts.h>
}

namespace ibvs::firmware_sim {
namespace {

// ATmega8 data-space addresses (I/O address + 0x20), from the datasheet's register summary.
constexpr int icr1l = 0x46, ocr1bl = 0x48, ocr1al = 0x4A, tccr1b = 0x4E, tccr1a = 0x4F;
constexpr int portc = 0x35, ddrb = 0x37, spl = 0x5D, sph = 0x5E;
constexpr int usart_rxc_vector = 11;
constexpr std::uint64_t motor_tick_cycles = 200;  // 25 µs: one quadrature step per tick at most

// simavr reports what it loads and what it skips on stdout; only its errors are worth showing.
void log_errors_only(avr_t*, const int level, const char* format, va_list ap) {
  if (level > LOG_ERROR) return;
  std::fputs("simavr: ", stderr);
  std::vfprintf(stderr, format, ap);
}

std::uint16_t read16(const avr_t* avr, int low) {
  return std::uint16_t(avr->data[low] | (avr->data[low + 1] << 8));
}

}  // namespace

void CycleSpans::add(std::uint64_t begin, std::uint64_t end) {
  const std::uint64_t n = end - begin;
  ++count;
  total += n;
  max = std::max(max, n);
  last_end = end;
}

AvrBoard::AvrBoard(const std::string& elf_path, const MotorModel& motor) : model_(motor) {
  avr_global_logger_set(log_errors_only);
  elf_firmware_t firmware{};
  if (elf_read_firmware(elf_path.c_str(), &firmware) != 0)
    throw std::runtime_error("cannot read firmware ELF " + elf_path);
  flash_bytes_ = firmware.flashsize;
  static_ram_bytes_ = firmware.datasize + firmware.bsssize;
  avr_ = avr_make_mcu_by_name("atmega8");
  if (avr_ == nullptr) throw std::runtime_error("simavr has no atmega8 core");
  avr_init(avr_);
  avr_load_firmware(avr_, &firmware);
  avr_->frequency = frequency;
  avr_->log = 0;
  // Sleep is simulated time: skip it rather than wait for it on the wall clock.
  avr_->sleep = [](avr_t*, avr_cycle_count_t) {};

  std::uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~std::uint32_t(AVR_UART_FLAG_STDIO);
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  uart_in_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          on_uart_output, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_xon,
                          this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                          on_xoff, this);
  avr_irq_register_notify(avr_get_interrupt_irq(avr_, usart_rxc_vector) + AVR_INT_IRQ_RUNNING,
                          on_rx_vector, this);
  for (int i = 0; i < 2; ++i) {
    probe_hooks_[i] = {this, i};
    avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ('C'), i), on_probe,
                            &probe_hooks_[i]);
  }
  const int pins[4] = {2, 4, 3, 5};  // PD2 INT0 / PD4, PD3 INT1 / PD5
  for (int i = 0; i < 4; ++i)
    encoder_pins_[i] = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ('D'), pins[i]);
  for (int i = 0; i < 4; ++i) avr_raise_irq(encoder_pins_[i], 0);
  avr_cycle_timer_register(avr_, motor_tick_cycles, on_motor_tick, this);
}

AvrBoard::~AvrBoard() {
  if (avr_ != nullptr) {
    avr_terminate(avr_);
    free(avr_);  // avr_make_mcu_by_name allocates with malloc
  }
}

void AvrBoard::run_for(double seconds) {
  const std::uint64_t end = avr_->cycle + std::uint64_t(std::llround(seconds * frequency));
  while (avr_->cycle < end) {
    const int state = avr_run(avr_);
    if (state == cpu_Done || state == cpu_Crashed)
      throw std::runtime_error("the AVR core stopped (state " + std::to_string(state) + ")");
  }
}

void AvrBoard::reset() {
  avr_reset(avr_);  // this also clears the cycle timers
  // The encoder pins and the motors are outside the chip: they go on as they stand.
  for (int i = 0; i < 4; ++i) avr_raise_irq(encoder_pins_[i], pin_level_[i]);
  avr_cycle_timer_register(avr_, motor_tick_cycles, on_motor_tick, this);
}

double AvrBoard::time() const { return double(avr_->cycle) / frequency; }
std::uint64_t AvrBoard::cycle() const { return avr_->cycle; }

void AvrBoard::send(const std::uint8_t* bytes, std::size_t n) {
  to_send_.insert(to_send_.end(), bytes, bytes + n);
  feed();
}

void AvrBoard::send_command(std::uint8_t sequence, std::int16_t right_mrad, std::int16_t left_mrad,
                            std::uint8_t flags) {
  hal::protocol::FrameBytes bytes{};
  const hal::protocol::Frame f{hal::protocol::FrameType::wheel_command, sequence, flags, right_mrad,
                               left_mrad};
  if (hal::protocol::encode(f, bytes) != hal::protocol::FrameCheck::ok)
    throw std::invalid_argument("send_command: the library refuses to encode this frame");
  send(bytes);
}

void AvrBoard::feed() {
  while (!xoff_ && !to_send_.empty()) {
    const std::uint8_t b = to_send_.front();
    to_send_.pop_front();
    avr_raise_irq(uart_in_, b);  // may call on_xoff before it returns
  }
}

double AvrBoard::duty(int wheel) const {
  const std::uint8_t a = avr_->data[tccr1a], b = avr_->data[tccr1b];
  const bool mode14 = (a & 0x03) == 0x02 && (b & 0x18) == 0x18;
  const bool running = (b & 0x07) != 0;
  const int com_shift = wheel == right ? 6 : 4;  // COM1A1:0 / COM1B1:0
  const bool connected = ((a >> com_shift) & 0x03) == 0x02;
  const int pin = wheel == right ? 1 : 2;  // PB1 OC1A, PB2 OC1B
  const bool output = (avr_->data[ddrb] >> pin) & 1;
  const std::uint16_t top = read16(avr_, icr1l);
  if (!mode14 || !running || !connected || !output || top == 0) return 0.0;
  const std::uint16_t ocr = read16(avr_, wheel == right ? ocr1al : ocr1bl);
  const double magnitude = std::min(1.0, double(ocr) / double(top + 1));
  const bool backwards = (avr_->data[portc] >> (wheel == right ? 2 : 3)) & 1;
  return backwards ? -magnitude : magnitude;
}

void AvrBoard::step_motors(double dt) {
  for (int w = 0; w < 2; ++w) {
    Motor& m = motors_[w];
    const double u = duty(w);
    max_abs_duty_ = std::max(max_abs_duty_, std::abs(u));
    if (u != last_duty_[w]) {
      last_duty_[w] = u;
      duty_changed_at_ = avr_->cycle;
    }
    const double excess = std::max(0.0, std::abs(u) - model_.deadband) / (1.0 - model_.deadband);
    const double target = std::copysign(excess, u) * model_.top_speed;
    // Exact step of ω' = (target − ω) / τ over dt, and of the angle.
    const double decay = std::exp(-dt / model_.time_constant);
    m.angle += target * dt + (m.speed - target) * model_.time_constant * (1.0 - decay);
    m.speed = target + (m.speed - target) * decay;
    const long wanted =
        std::lround(std::floor(m.angle * 2.0 * model_.edges_per_rev / (2.0 * std::numbers::pi)));
    if (wanted != m.quadrature) {
      m.quadrature += wanted > m.quadrature ? 1 : -1;
      write_encoder(w);
    }
  }
  const std::uint16_t sp = std::uint16_t(avr_->data[spl] | (avr_->data[sph] << 8));
  if (sp != 0) lowest_sp_ = std::min(lowest_sp_, sp);
}

// Quadrature states (A, B) forwards: 00 → 10 → 11 → 01 → 00, so A changes on every other step.
void AvrBoard::write_encoder(int w) {
  const long phase = ((motors_[w].quadrature % 4) + 4) % 4;
  const std::array<std::uint32_t, 2> level{phase == 1 || phase == 2, phase >= 2};
  // Only a pin that changes is raised: simavr's INT0/INT1 in "any change" mode also fire on a
  // raise with the same level.
  for (int c = 0; c < 2; ++c) {
    if (level[c] == pin_level_[2 * w + c]) continue;
    pin_level_[2 * w + c] = level[c];
    avr_raise_irq(encoder_pins_[2 * w + c], level[c]);
  }
}

void AvrBoard::on_uart_output(avr_irq_t*, std::uint32_t value, void* self) {
  auto* board = static_cast<AvrBoard*>(self);
  const auto byte = std::uint8_t(value);
  board->sent_bytes_.push_back(byte);
  hal::protocol::Frame f;
  if (board->decoder_.push(byte, f)) board->telemetry_.push_back({board->time(), f});
}

void AvrBoard::on_xon(avr_irq_t*, std::uint32_t, void* self) {
  auto* board = static_cast<AvrBoard*>(self);
  board->xoff_ = false;
  board->feed();
}

void AvrBoard::on_xoff(avr_irq_t*, std::uint32_t, void* self) {
  static_cast<AvrBoard*>(self)->xoff_ = true;
}

void AvrBoard::on_rx_vector(avr_irq_t*, std::uint32_t running, void* self) {
  auto* board = static_cast<AvrBoard*>(self);
  if (running)
    board->rx_isr_begin_ = board->avr_->cycle;
  else
    board->rx_isr_.add(board->rx_isr_begin_, board->avr_->cycle);
}

void AvrBoard::on_probe(avr_irq_t*, std::uint32_t value, void* hook) {
  const auto* h = static_cast<const ProbeHook*>(hook);
  AvrBoard& board = *h->board;
  if (value)
    board.probe_begin_[h->index] = board.avr_->cycle;
  else if (board.probe_begin_[h->index] != 0)
    board.probe_[h->index].add(board.probe_begin_[h->index], board.avr_->cycle);
}

std::uint64_t AvrBoard::on_motor_tick(avr_t* avr, std::uint64_t when, void* self) {
  static_cast<AvrBoard*>(self)->step_motors(double(motor_tick_cycles) / avr->frequency);
  return when + motor_tick_cycles;
}

}  // namespace ibvs::firmware_sim
