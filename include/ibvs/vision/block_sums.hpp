// Sums over a block of pixels (width × height bytes, rows `stride` bytes apart): Σv, and the sum
// and count of the pixels on one side of a level. They are the local threshold's tile statistics
// (BlobDetector). With SSE2 (x86-64) 16 pixels of a row are summed by one psadbw; with NEON (the
// BeagleBone's Cortex-A8) by one pairwise add-accumulate. A side's sum clamps every pixel to the
// level first, Σ max(v, m) = Σ_{v ≥ m} v + m · #(v < m), so that no sum is masked. The portable
// forms are compiled everywhere, so a test can hold the vector forms to them.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace ibvs::vision {

/// The pixels of a block on the background's side of a level m: v ≥ m when the dots are dark,
/// v ≤ m when they are light.
struct BackgroundSide {
  std::uint32_t sum = 0;    ///< Σ v over them
  std::uint32_t count = 0;  ///< how many there are
  friend bool operator==(const BackgroundSide&, const BackgroundSide&) = default;
};

// Every function below takes a block of width × height pixels, p[y · stride + x] for x in
// [0, width), y in [0, height), with width · height < 2^24 (so that 255 per pixel sums in 32 bits).

/// Σ of the block's pixels, one at a time.
inline std::uint32_t block_sum_portable(const std::uint8_t* p, std::ptrdiff_t stride, int width, int height) {
  std::uint32_t s = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) s += p[y * stride + x];
  return s;
}

/// The block's pixels on the background side of `level` (BackgroundSide), one at a time.
template <bool Dark>
BackgroundSide background_side_portable(const std::uint8_t* p, std::ptrdiff_t stride, int width, int height,
                                        std::uint8_t level) {
  BackgroundSide b;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t v = p[y * stride + x];
      if (Dark ? v >= level : v <= level) b.sum += v, ++b.count;
    }
  return b;
}

namespace detail {

#if defined(__SSE2__)
inline __m128i load16(const std::uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
inline __m128i load8(const std::uint8_t* p) { return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)); }
/// The sum of the two 64-bit lanes, modulo 2^32 (background_side() relies on that: with its
/// padding the totals can pass 2^32, the results it takes from them cannot).
inline std::uint32_t lane_total(__m128i a) {
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(a)) +
         static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_unpackhi_epi64(a, a)));
}
#elif defined(__ARM_NEON)
/// The sum of the four 32-bit lanes, modulo 2^32 (as the SSE2 form).
inline std::uint32_t lane_total(uint32x4_t a) {
  const uint32x2_t half = vadd_u32(vget_low_u32(a), vget_high_u32(a));
  return vget_lane_u32(vpadd_u32(half, half), 0);
}
/// Rows summed in 16-bit lanes before they are widened: a lane gains at most 2 · 255 a row.
inline constexpr int kNeonRowBlock = 128;
static_assert(kNeonRowBlock * 2 * 255 <= 0xFFFF && kNeonRowBlock <= 255, "16-bit sums, byte counts");
#endif

}  // namespace detail

/// block_sum_portable() with the target's vector unit where there is one: 16 columns at a time
/// down the block, 8 rows unrolled (the loop's own count and branch would otherwise cost a third
/// of the time at a 32-row tile); 8 more columns as 16 with zeros added; the last width mod 8
/// columns one pixel at a time.
inline std::uint32_t block_sum(const std::uint8_t* p, std::ptrdiff_t stride, int width, int height) {
  std::uint32_t s = 0;
  int x = 0;
#if defined(__SSE2__)
  // psadbw against zero: the sums of the low and of the high 8 bytes, in the two 64-bit lanes
  // (the upper 8 bytes of an 8-byte load are zeros).
  const __m128i zero = _mm_setzero_si128();
  __m128i acc = zero;
  const auto add_columns = [&](auto load) {
#pragma GCC unroll 8
    for (int y = 0; y < height; ++y) acc = _mm_add_epi64(acc, _mm_sad_epu8(load(p + y * stride + x), zero));
  };
  for (; x + 16 <= width; x += 16) add_columns([](const std::uint8_t* q) { return detail::load16(q); });
  if (x + 8 <= width) add_columns([](const std::uint8_t* q) { return detail::load8(q); }), x += 8;
  s = detail::lane_total(acc);
#elif defined(__ARM_NEON)
  uint32x4_t acc = vdupq_n_u32(0);
  const auto add_columns = [&](auto load) {
    for (int y0 = 0; y0 < height; y0 += detail::kNeonRowBlock) {
      const int y1 = std::min(height, y0 + detail::kNeonRowBlock);
      uint16x8_t a = vdupq_n_u16(0);
#pragma GCC unroll 8
      for (int y = y0; y < y1; ++y) a = vpadalq_u8(a, load(p + y * stride + x));
      acc = vpadalq_u16(acc, a);
    }
  };
  for (; x + 16 <= width; x += 16) add_columns([](const std::uint8_t* q) { return vld1q_u8(q); });
  if (x + 8 <= width)
    add_columns([](const std::uint8_t* q) { return vcombine_u8(vld1_u8(q), vdup_n_u8(0)); }), x += 8;
  s = detail::lane_total(acc);
#endif
  return x < width ? s + block_sum_portable(p + x, stride, width - x, height) : s;
}

