/* The wheel-command frame of docs/protocol.md: layout, CRC, field checks, encoder and the
 * streaming decoder. This is the one source of the protocol: C99 that avr-gcc compiles for the
 * ATmega8 firmware (firmware/), and constexpr C++20 that ibvs::hal::protocol (protocol.hpp)
 * wraps. No allocation, no library call; every shift is done in uint16_t, because int is
 * 16 bits wide on the AVR. */
#ifndef IBVS_HAL_PROTOCOL_CORE_H
#define IBVS_HAL_PROTOCOL_CORE_H

#include <stdint.h>

#ifdef __cplusplus
#define IBVS_WIRE_FN constexpr inline
#define IBVS_WIRE_RESULT [[nodiscard]]
#else
#define IBVS_WIRE_FN static inline
#define IBVS_WIRE_RESULT __attribute__((warn_unused_result)) /* a check's result must be read */
#endif

/* Frame: A5 5A | type | length=6 | sequence | flags | right (i16 LE) | left (i16 LE) | CRC (LE) */
#define IBVS_WIRE_START_0 0xA5u
#define IBVS_WIRE_START_1 0x5Au
#define IBVS_WIRE_HEADER_SIZE 4u  /* start bytes, type, length */
#define IBVS_WIRE_PAYLOAD_SIZE 6u /* sequence, flags, right, left */
#define IBVS_WIRE_CRC_SIZE 2u
#define IBVS_WIRE_FRAME_SIZE 12u
#define IBVS_WIRE_CRC_COVERS 8u /* bytes 2 ... 9: type through left */

#define IBVS_WIRE_TYPE_WHEEL_COMMAND 0x01u /* servo computer -> motor controller */
#define IBVS_WIRE_TYPE_TELEMETRY 0x02u     /* motor controller -> servo computer */

#define IBVS_WIRE_FLAG_STOP 0x01u             /* command: stop now (speeds must be 0) */
#define IBVS_WIRE_FLAG_STOPPED 0x01u          /* telemetry: a stop command holds the wheels */
#define IBVS_WIRE_FLAG_WATCHDOG_TRIPPED 0x02u /* telemetry: the watchdog stopped the wheels */
#define IBVS_WIRE_COMMAND_FLAGS IBVS_WIRE_FLAG_STOP
#define IBVS_WIRE_TELEMETRY_FLAGS (IBVS_WIRE_FLAG_STOPPED | IBVS_WIRE_FLAG_WATCHDOG_TRIPPED)

/* Speeds are signed counts of mrad/s; -32768 is not a speed. */
#define IBVS_WIRE_MAX_COUNT 32767

/* Why a frame was refused; the order is that of ibvs::hal::protocol::FrameCheck. */
enum ibvs_wire_check {
  IBVS_WIRE_OK = 0,
  IBVS_WIRE_UNKNOWN_TYPE = 1,
  IBVS_WIRE_BAD_LENGTH = 2,
  IBVS_WIRE_BAD_CRC = 3,
  IBVS_WIRE_OUT_OF_RANGE = 4,
  IBVS_WIRE_BAD_FLAGS = 5
};

struct ibvs_wire_frame {
  uint8_t type;
  uint8_t sequence;
  uint8_t flags;
  int16_t right; /* omega_r [mrad/s] */
  int16_t left;  /* omega_l [mrad/s] */
};

/* Counts of what a decoder saw. */
struct ibvs_wire_stats {
  uint32_t frames;        /* frames accepted */
  uint32_t garbage_bytes; /* bytes skipped while looking for a start */
  uint32_t unknown_type;
  uint32_t bad_length;
  uint32_t bad_crc;
  uint32_t out_of_range;
  uint32_t bad_flags;
};

struct ibvs_wire_decoder {
  uint8_t buffer[IBVS_WIRE_FRAME_SIZE];
  uint8_t count;   /* bytes held of a frame not yet complete */
  uint8_t last;    /* enum ibvs_wire_check of the most recent refusal */
  int16_t max_abs; /* largest |count| this receiver accepts, 0 ... 32767 */
};

