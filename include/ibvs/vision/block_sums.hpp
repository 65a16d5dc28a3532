// Sums over a block of pixels (width × height bytes, rows `stride` bytes apart): Σv, and the sum
// and count of the pixels on one side of a level. They are the local threshold's tile statistics
// (threshold.hpp). All come from clamped sums Σ max(v, m) (or Σ min(v, m)), a plain loop that GCC
// vectorises (SSE2, NEON): 16 columns at a time, each column summed down the rows in 16 bits
// (fixed-width element-wise adds of bytes), then the 16 column sums added in 32 bits.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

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

/// Σ max(v, m) over the block (Max), or Σ min(v, m).
template <bool Max> std::uint32_t clamped_sum(const std::uint8_t* p, std::ptrdiff_t stride,
                                              int width, int height, std::uint8_t m) {
  constexpr int kColumns = 16;
  constexpr int kRows = 257;  // a 16-bit column sum holds 257 · 255
  const auto clamp = [m](std::uint8_t v) { return Max ? std::max(v, m) : std::min(v, m); };
  std::uint32_t sum = 0;
  int x = 0;
  for (; x + kColumns <= width; x += kColumns)
    for (int y0 = 0; y0 < height; y0 += kRows) {
      const int y1 = std::min(height, y0 + kRows);
      std::array<std::uint16_t, kColumns> column{};
      for (int y = y0; y < y1; ++y) {
        const std::uint8_t* row = p + y * stride + x;
        for (std::size_t k = 0; k < kColumns; ++k)
          column[k] = std::uint16_t(column[k] + clamp(row[k]));
      }
      for (std::size_t k = 0; k < kColumns; ++k) sum += column[k];
    }
  if (x == width) return sum;
  for (int y = 0; y < height; ++y)
    for (int k = x; k < width; ++k) sum += clamp(p[y * stride + k]);
  return sum;
}

/// Σ of the block's pixels: Σ max(v, 0).
inline std::uint32_t block_sum(const std::uint8_t* p, std::ptrdiff_t stride, int width,
                               int height) {
  return clamped_sum<true>(p, stride, width, height, 0);
}

/// The block's pixels on the background side of `level` (BackgroundSide), without a compare
/// per pixel. Dark: max(v, m) − max(v, m − 1) is 1 for v < m and 0 otherwise, so
/// #(v < m) = Σ max(v, m) − Σ max(v, m − 1), and the side's sum is Σ max(v, m) − m · #(v < m).
/// Light, the same with min and m + 1: #(v > m) = Σ min(v, m + 1) − Σ min(v, m).
template <bool Dark> BackgroundSide background_side(const std::uint8_t* p, std::ptrdiff_t stride,
                                                    int width, int height, std::uint8_t level) {
  const std::uint32_t n = std::uint32_t(width) * std::uint32_t(height);
  const std::uint32_t at_level = clamped_sum<Dark>(p, stride, width, height, level);
  if (Dark ? level == 0 : level == 255) return {at_level, n};  // no pixel off the side
  const auto next = std::uint8_t(Dark ? level - 1 : level + 1);
  const std::uint32_t at_next = clamped_sum<Dark>(p, stride, width, height, next);
  const std::uint32_t off_side = Dark ? at_level - at_next : at_next - at_level;
  return {at_level - level * off_side, n - off_side};
}

}  // namespace ibvs::vision
