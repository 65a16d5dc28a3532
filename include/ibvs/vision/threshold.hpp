// Gray-level histograms and Otsu's threshold (N. Otsu, 1979: the threshold that maximises the
// between-class variance of the two classes it splits the histogram into).
#pragma once

#include <array>
#include <cstdint>

#include "ibvs/vision/gray_image.hpp"

namespace ibvs::vision {

using Histogram = std::array<std::uint32_t, 256>;

/// Histogram of the pixels of `region` (already clipped to the image). One pass, no allocation.
inline void histogram(const GrayImageView& image, const Rect& region, Histogram& h) {
  h.fill(0);
  for (int y = region.y; y < region.bottom(); ++y) {
    const std::uint8_t* row = image.row(y);
    for (int x = region.x; x < region.right(); ++x) ++h[row[x]];
  }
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