/* CRC-16/CCITT-FALSE: polynomial 0x1021, initial 0xFFFF, not reflected, no final XOR.
 * The CRC of "123456789" is 0x29B1. */
#define IBVS_WIRE_CRC_INITIAL 0xFFFFu

/* One byte of the CRC, without a table: the byte-wise form of the 0x1021 polynomial
 * (x^16 + x^12 + x^5 + 1), in which the feedback byte x enters at bits 12, 5 and 0. */
IBVS_WIRE_FN uint16_t ibvs_wire_crc16_update(uint16_t crc, uint8_t byte) {
  uint8_t x = (uint8_t)((crc >> 8) ^ byte);
  x = (uint8_t)(x ^ (x >> 4));
  return (uint16_t)((uint16_t)(crc << 8) ^ (uint16_t)((uint16_t)x << 12) ^
                    (uint16_t)((uint16_t)x << 5) ^ (uint16_t)x);
}

IBVS_WIRE_FN uint16_t ibvs_wire_crc16(const uint8_t* bytes, uint8_t n) {
  uint16_t crc = IBVS_WIRE_CRC_INITIAL;
  for (uint8_t i = 0; i < n; ++i) crc = ibvs_wire_crc16_update(crc, bytes[i]);
  return crc;
}

IBVS_WIRE_RESULT IBVS_WIRE_FN int ibvs_wire_known_type(uint8_t type) {
  return type == IBVS_WIRE_TYPE_WHEEL_COMMAND || type == IBVS_WIRE_TYPE_TELEMETRY;
}

/* Checks the fields of a frame; |speed| above max_abs (in counts) is out of range. */
IBVS_WIRE_RESULT IBVS_WIRE_FN enum ibvs_wire_check ibvs_wire_check_fields(
    const struct ibvs_wire_frame* f, int16_t max_abs) {
  if (!ibvs_wire_known_type(f->type)) return IBVS_WIRE_UNKNOWN_TYPE;
  const uint8_t allowed = f->type == IBVS_WIRE_TYPE_WHEEL_COMMAND
                              ? (uint8_t)IBVS_WIRE_COMMAND_FLAGS
                              : (uint8_t)IBVS_WIRE_TELEMETRY_FLAGS;
  if ((f->flags & (uint8_t)~allowed) != 0) return IBVS_WIRE_BAD_FLAGS;
  const int16_t limit = max_abs < 0 ? (int16_t)0 : max_abs;
  if (f->right < -limit || f->right > limit || f->left < -limit || f->left > limit)
    return IBVS_WIRE_OUT_OF_RANGE;
  if (f->type == IBVS_WIRE_TYPE_WHEEL_COMMAND && (f->flags & IBVS_WIRE_FLAG_STOP) &&
      (f->right != 0 || f->left != 0))
    return IBVS_WIRE_BAD_FLAGS;
  return IBVS_WIRE_OK;
}

/* Writes the 12 bytes of f into out, or leaves out untouched and says why not. */
IBVS_WIRE_RESULT IBVS_WIRE_FN enum ibvs_wire_check ibvs_wire_encode(const struct ibvs_wire_frame* f,
                                                                    uint8_t* out) {
  const enum ibvs_wire_check c = ibvs_wire_check_fields(f, IBVS_WIRE_MAX_COUNT);
  if (c != IBVS_WIRE_OK) return c;
  const uint16_t r = (uint16_t)f->right;
  const uint16_t l = (uint16_t)f->left;
  out[0] = IBVS_WIRE_START_0;
  out[1] = IBVS_WIRE_START_1;
  out[2] = f->type;
  out[3] = IBVS_WIRE_PAYLOAD_SIZE;
  out[4] = f->sequence;
  out[5] = f->flags;
  out[6] = (uint8_t)(r & 0xFFu);
  out[7] = (uint8_t)(r >> 8);
  out[8] = (uint8_t)(l & 0xFFu);
  out[9] = (uint8_t)(l >> 8);
  const uint16_t crc = ibvs_wire_crc16(out + 2, IBVS_WIRE_CRC_COVERS);
  out[10] = (uint8_t)(crc & 0xFFu);
  out[11] = (uint8_t)(crc >> 8);
  return IBVS_WIRE_OK;
}

