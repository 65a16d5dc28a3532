// Thresholds of the dot detector: gray-level histograms and Otsu's threshold (N. Otsu, 1979: the
// threshold that maximises the between-class variance of the two classes it splits the histogram
// into), and the local mode's tile thresholds, which follow an illumination gradient.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "ibvs/vision/block_sums.hpp"
#include "ibvs/vision/gray_image.hpp"

namespace ibvs::vision {

using Histogram = std::array<std::uint32_t, 256>;

/// Histogram of the pixels of `region` (already clipped to the image). One pass, no allocation.
/// Four partial histograms take consecutive pixels, so equal neighbours (a uniform background)
/// do not wait on each other's increment; they are added at the end.
inline void histogram(const GrayImageView& image, const Rect& region, Histogram& h) {
  std::array<Histogram, 4> part{};
  for (int y = region.y; y < region.bottom(); ++y) {
    const std::uint8_t* row = image.row(y);
    int x = region.x;
    for (; x + 4 <= region.right(); x += 4)
      for (std::size_t k = 0; k < 4; ++k) ++part[k][row[x + int(k)]];
    for (; x < region.right(); ++x) ++part[0][row[x]];
  }
  for (std::size_t i = 0; i < 256; ++i) h[i] = part[0][i] + part[1][i] + part[2][i] + part[3][i];
}

/// Otsu's split of a histogram: the dark class is [0, threshold], the light one (threshold, 255].
struct OtsuSplit {
  int threshold = -1;    ///< -1 when the histogram has a single populated level
  double dark_mean = 0;  ///< mean gray level of each class
  double light_mean = 0;
};

inline OtsuSplit otsu(const Histogram& h) {
  double total = 0;
  double sum = 0;
  for (int i = 0; i < 256; ++i) {
    total += h[i];
    sum += double(i) * h[i];
  }
  OtsuSplit best;
  if (total <= 0) return best;
  double w0 = 0;
  double sum0 = 0;
  double best_var = -1;
  for (int t = 0; t < 255; ++t) {
    w0 += h[t];
    sum0 += double(t) * h[t];
    const double w1 = total - w0;
    if (w0 <= 0) continue;
    if (w1 <= 0) break;
    const double m0 = sum0 / w0;
    const double m1 = (sum - sum0) / w1;
    const double var = w0 * w1 * (m0 - m1) * (m0 - m1);  // between-class variance × total²
    if (var > best_var) {
      best_var = var;
      best = {t, m0, m1};
    }
  }
  return best;
}

/// Where Otsu fails on a small dot in a noisy region: a dot of a few per cent of the pixels
/// splits the histogram less than the background's own noise does, and Otsu halves the
/// background instead. The background level is then the histogram's median m, its noise
/// σ = 1.4826·MAD (the median absolute deviation; the dot's few pixels barely move either), and
/// the dot's side begins max(3σ, min_contrast / 2) beyond m. Returns the threshold as otsu()
/// does (the dark class is [0, threshold]), or -1 when fewer than min_pixels lie on the dot's
/// side or it leaves the gray scale.
inline int tail_threshold(const Histogram& h, bool dark, int min_contrast, int min_pixels) {
  std::uint64_t total = 0;
  for (std::uint32_t n : h) total += n;
  if (total == 0) return -1;
  constexpr double kSigmas = 3;
  const std::uint64_t half = (total + 1) / 2;
  int median = 0;
  std::uint64_t below = h[0];  // pixels at or below median
  while (below < half) below += h[std::size_t(++median)];
  int mad = 0;  // the smallest d with half the pixels in [median − d, median + d]
  for (std::uint64_t within = h[std::size_t(median)]; within < half;) {
    ++mad;
    if (median - mad >= 0) within += h[std::size_t(median - mad)];
    if (median + mad <= 255) within += h[std::size_t(median + mad)];
  }
  const int offset = std::max(int(std::ceil(kSigmas * 1.4826 * mad)), (min_contrast + 1) / 2);
  const int first = dark ? median - offset : median + offset;  // the dot side's first level
  if (first < 0 || first > 255) return -1;
  std::uint64_t beyond = 0;
  for (int v = first; v >= 0 && v <= 255; v += dark ? -1 : 1) beyond += h[std::size_t(v)];
  if (beyond < std::uint64_t(std::max(1, min_pixels))) return -1;
  return dark ? first : first - 1;
}

/// The local mode's thresholds: a region cut into square tiles of 2^shift pixels from its
/// top-left corner (the last column and row of tiles may be narrower), one threshold per tile.
/// A tile's background level is the mean of its pixels on the background's side of the tile
/// mean; a tile takes the most background-like level of its 3×3 neighbourhood (so that a tile
/// inside a large dot borrows its neighbours' background), and its threshold is that level ∓
/// max(min_contrast, local_contrast × headroom), headroom being the distance to black (dark
/// dots) or white. Storage is fixed at construction.
class TileThresholds {
 public:
  /// Room for the tiles of a max_width × max_height region at tiles of 2^shift pixels.
  TileThresholds(int max_width, int max_height, int shift)
      : tiles_(capacity(max_width, max_height, clamp_shift(shift))),
        levels_(tiles_.size()),
        scratch_(tiles_.size()) {}

