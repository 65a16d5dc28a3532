/* One wheel's speed loop (fixed point, no allocation): the paper's PD on the wheel's angle is a
 * PI on its speed. Speeds are in 1/256 encoder edge per loop period (board.h). */
#ifndef IBVS_FIRMWARE_SPEED_LOOP_H
#define IBVS_FIRMWARE_SPEED_LOOP_H

#include <stdint.h>

struct speed_loop {
  int32_t position_error; /* integral of (set point - speed) [1/256 edge], held to its bound */
};

void speed_loop_reset(struct speed_loop* loop);
/* One period: set point and measured speed [1/256 edge per period] in, PWM duty out. The
 * position error stops growing while the output saturates (anti-windup). */
int16_t speed_loop_step(struct speed_loop* loop, int32_t set_point, int32_t measured);
/* The output for a new set point now, without a loop period passing: nothing is integrated. */
int16_t speed_loop_output(const struct speed_loop* loop, int32_t set_point, int32_t measured);
/* mrad/s to 1/256 edge per loop period. */
int32_t speed_loop_from_mrad(int16_t mrad_per_s);

#endif /* IBVS_FIRMWARE_SPEED_LOOP_H */