/* A decoder that accepts |speed| <= max_abs counts (clamped to 0 ... 32767). */
IBVS_WIRE_FN void ibvs_wire_decoder_init(struct ibvs_wire_decoder* d, int16_t max_abs) {
  for (uint8_t i = 0; i < IBVS_WIRE_FRAME_SIZE; ++i) d->buffer[i] = 0;
  d->count = 0;
  d->last = IBVS_WIRE_OK;
  d->max_abs = max_abs < 0 ? (int16_t)0 : max_abs;
}

IBVS_WIRE_FN void ibvs_wire_drop_first(struct ibvs_wire_decoder* d) {
  for (uint8_t i = 1; i < d->count; ++i) d->buffer[i - 1] = d->buffer[i];
  --d->count;
}

IBVS_WIRE_FN int16_t ibvs_wire_read_i16(const uint8_t* p) {
  return (int16_t)(uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8));
}

/* Feeds one byte; returns 1 when it completed a valid frame, which is then in *out. After a
 * refused candidate it drops only the candidate's first byte and rescans the rest, so a real
 * frame that starts inside garbage or inside a damaged frame is still found. */
IBVS_WIRE_RESULT IBVS_WIRE_FN int ibvs_wire_decoder_push(struct ibvs_wire_decoder* d,
                                                         struct ibvs_wire_stats* s, uint8_t byte,
                                                         struct ibvs_wire_frame* out) {
  d->buffer[d->count++] = byte;
  for (;;) {
    if (d->count == 0) return 0;
    if (d->buffer[0] != IBVS_WIRE_START_0 || (d->count >= 2 && d->buffer[1] != IBVS_WIRE_START_1)) {
      ++s->garbage_bytes;
      ibvs_wire_drop_first(d);
      continue;
    }
    if (d->count < 3) return 0;
    if (!ibvs_wire_known_type(d->buffer[2])) {
      ++s->unknown_type;
      d->last = IBVS_WIRE_UNKNOWN_TYPE;
      ibvs_wire_drop_first(d);
      continue;
    }
    if (d->count < 4) return 0;
    if (d->buffer[3] != IBVS_WIRE_PAYLOAD_SIZE) {
      ++s->bad_length;
      d->last = IBVS_WIRE_BAD_LENGTH;
      ibvs_wire_drop_first(d);
      continue;
    }
    if (d->count < IBVS_WIRE_FRAME_SIZE) return 0;
    const uint16_t crc = ibvs_wire_crc16(d->buffer + 2, IBVS_WIRE_CRC_COVERS);
    if (d->buffer[10] != (uint8_t)(crc & 0xFFu) || d->buffer[11] != (uint8_t)(crc >> 8)) {
      ++s->bad_crc;
      d->last = IBVS_WIRE_BAD_CRC;
      ibvs_wire_drop_first(d);
      continue;
    }
    struct ibvs_wire_frame f = {d->buffer[2], d->buffer[4], d->buffer[5],
                                ibvs_wire_read_i16(d->buffer + 6),
                                ibvs_wire_read_i16(d->buffer + 8)};
    d->count = 0; /* the bytes are authentic (CRC): a refused frame is dropped whole */
    const enum ibvs_wire_check c = ibvs_wire_check_fields(&f, d->max_abs);
    if (c != IBVS_WIRE_OK) {
      if (c == IBVS_WIRE_OUT_OF_RANGE)
        ++s->out_of_range;
      else
        ++s->bad_flags;
      d->last = (uint8_t)c;
      return 0;
    }
    ++s->frames;
    *out = f;
    return 1;
  }
}

#endif /* IBVS_HAL_PROTOCOL_CORE_H */
