// Gray-level histograms and Otsu's threshold (N. Otsu, 1979: the threshold that maximises the
// between-class variance of the two classes it splits the histogram into).
#pragma once

#include <array>
#include <cstdint>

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
    for (; x + 4 <= region.right(); x += 4) ++part[0][row[x]], ++part[1][row[x + 1]], ++part[2][row[x + 2]], ++part[3][row[x + 3]];
    for (; x < region.right(); ++x) ++part[0][row[x]];
  }
  for (int i = 0; i < 256; ++i) h[std::size_t(i)] = part[0][std::size_t(i)] + part[1][std::size_t(i)] + part[2][std::size_t(i)] + part[3][std::size_t(i)];
}

/// Otsu's split of a histogram: the dark class is [0, threshold], the light one (threshold, 255].
struct OtsuSplit {
  int threshold = -1;     ///< -1 when the histogram has a single populated level
  double dark_mean = 0;   ///< mean gray level of each class
  double light_mean = 0;
};

inline OtsuSplit otsu(const Histogram& h) {
  double total = 0, sum = 0;
  for (int i = 0; i < 256; ++i) {
    total += h[i];
    sum += double(i) * h[i];
  }
  OtsuSplit best;
  if (total <= 0) return best;
  double w0 = 0, sum0 = 0, best_var = -1;
  for (int t = 0; t < 255; ++t) {
    w0 += h[t];
    sum0 += double(t) * h[t];
    const double w1 = total - w0;
    if (w0 <= 0) continue;
    if (w1 <= 0) break;
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    const double var = w0 * w1 * (m0 - m1) * (m0 - m1);  // between-class variance × total²
    if (var > best_var) {
      best_var = var;
      best = {t, m0, m1};
    }
  }
  return best;
}

}  // namespace ibvs::vision
