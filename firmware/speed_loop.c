#include "speed_loop.h"

#include "board.h"

void speed_loop_reset(struct speed_loop* loop) { loop->position_error = 0; }

_Static_assert(MRAD_TO_LOOP_SPEED_Q16 < 65536, "32767 mrad/s must scale within int32_t");

int32_t speed_loop_from_mrad(int16_t mrad_per_s) {
  return ((int32_t)mrad_per_s * MRAD_TO_LOOP_SPEED_Q16) >> 16;
}

static int32_t clamp(int32_t x, int32_t bound) {
  return x > bound ? bound : (x < -bound ? -bound : x);
}

static int32_t output(int32_t set_point, int32_t speed_error, int32_t position_error) {
  const int32_t friction =
      set_point > 0 ? SPEED_LOOP_FRICTION : (set_point < 0 ? -SPEED_LOOP_FRICTION : 0);
  return friction + ((SPEED_LOOP_FF * set_point + SPEED_LOOP_KP * speed_error +
                      SPEED_LOOP_KI * position_error) >>
                     SPEED_LOOP_GAIN_SHIFT);
}

int16_t speed_loop_output(const struct speed_loop* loop, int32_t set_point, int32_t measured) {
  return (int16_t)clamp(output(set_point, set_point - measured, loop->position_error),
                        (int32_t)PWM_TOP);
}

int16_t speed_loop_step(struct speed_loop* loop, int32_t set_point, int32_t measured) {
  const int32_t speed_error = set_point - measured;
  const int32_t integrated =
      clamp(loop->position_error + speed_error, SPEED_LOOP_MAX_POSITION_ERROR);
  const int32_t top = (int32_t)PWM_TOP;
  const int32_t u = output(set_point, speed_error, integrated);
  /* Anti-windup: keep the integral where it was while the output saturates in its direction. */
  if ((u > top && speed_error > 0) || (u < -top && speed_error < 0))
    return (int16_t)clamp(output(set_point, speed_error, loop->position_error), top);
  loop->position_error = integrated;
  return (int16_t)clamp(u, top);
}
