/* f32.h: IEEE 754 binary32 <-> Q15.16 fixed point, integer-only (firmware/ has no float).
 *
 * A float32 travels as its bit pattern in a uint32_t (the CAN payload's little-endian word).
 * Conversions round to nearest (ties to even, like the C library's default mode), saturate at
 * the limits of int32, and tell NaN and infinity apart with distinct codes, so the codec can
 * count each rejection. A scale factor (Q15.16) converts units in the same single rounding:
 * turns -> rad is dr_f32_to_q16_scaled(&q, bits, DR_RAD_Q16_2PI).
 *
 * Return codes: DR_F32_OK, DR_F32_ENAN, DR_F32_EINF (the output is then 0), DR_F32_ESAT (the
 * output holds the saturated value INT32_MIN or INT32_MAX). */
#ifndef DR_F32_H
#define DR_F32_H

#include <stdint.h>

#include "common/fixed.h"

#define DR_F32_OK 0
#define DR_F32_ENAN (-2)  /* not a number */
#define DR_F32_EINF (-3)  /* +-infinity */
#define DR_F32_ESAT (-4)  /* finite but outside int32 after scaling: saturated */

/* Bit patterns of a few float32 values. */
#define DR_F32_BITS_ZERO 0x00000000u
#define DR_F32_BITS_ONE 0x3F800000u
#define DR_F32_BITS_PINF 0x7F800000u
#define DR_F32_BITS_NINF 0xFF800000u
#define DR_F32_BITS_QNAN 0x7FC00000u

/* 1 if the bit pattern is a NaN, 0 otherwise. */
int dr_f32_is_nan(uint32_t bits);

/* 1 if the bit pattern is +-infinity, 0 otherwise. */
int dr_f32_is_inf(uint32_t bits);

/* *out = round(f * 65536): the float's value in Q15.16. Returns DR_F32_*. */
int dr_f32_to_q16(dr_q16_t *out, uint32_t bits);

/* *out = round(f * scale_q16): the float's value times a Q15.16 factor, in Q15.16, with one
 * rounding (64-bit intermediate: 24-bit significand x 31-bit factor). Returns DR_F32_*. */
int dr_f32_to_q16_scaled(dr_q16_t *out, uint32_t bits, dr_q16_t scale_q16);

/* *out = float32(x / 65536), rounded to nearest even. Always DR_F32_OK (every Q15.16 value is
 * inside float32's range). */
int dr_q16_to_f32(uint32_t *out, dr_q16_t x);

/* *out = float32(x * scale_q16 / 2^32): a Q15.16 value times a Q15.16 factor, as float32, one
 * rounding. Always DR_F32_OK. */
int dr_q16_to_f32_scaled(uint32_t *out, dr_q16_t x, dr_q16_t scale_q16);

/* *out = float32(x / div_q16): a Q15.16 value divided by a Q15.16 divisor (rad -> turns:
 * div DR_RAD_Q16_2PI), rounded to nearest. div_q16 == 0 gives DR_F32_EINF and *out = 0. */
int dr_q16_to_f32_div(uint32_t *out, dr_q16_t x, dr_q16_t div_q16);

/* *out = float32(v): a plain integer as float32, rounded to nearest even. */
int dr_i32_to_f32(uint32_t *out, int32_t v);

#endif
