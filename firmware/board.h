/* The motor controller's board: clock, pins, link, loop rates and gains, in one place. Every
 * value can be overridden with -D at build time (firmware/CMakeLists.txt passes F_CPU and BAUD).
 *
 * Pins (ATmega8, DIP-28):
 *   PD0 RXD, PD1 TXD   UART to the servo computer
 *   PB1 OC1A, PC2      right wheel: H-bridge PWM, direction (high = backwards)
 *   PB2 OC1B, PC3      left wheel: H-bridge PWM, direction
 *   PD2 INT0, PD4      right encoder: channel A (every edge interrupts), channel B; push-pull
 *   PD3 INT1, PD5      left encoder: channel A, channel B (or pull-ups on the board)
 *   PC0, PC1           timing probes: high while the speed loop / the decoder runs */
#ifndef IBVS_FIRMWARE_BOARD_H
#define IBVS_FIRMWARE_BOARD_H

#include <stdint.h>

#ifndef F_CPU
#define F_CPU 8000000UL
#endif
#ifndef BAUD
#define BAUD 115200UL
#endif
/* 115200 baud is 3.5 % slow at 8 MHz (U2X, UBRR 8: 111111 baud); 57600 is 2.1 % fast, 38400 is
 * 0.2 % fast. setbaud.h refuses an error above this tolerance [%]. */
#ifndef BAUD_TOL
#define BAUD_TOL 4
#endif

/* Timer2 ticks at 1 kHz: the watchdog's and the loops' time base. */
#define TICK_HZ 1000u
#define TICK_PRESCALER 64u
#define TICK_OCR ((F_CPU / TICK_PRESCALER / TICK_HZ) - 1u)
#if TICK_OCR > 255
#error "F_CPU too high for Timer2's 1 kHz tick with prescaler 64"
#endif

/* docs/protocol.md: stop the wheels when no command was accepted for more than this [ticks]. */
#define WATCHDOG_TICKS 200u
/* The speed loop runs every LOOP_TICKS, telemetry goes out every TELEMETRY_TICKS (0: never). */
#define LOOP_TICKS 10u
#ifndef TELEMETRY_TICKS
#define TELEMETRY_TICKS 50u
#endif

/* Timer1 fast PWM (mode 14, TOP = ICR1), no prescaler: 20 kHz at 8 MHz. */
#define PWM_TOP ((F_CPU / 20000u) - 1u)

/* Encoder edges per wheel revolution (channel A, both edges). */
#ifndef EDGES_PER_REV
#define EDGES_PER_REV 2000L
#endif
/* The motors' top speed [mrad/s]: faster commands are refused by the decoder, not clamped. */
#ifndef MAX_WHEEL_MRAD
#define MAX_WHEEL_MRAD 20000
#endif

/* Speed loop gains (speed_loop.c). Speeds are in 1/256 encoder edge per loop period:
 *   u = FRICTION sign(set point) + (FF set point + KP speed error + KI position error) >> 12
 * in PWM counts. The position error is the integral of the speed error, so the mean speed is
 * exact. FRICTION and FF are the motor's: the duty that just starts it, and the duty per speed
 * above that (here 20 of 400 counts, and 95 = 4096 * 0.95 * 399 / 16297 for 20 rad/s). */
/* The defaults are for PWM_TOP = 399 (8 MHz) and scale with it. */
#define SPEED_LOOP_SCALED(x) ((int32_t)(x) * (int32_t)(PWM_TOP + 1u) / 400)
#ifndef SPEED_LOOP_FRICTION
#define SPEED_LOOP_FRICTION SPEED_LOOP_SCALED(20)
#endif
#ifndef SPEED_LOOP_FF
#define SPEED_LOOP_FF SPEED_LOOP_SCALED(95)
#endif
#ifndef SPEED_LOOP_KP
#define SPEED_LOOP_KP SPEED_LOOP_SCALED(200)
#endif
#ifndef SPEED_LOOP_KI
#define SPEED_LOOP_KI SPEED_LOOP_SCALED(5)
#endif
#define SPEED_LOOP_GAIN_SHIFT 12
/* The position error is held to what saturates the output by the integral alone. */
#define SPEED_LOOP_MAX_POSITION_ERROR \
  ((((int32_t)PWM_TOP) << SPEED_LOOP_GAIN_SHIFT) / SPEED_LOOP_KI)

/* 1 mrad/s in 1/256 edge per loop period, in Q16: EDGES_PER_REV * LOOP_TICKS / TICK_HZ / 2000 pi
 * * 256 * 65536. */
#define MRAD_TO_LOOP_SPEED_Q16 \
  ((int32_t)((EDGES_PER_REV * LOOP_TICKS * 256.0 * 65536.0) / (TICK_HZ * 6283.185307179586) + 0.5))
/* 1 edge per telemetry period in mrad/s, in Q8. */
#define EDGE_TO_MRAD_Q8                                                                          \
  ((int32_t)((6283.185307179586 * TICK_HZ * 256.0) / (EDGES_PER_REV * (double)TELEMETRY_TICKS) + \
             0.5))

#endif /* IBVS_FIRMWARE_BOARD_H */
