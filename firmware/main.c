/* The motor controller of docs/protocol.md on an ATmega8: decodes wheel commands from the UART
 * (protocol_core.h, the library's own decoder), runs both wheels' speed loops, stops the wheels
 * 200 ms after the last accepted command, and sends telemetry. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <avr/wdt.h>
#include <util/atomic.h>

#include "board.h"
#include "ibvs/hal/protocol_core.h"
#include "motors.h"
#include "speed_loop.h"
#include "uart.h"

#define PROBE_LOOP _BV(PC0)
#define PROBE_DECODE _BV(PC1)

static volatile uint16_t ticks; /* 1 kHz, from Timer2 */

ISR(TIMER2_COMP_vect) { ++ticks; }

static struct ibvs_wire_decoder decoder;
static struct ibvs_wire_stats decoder_stats;

/* What the wheels aim at, and why. */
static int16_t set_point[WHEEL_COUNT]; /* mrad/s */
static uint8_t stopped = 1;            /* a stop command (or power-up) holds the wheels */
static uint8_t watchdog_tripped;
static uint8_t last_sequence;
static uint16_t last_accepted; /* tick of the last accepted command (power-up counts as one) */

static struct speed_loop loops[WHEEL_COUNT];
static int16_t loop_edges[WHEEL_COUNT];      /* encoder count at the last speed loop */
static int32_t loop_measured[WHEEL_COUNT];   /* speed measured by the last speed loop */
static int16_t telemetry_edges[WHEEL_COUNT]; /* encoder count at the last telemetry frame */

/* Drives a wheel toward its set point: a loop period passed (integrate), or the set point
 * changed (the new output at once, nothing integrated). At rest with a zero set point the wheel
 * is not driven and no integral is held against friction. */
static void drive_wheel(uint8_t w, uint8_t period_passed) {
  const int32_t target = speed_loop_from_mrad(set_point[w]);
  if (target == 0 && loop_measured[w] == 0) {
    speed_loop_reset(&loops[w]);
    motors_drive(w, 0);
    return;
  }
  motors_drive(w, period_passed ? speed_loop_step(&loops[w], target, loop_measured[w])
                                : speed_loop_output(&loops[w], target, loop_measured[w]));
}

static void retarget(void) {
  for (uint8_t w = 0; w < WHEEL_COUNT; ++w) drive_wheel(w, 0);
}

static void apply(const struct ibvs_wire_frame* f, uint16_t now) {
  const uint8_t changed = set_point[WHEEL_RIGHT] != f->right || set_point[WHEEL_LEFT] != f->left;
  set_point[WHEEL_RIGHT] = f->right;
  set_point[WHEEL_LEFT] = f->left;
  if (changed) retarget();
  stopped = (f->flags & IBVS_WIRE_FLAG_STOP) != 0;
  watchdog_tripped = 0;
  last_sequence = f->sequence;
  last_accepted = now;
}

static void decode_received(uint16_t now) {
  uint8_t byte;
  while (uart_receive(&byte)) {
    PORTC |= PROBE_DECODE;
    struct ibvs_wire_frame f;
    if (ibvs_wire_decoder_push(&decoder, &decoder_stats, byte, &f) &&
        f.type == IBVS_WIRE_TYPE_WHEEL_COMMAND)
      apply(&f, now);
    PORTC &= (uint8_t)~PROBE_DECODE;
  }
}

static void check_watchdog(uint16_t now) {
  if (!watchdog_tripped && (uint16_t)(now - last_accepted) > WATCHDOG_TICKS) {
    watchdog_tripped = 1;
    set_point[WHEEL_RIGHT] = 0;
    set_point[WHEEL_LEFT] = 0;
    retarget();
  }
}

static void run_speed_loops(void) {
  PORTC |= PROBE_LOOP;
  for (uint8_t w = 0; w < WHEEL_COUNT; ++w) {
    const int16_t count = motors_edges(w);
    const int32_t measured = (int32_t)(int16_t)(count - loop_edges[w]) << 8;
    loop_edges[w] = count;
    loop_measured[w] = measured;
    drive_wheel(w, 1);
  }
  PORTC &= (uint8_t)~PROBE_LOOP;
}

#if TELEMETRY_TICKS > 0
static int16_t measured_mrad(uint8_t wheel) {
  const int16_t count = motors_edges(wheel);
  const int16_t moved = (int16_t)(count - telemetry_edges[wheel]);
  telemetry_edges[wheel] = count;
  int32_t mrad = ((int32_t)moved * EDGE_TO_MRAD_Q8) >> 8;
  if (mrad > IBVS_WIRE_MAX_COUNT) mrad = IBVS_WIRE_MAX_COUNT;
  if (mrad < -IBVS_WIRE_MAX_COUNT) mrad = -IBVS_WIRE_MAX_COUNT;
  return (int16_t)mrad;
}

static void send_telemetry(void) {
  uint8_t flags = 0;
  if (stopped) flags |= IBVS_WIRE_FLAG_STOPPED;
  if (watchdog_tripped) flags |= IBVS_WIRE_FLAG_WATCHDOG_TRIPPED;
  const struct ibvs_wire_frame f = {IBVS_WIRE_TYPE_TELEMETRY, last_sequence, flags,
                                    measured_mrad(WHEEL_RIGHT), measured_mrad(WHEEL_LEFT)};
  uint8_t bytes[IBVS_WIRE_FRAME_SIZE];
  if (ibvs_wire_encode(&f, bytes) == IBVS_WIRE_OK) uart_send(bytes, IBVS_WIRE_FRAME_SIZE);
}
#endif

static void tick_init(void) {
  OCR2 = (uint8_t)TICK_OCR;
  TCCR2 = _BV(WGM21) | _BV(CS22); /* CTC, prescaler 64 */
  TIMSK |= _BV(OCIE2);
}

int main(void) {
  wdt_enable(WDTO_60MS); /* the second line: a hung main loop resets the chip, wheels off */
  DDRC |= PROBE_LOOP | PROBE_DECODE;
  motors_init();
  uart_init();
  tick_init();
  ibvs_wire_decoder_init(&decoder, MAX_WHEEL_MRAD);
  set_sleep_mode(SLEEP_MODE_IDLE);
  sei();

  uint16_t handled = 0;
  uint8_t loop_in = LOOP_TICKS;
#if TELEMETRY_TICKS > 0
  uint8_t telemetry_in = TELEMETRY_TICKS;
#endif
  for (;;) {
    wdt_reset();
    uint16_t now;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { now = ticks; }
    while (handled != now) {
      ++handled;
      check_watchdog(handled);
      if (--loop_in == 0) {
        loop_in = LOOP_TICKS;
        run_speed_loops();
      }
#if TELEMETRY_TICKS > 0
      if (--telemetry_in == 0) {
        telemetry_in = TELEMETRY_TICKS;
        send_telemetry();
      }
#endif
    }
    decode_received(now); /* after the ticks: an accepted frame is never older than the clock */
    /* Sleep until the next interrupt unless one came in since the check above. */
    cli();
    if (ticks == handled && !uart_pending()) {
      sleep_enable();
      sei();
      sleep_cpu();
      sleep_disable();
    }
    sei();
  }
}