  /// The tile shifts honoured.
  static int clamp_shift(int shift) { return std::clamp(shift, 2, 8); }

  /// True when the tiles of `region` at 2^shift pixels fit the storage.
  bool fits(const Rect& region, int shift) const {
    const int T = 1 << shift;
    const auto nx = static_cast<std::size_t>((region.width + T - 1) / T);
    const auto ny = static_cast<std::size_t>((region.height + T - 1) / T);
    return nx * ny <= tiles_.size();
  }

  /// The thresholds of the tiles of `region` (in the image, fits()).
  void compute(const GrayImageView& image, const Rect& region, bool dark, int shift,
               int min_contrast, double local_contrast) {
    shift_ = shift;
    x0_ = region.x;
    y0_ = region.y;
    const int T = 1 << shift;
    nx_ = (region.width + T - 1) >> shift;
    ny_ = (region.height + T - 1) >> shift;
    for (int ty = 0; ty < ny_; ++ty)
      for (int tx = 0; tx < nx_; ++tx) {
        const int x = tx << shift;
        const int y = ty << shift;
        const int w = std::min(T, region.width - x);
        const int h = std::min(T, region.height - y);
        scratch_[index(tx, ty)] =
            background_level(image.row(y0_ + y) + x0_ + x, image.stride(), w, h, dark);
      }
    for (int ty = 0; ty < ny_; ++ty)
      for (int tx = 0; tx < nx_; ++tx) {
        int level = dark ? 0 : 255;
        for (int j = std::max(0, ty - 1); j <= std::min(ny_ - 1, ty + 1); ++j)
          for (int i = std::max(0, tx - 1); i <= std::min(nx_ - 1, tx + 1); ++i) {
            const int v = scratch_[index(i, j)];
            level = dark ? std::max(level, v) : std::min(level, v);
          }
        const int headroom = dark ? level : 255 - level;
        const int step = std::max(min_contrast, int(local_contrast * headroom));
        levels_[index(tx, ty)] = level;
        tiles_[index(tx, ty)] = dark ? level - step : level + step;
      }
  }

  /// The threshold at (x, y); outside the region, the nearest tile's.
  int at(int x, int y) const {
    const int tx = std::clamp((x - x0_) >> shift_, 0, nx_ - 1);
    return row(y)[tx];
  }

  /// The background level the threshold at (x, y) is taken from.
  int level_at(int x, int y) const {
    const int tx = std::clamp((x - x0_) >> shift_, 0, nx_ - 1);
    const int ty = std::clamp((y - y0_) >> shift_, 0, ny_ - 1);
    return levels_[index(tx, ty)];
  }

  /// The most contrasted pixel of `roi` against its tile's background level (dark: below it),
  /// and the contrast its tile's threshold asks there: why nothing passed.
  struct Contrast {
    int contrast = 0;
    int needed = 0;
  };
  Contrast strongest_contrast(const GrayImageView& image, const Rect& roi, bool dark) const {
    Contrast best{0, std::abs(level_at(roi.x, roi.y) - at(roi.x, roi.y))};
    for (int y = roi.y; y < roi.bottom(); ++y) {
      const std::uint8_t* row = image.row(y);
      for (int x = roi.x; x < roi.right(); ++x) {
        const int level = level_at(x, y);
        const int c = dark ? level - int(row[x]) : int(row[x]) - level;
        if (c > best.contrast) best = {c, std::abs(level - at(x, y))};
      }
    }
    return best;
  }

  /// The thresholds of the tile row that holds row y (the nearest one outside the region),
  /// indexed by tile column (x − x0()) >> shift().
  const int* row(int y) const {
    const int ty = std::clamp((y - y0_) >> shift_, 0, ny_ - 1);
    return &tiles_[index(0, ty)];
  }

  int shift() const { return shift_; }
  int x0() const { return x0_; }

 private:
  static std::size_t capacity(int max_width, int max_height, int shift) {
    return static_cast<std::size_t>((max_width >> shift) + 2) *
           static_cast<std::size_t>((max_height >> shift) + 2);
  }
  std::size_t index(int tx, int ty) const { return static_cast<std::size_t>(ty * nx_ + tx); }

  /// The mean of a tile's pixels on the background's side of the tile's mean.
  static int background_level(const std::uint8_t* p, std::ptrdiff_t stride, int w, int h,
                              bool dark) {
    const auto mean = static_cast<std::uint8_t>(block_sum(p, stride, w, h) / std::uint32_t(w * h));
    const BackgroundSide side = dark ? background_side<true>(p, stride, w, h, mean)
                                     : background_side<false>(p, stride, w, h, mean);
    return int(side.count ? side.sum / side.count : mean);
  }

  std::vector<int> tiles_;
  std::vector<int> levels_;   ///< each tile's background level, spread from its neighbours
  std::vector<int> scratch_;  ///< compute(): each tile's own background level
  int shift_ = 5;
  int x0_ = 0;
  int y0_ = 0;
  int nx_ = 1;
  int ny_ = 1;
};

}  // namespace ibvs::vision
