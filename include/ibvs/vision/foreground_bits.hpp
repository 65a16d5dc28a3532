// Sixteen pixels' foreground test as one 16-bit mask: the row scans of BlobDetector find a run's
// ends with a count of trailing zeros instead of a compare per pixel. One vector compare and a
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

/// Bit k of the result is set when pixel p[k] (k < 16) is foreground: dark, p[k] ≤ t; light,
/// p[k] > t. Portable: a bytewise unsigned compare in 64-bit words (Hacker's Delight, ch. 2: the
/// low 7 bits compared by a subtraction that cannot borrow across bytes, the high bits decide where
/// they differ), then the 8 high bits of a word gathered into a byte by one multiplication. On a
/// big-endian target, a per-pixel loop.
template <bool Dark> std::uint32_t foreground_bits16_portable(const std::uint8_t* p, std::uint8_t t) {
  constexpr std::uint64_t kHigh = 0x8080808080808080u, kOnes = 0x0101010101010101u;
  const std::uint64_t T = kOnes * t;
  const auto eight = [&](const std::uint8_t* q) {
    std::uint64_t v;
    std::memcpy(&v, q, sizeof v);
    const std::uint64_t low_ge = (T | kHigh) - (v & ~kHigh);  // bit 7: low bits of t ≥ those of v
    const std::uint64_t t_below_v = ((~T & v) | (~(T ^ v) & ~low_ge)) & kHigh;
    const std::uint64_t fg = Dark ? ~t_below_v & kHigh : t_below_v;
    // Byte k's bit 7 moved to bit 0 is 2^(8k); times the multiplier's 2^(56 − 7k) it lands on bit
    // 56 + k. The partial products 2^(8k + 56 − 7j) are distinct powers of two (nothing carries),
    // and only those with j = k fall in bits 56..63.
    return static_cast<std::uint32_t>(((fg >> 7) * 0x0102040810204080u) >> 56);
  };
  if constexpr (std::endian::native == std::endian::little) {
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
  // Lane k keeps bit k mod 8 of its all-ones compare; three pairwise adds sum each half's lanes.
  const uint8x16_t v = vld1q_u8(p), T = vdupq_n_u8(t);
  const uint8x16_t fg = Dark ? vcleq_u8(v, T) : vcgtq_u8(v, T);
  alignas(16) static constexpr std::uint8_t kBit[16] = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};
  const uint8x16_t b = vandq_u8(fg, vld1q_u8(kBit));
  uint8x8_t s = vpadd_u8(vget_low_u8(b), vget_high_u8(b));
  s = vpadd_u8(s, s);
  s = vpadd_u8(s, s);
  return vget_lane_u16(vreinterpret_u16_u8(s), 0);
#else
  return foreground_bits16_portable<Dark>(p, t);
#endif
}

}  // namespace ibvs::vision
