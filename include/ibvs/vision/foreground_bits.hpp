// Sixteen pixels' foreground test as one 16-bit mask, for one threshold or for one threshold per
// pixel (the local mode's tiles): the row scans of BlobDetector find a run's ends with a count of
// trailing zeros instead of a compare per pixel. One vector compare and a
// bit gather with SSE2 (x86-64) or NEON (the BeagleBone's Cortex-A8); elsewhere two 64-bit word
// compares (SWAR), each word's byte high bits gathered by a multiplication (a per-pixel loop on
// big-endian targets). The portable form is compiled everywhere, so a test can hold the vector
// forms to it.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace ibvs::vision {

namespace detail {

/// Bit 7 of byte k set where byte k of a is below byte k of b, unsigned (Hacker's Delight, ch. 2:
/// the low 7 bits compared by a subtraction that cannot borrow across bytes, the high bits decide
/// where they differ).
inline std::uint64_t bytes_below(std::uint64_t a, std::uint64_t b) {
  constexpr std::uint64_t kHigh = 0x8080808080808080u;
  const std::uint64_t low_ge = (a | kHigh) - (b & ~kHigh);  // bit 7: low bits of a ≥ those of b
  return ((~a & b) | (~(a ^ b) & ~low_ge)) & kHigh;
}

/// The 8 high bits of a word's bytes gathered into a byte (byte k's into bit k), by one
/// multiplication: byte k's bit 7 moved to bit 0 is 2^(8k); times the multiplier's 2^(56 − 7k) it
/// lands on bit 56 + k. The partial products 2^(8k + 56 − 7j) are distinct powers of two (nothing
/// carries), and only those with j = k fall in bits 56..63.
inline std::uint32_t gather_high_bits(std::uint64_t w) {
  return static_cast<std::uint32_t>(((w >> 7) * 0x0102040810204080u) >> 56);
}

#if defined(__ARM_NEON) && !defined(__SSE2__)
/// Bit k set where lane k of an all-ones-or-zero compare is set: lane k keeps bit k mod 8, and
/// three pairwise adds sum each half's lanes.
inline std::uint32_t neon_lane_bits(uint8x16_t fg) {
  alignas(16) static constexpr std::uint8_t kBit[16] = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};
  const uint8x16_t b = vandq_u8(fg, vld1q_u8(kBit));
  uint8x8_t s = vpadd_u8(vget_low_u8(b), vget_high_u8(b));
  s = vpadd_u8(s, s);
  s = vpadd_u8(s, s);
  return vget_lane_u16(vreinterpret_u16_u8(s), 0);
}
#endif

inline std::uint64_t load_word(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace detail

/// Bit k of the result is set when pixel p[k] (k < 16) is foreground: dark, p[k] ≤ t; light,
/// p[k] > t. Portable: a bytewise unsigned compare in 64-bit words (detail::bytes_below), then
/// each word's 8 high bits gathered into a byte by one multiplication. On a big-endian target, a
/// per-pixel loop.
template <bool Dark> std::uint32_t foreground_bits16_portable(const std::uint8_t* p, std::uint8_t t) {
  if constexpr (std::endian::native == std::endian::little) {
    constexpr std::uint64_t kHigh = 0x8080808080808080u;
    const std::uint64_t T = 0x0101010101010101u * t;
    const auto eight = [&](const std::uint8_t* q) {
      const std::uint64_t t_below_v = detail::bytes_below(T, detail::load_word(q));
      return detail::gather_high_bits(Dark ? ~t_below_v & kHigh : t_below_v);
    };
    return eight(p) | eight(p + 8) << 8;
  } else {
    std::uint32_t bits = 0;
    for (int k = 0; k < 16; ++k) bits |= std::uint32_t(Dark ? p[k] <= t : p[k] > t) << k;
    return bits;
  }
}

/// foreground_bits16_portable() with the target's vector unit where there is one.
template <bool Dark> std::uint32_t foreground_bits16(const std::uint8_t* p, std::uint8_t t) {
#if defined(__SSE2__)
  // v ≤ t ⇔ min(v, t) = v (SSE2 has no unsigned byte compare); movemask gathers the lanes' signs.
  const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const auto le = static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_min_epu8(v, _mm_set1_epi8(char(t))), v)));
  return Dark ? le : ~le & 0xFFFFu;
#elif defined(__ARM_NEON)
  return detail::neon_lane_bits(Dark ? vcleq_u8(vld1q_u8(p), vdupq_n_u8(t)) : vcgtq_u8(vld1q_u8(p), vdupq_n_u8(t)));
#else
  return foreground_bits16_portable<Dark>(p, t);
#endif
}

/// Bit k of the result is set when pixel p[k] (k < 16) is foreground for a threshold of its own,
/// t[k]: dark, p[k] < t[k]; light, p[k] > t[k] (the detector's per-pixel test, with thresholds in
/// a byte). Portable as foreground_bits16_portable().
template <bool Dark> std::uint32_t foreground_bits16_of_thresholds_portable(const std::uint8_t* p, const std::uint8_t* t) {
  if constexpr (std::endian::native == std::endian::little) {
    const auto eight = [&](int k) {
      const std::uint64_t v = detail::load_word(p + k), T = detail::load_word(t + k);
      return detail::gather_high_bits(Dark ? detail::bytes_below(v, T) : detail::bytes_below(T, v));
    };
    return eight(0) | eight(8) << 8;
  } else {
    std::uint32_t bits = 0;
    for (int k = 0; k < 16; ++k) bits |= std::uint32_t(Dark ? p[k] < t[k] : p[k] > t[k]) << k;
    return bits;
  }
}

/// foreground_bits16_of_thresholds_portable() with the target's vector unit where there is one.
template <bool Dark> std::uint32_t foreground_bits16_of_thresholds(const std::uint8_t* p, const std::uint8_t* t) {
#if defined(__SSE2__)
  // Dark: v < t ⇔ max(v, t) ≠ v; light: v > t ⇔ min(v, t) ≠ v.
  const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i T = _mm_loadu_si128(reinterpret_cast<const __m128i*>(t));
  const __m128i clamped = Dark ? _mm_max_epu8(v, T) : _mm_min_epu8(v, T);  // = v where v is background
  return ~static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(clamped, v))) & 0xFFFFu;
#elif defined(__ARM_NEON)
  return detail::neon_lane_bits(Dark ? vcltq_u8(vld1q_u8(p), vld1q_u8(t)) : vcgtq_u8(vld1q_u8(p), vld1q_u8(t)));
#else
  return foreground_bits16_of_thresholds_portable<Dark>(p, t);
#endif
}

}  // namespace ibvs::vision
