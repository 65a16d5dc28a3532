/* The two wheels' hardware: Timer1 PWM and direction pins for the H-bridges, and encoder
 * counting (channel A on INT0/INT1, every edge; channel B gives the direction). */
#ifndef IBVS_FIRMWARE_MOTORS_H
#define IBVS_FIRMWARE_MOTORS_H

#include <stdint.h>

enum { WHEEL_RIGHT = 0, WHEEL_LEFT = 1, WHEEL_COUNT = 2 };

/* Outputs off (duty 0), counters at 0. */
void motors_init(void);
/* Drives a wheel: duty in -PWM_TOP ... PWM_TOP (clamped), negative = backwards. */
void motors_drive(uint8_t wheel, int16_t duty);
/* Encoder edges counted since power-up, forwards positive; wraps. */
int16_t motors_edges(uint8_t wheel);

#endif /* IBVS_FIRMWARE_MOTORS_H */
