#include "motors.h"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "board.h"

static volatile int16_t edges[WHEEL_COUNT];

void motors_init(void) {
  PORTC &= (uint8_t) ~(_BV(PC2) | _BV(PC3));
  DDRC |= _BV(PC2) | _BV(PC3); /* directions */
  PORTB &= (uint8_t) ~(_BV(PB1) | _BV(PB2));
  DDRB |= _BV(PB1) | _BV(PB2); /* OC1A, OC1B */
  OCR1A = 0;
  OCR1B = 0;
  ICR1 = PWM_TOP;
  /* Fast PWM, TOP = ICR1 (mode 14), clear OC1A/OC1B on compare match, no prescaler. */
  TCCR1A = _BV(COM1A1) | _BV(COM1B1) | _BV(WGM11);
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS10);
  /* Encoders: plain inputs (push-pull encoder outputs, or pull-ups on the board), INT0/INT1 on
   * any logical change. PORTD is not written after this. */
  DDRD &= (uint8_t) ~(_BV(PD2) | _BV(PD3) | _BV(PD4) | _BV(PD5));
  MCUCR = (uint8_t)((MCUCR & 0xF0u) | _BV(ISC10) | _BV(ISC00));
  GIFR = _BV(INTF0) | _BV(INTF1);
  GICR |= _BV(INT0) | _BV(INT1);
}

void motors_drive(uint8_t wheel, int16_t duty) {
  const uint8_t backwards = duty < 0;
  uint16_t magnitude = backwards ? (uint16_t)(-(int32_t)duty) : (uint16_t)duty;
  if (magnitude > PWM_TOP) magnitude = PWM_TOP;
  const uint8_t pin = wheel == WHEEL_RIGHT ? _BV(PC2) : _BV(PC3);
  if (backwards)
    PORTC |= pin;
  else
    PORTC &= (uint8_t)~pin;
  if (wheel == WHEEL_RIGHT)
    OCR1A = magnitude;
  else
    OCR1B = magnitude;
}

int16_t motors_edges(uint8_t wheel) {
  int16_t n;
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) { n = edges[wheel]; }
  return n;
}

/* Channel A changed: forwards when A and B differ afterwards (A leads B). */
ISR(INT0_vect) {
  const uint8_t pins = PIND;
  const uint8_t a = (pins >> PD2) & 1u, b = (pins >> PD4) & 1u;
  edges[WHEEL_RIGHT] += a != b ? 1 : -1;
}

ISR(INT1_vect) {
  const uint8_t pins = PIND;
  const uint8_t a = (pins >> PD3) & 1u, b = (pins >> PD5) & 1u;
  edges[WHEEL_LEFT] += a != b ? 1 : -1;
}