/// background_side_portable() with the target's vector unit where there is one, the block taken
/// as by block_sum() except that 8 columns are made 16 with pixels of the level itself, which
/// are on the background side for either polarity: each adds the level to the sum and 1 to the
/// count, taken off at the end. SSE2 has no unsigned byte compare: the clamped pixels w = max(v, m)
/// (min for light dots) are summed by psadbw, the count is of w = v (all-ones compares
/// subtracted in byte lanes, 255 rows at most before psadbw sums them), and the side's sum is
/// the clamped sum − m · (n − count). NEON compares v with m directly and sums the clamped
/// pixels the same way.
template <bool Dark>
BackgroundSide background_side(const std::uint8_t* p, std::ptrdiff_t stride, int width, int height,
                               std::uint8_t level) {
  int x = 0, padding = 0;
#if defined(__SSE2__)
  constexpr int kRowBlock = 255;  // a byte lane's count
  static_assert(kRowBlock <= 255, "byte counts");
  const __m128i zero = _mm_setzero_si128(), m = _mm_set1_epi8(static_cast<char>(level));
  __m128i clamped = zero, count = zero;
  const auto add_columns = [&](auto load) {
    for (int y0 = 0; y0 < height; y0 += kRowBlock) {
      const int y1 = std::min(height, y0 + kRowBlock);
      __m128i c = zero;
#pragma GCC unroll 8
      for (int y = y0; y < y1; ++y) {
        const __m128i v = load(p + y * stride + x), w = Dark ? _mm_max_epu8(v, m) : _mm_min_epu8(v, m);
        clamped = _mm_add_epi64(clamped, _mm_sad_epu8(w, zero));
        c = _mm_sub_epi8(c, _mm_cmpeq_epi8(w, v));
      }
      count = _mm_add_epi64(count, _mm_sad_epu8(c, zero));
    }
  };
  for (; x + 16 <= width; x += 16) add_columns([](const std::uint8_t* q) { return detail::load16(q); });
  if (x + 8 <= width) {
    add_columns([&](const std::uint8_t* q) { return _mm_unpacklo_epi64(detail::load8(q), m); });
    x += 8, padding = 8 * height;
  }
  const std::uint32_t total_count = detail::lane_total(count), total_clamped = detail::lane_total(clamped);
#elif defined(__ARM_NEON)
  const uint8x16_t m = vdupq_n_u8(level);
  uint32x4_t clamped = vdupq_n_u32(0), count = vdupq_n_u32(0);
  const auto add_columns = [&](auto load) {
    for (int y0 = 0; y0 < height; y0 += detail::kNeonRowBlock) {
      const int y1 = std::min(height, y0 + detail::kNeonRowBlock);
      uint16x8_t s = vdupq_n_u16(0);
      uint8x16_t c = vdupq_n_u8(0);
#pragma GCC unroll 8
      for (int y = y0; y < y1; ++y) {
        const uint8x16_t v = load(p + y * stride + x);
        s = vpadalq_u8(s, Dark ? vmaxq_u8(v, m) : vminq_u8(v, m));
        c = vsubq_u8(c, Dark ? vcgeq_u8(v, m) : vcleq_u8(v, m));
      }
      clamped = vpadalq_u16(clamped, s), count = vpadalq_u16(count, vpaddlq_u8(c));
    }
  };
  for (; x + 16 <= width; x += 16) add_columns([](const std::uint8_t* q) { return vld1q_u8(q); });
  if (x + 8 <= width) {
    add_columns([&](const std::uint8_t* q) { return vcombine_u8(vld1_u8(q), vget_low_u8(m)); });
    x += 8, padding = 8 * height;
  }
  const std::uint32_t total_count = detail::lane_total(count), total_clamped = detail::lane_total(clamped);
#else
  const std::uint32_t total_count = 0, total_clamped = 0;
#endif
  // Modulo 2^32 all through: the padding's level and count off, then the level of every pixel
  // off the side (clamped to it) off.
  const auto pad = static_cast<std::uint32_t>(padding);
  BackgroundSide b;
  b.count = total_count - pad;
  b.sum = total_clamped - level * pad - level * (std::uint32_t(x) * std::uint32_t(height) - b.count);
  if (x == width) return b;
  const BackgroundSide rest = background_side_portable<Dark>(p + x, stride, width - x, height, level);
  return {b.sum + rest.sum, b.count + rest.count};
}

}  // namespace ibvs::vision
