// Dot detection: threshold (fixed or Otsu), connected components in one pass over the pixels, and
// per blob its area, bounding box, second moments, ellipse fit and a sub-pixel centre from
// gray-level-weighted moments.
//
// Labelling is run-based: each row is cut into runs of foreground pixels, a run joins the
// components of the runs it touches in the row above (8-connectivity, union-find), and the
// integer moments (area, Σx, Σy, Σx², Σxy, Σy²) are summed per run in closed form. With one
// threshold for the region, background and run ends are found 16 pixels per test (one vector
// compare into a bit mask, foreground_bits.hpp); with the local mode's tiles, background is
// skipped 32 pixels at a time (one vectorized min or max). Only two rows of runs and a fixed
// table of components are kept: no label image, memory fixed at construction. detect_single()
// measures a region that holds one dot without labelling it (one run per row, touching rows).
//
// The sub-pixel centre of an accepted blob comes from a second, local look at the pixels of its
// box grown by `refine_margin`: the background is a plane fitted to the box's outer ring (which
// absorbs an illumination gradient), the dot level the mean of the blob's interior pixels (its
// contrast taken to the plane at their mean position), and
// each pixel's weight its estimated coverage w = (d − δ)/(C − 2δ) clamped to [0, 1], where d is
// its contrast to the background, C the dot's contrast, δ = k·σ a dead zone of k times the
// ring's noise. Without noise w is the anti-aliased coverage itself, so the weighted centroid is
// the centroid of the dot's image; the dead zone stops background noise from pulling the centre
// towards the box centre and saturation removes the interior's noise. Both distortions are
// symmetric in the contrast, so they shift a centrally symmetric image (an ellipse) not at all.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/LU>

#include "ibvs/types.hpp"
#include "ibvs/vision/block_sums.hpp"
#include "ibvs/vision/foreground_bits.hpp"
#include "ibvs/vision/gray_image.hpp"
#include "ibvs/vision/threshold.hpp"

namespace ibvs::vision {

enum class Polarity : std::uint8_t {
  dark_on_light,  ///< dark dots on a light target (the paper's black dots on white)
  light_on_dark,
};

enum class ThresholdMode : std::uint8_t {
  fixed,  ///< DetectorConfig::threshold
  otsu,   ///< Otsu's threshold of the searched region
  local,  ///< per tile, relative to the tile's background: survives illumination gradients
};

struct DetectorConfig {
  Polarity polarity = Polarity::dark_on_light;
  ThresholdMode threshold_mode = ThresholdMode::otsu;
  int threshold = 128;         ///< fixed mode: a dark dot's pixels are < threshold, a light one's > threshold
  int min_contrast = 20;       ///< Otsu: class means closer than this [gray level] make the region uniform
  int min_area = 5;            ///< [pixel] blobs outside [min_area, max_area] are rejected
  int max_area = 40000;
  double max_aspect = 4.0;     ///< semi-major / semi-minor of the moments' ellipse
  double min_ellipse_fit = 0.8;  ///< area / area of the moments' ellipse (or its inverse), 1 for an ellipse
  int tile_shift = 5;          ///< local mode: tiles of 2^tile_shift pixels (32)
  double local_contrast = 0.3;  ///< local mode: a dot differs from its tile's background by this fraction
  int refine_margin = 2;       ///< [pixel] box growth for the sub-pixel centre (more for blurred images; at most 16)
  double noise_dead_zone = 2.0;  ///< k of δ = k·σ
};

/// One detected dot. Moments are of the thresholded pixels, taken as unit squares.
template <class S> struct Blob {
  Vec2<S> centre = Vec2<S>::Zero();         ///< sub-pixel, gray-level weighted [pixel]
  Vec2<S> binary_centre = Vec2<S>::Zero();  ///< centroid of the thresholded pixels [pixel]
  int area = 0;                             ///< thresholded pixels
  Rect box;                                 ///< their bounding box
  S mu20 = S(0), mu11 = S(0), mu02 = S(0);  ///< central second moments / area [pixel²]
  S semi_major = S(0), semi_minor = S(0);   ///< of the ellipse with those moments [pixel]
  S ellipse_fit = S(0);                     ///< in (0, 1], 1 for a filled ellipse
  S contrast = S(0);                        ///< |dot level − background| [gray level]
  S background = S(0);                      ///< the background plane at the box centre [gray level]
};

enum class DetectionStatus : std::uint8_t {
  ok,                   ///< at least one blob
  no_blob,              ///< the region was searched and no blob passed the filters
  invalid_image,        ///< null data, non-positive size or stride < width
  empty_region,         ///< the region does not overlap the image
  region_too_wide,      ///< wider than the detector was built for
  region_too_tall,      ///< local mode or detect_single(): taller than the detector was built for
  uniform_region,       ///< Otsu found no two classes (an all-black or all-white region)
  too_many_components,  ///< more components than the table holds (a textured or noisy scene)
  too_many_blobs,       ///< more blobs than the output holds: the first ones are kept
  not_one_dot,          ///< detect_single(): the foreground is not one component of one run per row (or crosses the region, Otsu)
};

constexpr const char* to_string(DetectionStatus s) {
  switch (s) {
    case DetectionStatus::ok: return "ok";
    case DetectionStatus::no_blob: return "no_blob";
    case DetectionStatus::invalid_image: return "invalid_image";
    case DetectionStatus::empty_region: return "empty_region";
    case DetectionStatus::region_too_wide: return "region_too_wide";
    case DetectionStatus::region_too_tall: return "region_too_tall";
    case DetectionStatus::uniform_region: return "uniform_region";
    case DetectionStatus::too_many_components: return "too_many_components";
    case DetectionStatus::too_many_blobs: return "too_many_blobs";
    case DetectionStatus::not_one_dot: return "not_one_dot";
  }
  return "unknown";
}

/// Finds dots in a frame or a region of it. Every buffer is sized at construction; detect()
/// allocates nothing, throws nothing and prints nothing.
template <class S> class BlobDetector {
 public:
  /// max_height only bounds the local mode's tile grid and detect_single()'s regions.
  explicit BlobDetector(const DetectorConfig& config = {}, int max_width = 1920, int max_components = 8192,
                        int max_blobs = 64, int max_height = 1088)
      : config_(config), max_width_(std::max(1, max_width)), max_height_(std::max(1, max_height)) {
    config_.tile_shift = std::clamp(config_.tile_shift, 2, 8);
    tiles_.resize(static_cast<std::size_t>((max_width_ >> config_.tile_shift) + 2) *
                  static_cast<std::size_t>((max_height_ >> config_.tile_shift) + 2));
    tile_scratch_.resize(tiles_.size());
    threshold_row_.resize(static_cast<std::size_t>(max_width_));
    runs_a_.resize(static_cast<std::size_t>(max_width_ / 2 + 1));
    runs_b_.resize(runs_a_.size());
    row_runs_.resize(static_cast<std::size_t>(max_height_));
    components_.resize(static_cast<std::size_t>(std::max(1, max_components)));
    mask_.resize(3 * mask_stride());
    columns_.resize(3 * static_cast<std::size_t>(max_width_ + 2 * kMaxRefineMargin + kWeightBlock));
    blobs_.reserve(static_cast<std::size_t>(std::max(1, max_blobs)));
    max_blobs_ = std::max(1, max_blobs);
  }

  DetectorConfig& config() { return config_; }
  const DetectorConfig& config() const { return config_; }
  int max_width() const { return max_width_; }

  /// The blobs of the last detect() or detect_single(), in the order their first row was met.
  std::span<const Blob<S>> blobs() const { return {blobs_.data(), blobs_.size()}; }
  /// The threshold of the last detection (for a dark polarity, foreground is < this); -1 in local mode.
  int threshold() const { return threshold_; }

  DetectionStatus detect(const GrayImageView& image) { return detect(image, image.bounds()); }

  /// Detects in `region` (clipped to the image). A blob touching the region's edge is rejected:
  /// its centre would be biased by the cut.
  DetectionStatus detect(const GrayImageView& image, const Rect& region) {
    Rect roi;
    if (const DetectionStatus ds = prepare(image, region, roi); ds != DetectionStatus::ok) return ds;
    const bool dark = config_.polarity == Polarity::dark_on_light;
    if (!label(image, roi, dark)) return DetectionStatus::too_many_components;
    DetectionStatus status = collect_blobs(image, roi, dark);
    // Under an illumination gradient Otsu can split the shaded background from the lit one: the
    // dots then lie inside a foreground component that crosses the region, and nothing is found.
    // Split the foreground class again (Otsu on its part of the histogram), a bounded number of
    // times. A dot cut by the region's edge does not cross it, so it stays rejected.
    for (int again = 0; again < kMaxResplits && status == DetectionStatus::no_blob &&
                        config_.threshold_mode == ThresholdMode::otsu && crosses_region(roi);
         ++again) {
      for (int v = 0; v < 256; ++v)
        if (!is_foreground(std::uint8_t(v), threshold_, dark)) histogram_[std::size_t(v)] = 0;
      if (!set_otsu_threshold(dark)) break;
      if (!label(image, roi, dark)) return DetectionStatus::too_many_components;
      status = collect_blobs(image, roi, dark);
    }
    return status;
  }

  DetectionStatus detect_single(const GrayImageView& image) { return detect_single(image, image.bounds()); }

  /// Detects the one dot a region is expected to hold (a tracker's window around its
  /// prediction) without labelling it: the region's foreground must be one run per row, the runs
  /// of consecutive rows touching (8-connected), so that it is one component. That component is
  /// then filtered and refined as detect() does, and gives the same blob and status (ok or
  /// no_blob) detect() gives for this region. not_one_dot when the foreground is not one such
  /// component (two blobs, a ragged edge, a ring), or, in Otsu mode, is one that crosses the
  /// region (detect() would split the foreground class again): detect() tells more.
  /// region_too_tall for regions taller than the detector's max_height.
  DetectionStatus detect_single(const GrayImageView& image, const Rect& region) {
    if (image.valid() && region.clipped_to(image.bounds()).height > static_cast<int>(row_runs_.size())) {
      blobs_.clear();
      return DetectionStatus::region_too_tall;
    }
    Rect roi;
    if (const DetectionStatus ds = prepare(image, region, roi); ds != DetectionStatus::ok) return ds;
    const bool dark = config_.polarity == Polarity::dark_on_light;
    if (local_) return dark ? single_pass<true, true>(image, roi) : single_pass<false, true>(image, roi);
    return dark ? single_pass<true, false>(image, roi) : single_pass<false, false>(image, roi);
  }

 private:
  struct Run {
    int x0, x1, component;  // [x0, x1)
  };
  struct Component {
    int parent;
    std::int64_t area, sx, sy, sxx, sxy, syy;
    int x0, y0, x1, y1;  // inclusive box
  };

  /// Clips `region` to the image into `roi` and sets the threshold for it (threshold_, or the
  /// local mode's tiles); ok, or why nothing can be detected there.
  DetectionStatus prepare(const GrayImageView& image, const Rect& region, Rect& roi) {
    blobs_.clear();
    if (!image.valid()) return DetectionStatus::invalid_image;
    roi = region.clipped_to(image.bounds());
    if (roi.empty()) return DetectionStatus::empty_region;
    if (roi.width > max_width_) return DetectionStatus::region_too_wide;
    const bool dark = config_.polarity == Polarity::dark_on_light;
    if (config_.threshold_mode == ThresholdMode::otsu) {
      histogram(image, roi, histogram_);
      if (!set_otsu_threshold(dark)) return DetectionStatus::uniform_region;
    } else if (config_.threshold_mode == ThresholdMode::local) {
      config_.tile_shift = std::clamp(config_.tile_shift, 2, 8);
      const int T = 1 << config_.tile_shift;
      const std::size_t need = static_cast<std::size_t>((roi.width + T - 1) / T) * static_cast<std::size_t>((roi.height + T - 1) / T);
      if (roi.height > max_height_ || need > tiles_.size()) return DetectionStatus::region_too_tall;
      local_thresholds(image, roi, dark);
      threshold_ = -1;
    } else {
      threshold_ = std::clamp(config_.threshold, 0, 256);
    }
    local_ = config_.threshold_mode == ThresholdMode::local;
    return DetectionStatus::ok;
  }

  /// The threshold that applies at (x, y).
  int threshold_at(int x, int y) const {
    if (!local_) return threshold_;
    const int tx = std::clamp((x - tile_x0_) >> config_.tile_shift, 0, tile_nx_ - 1);
    const int ty = std::clamp((y - tile_y0_) >> config_.tile_shift, 0, tile_ny_ - 1);
    return tiles_[static_cast<std::size_t>(ty * tile_nx_ + tx)];
  }
  static bool is_foreground(std::uint8_t v, int t, bool dark) { return dark ? int(v) < t : int(v) > t; }
  bool is_foreground(std::uint8_t v, int x, int y, bool dark) const { return is_foreground(v, threshold_at(x, y), dark); }

  /// refine()'s interior loop runs over whole blocks of this many columns (one SSE or NEON byte vector).
  static constexpr int kMaskBlock = 16;
  /// A mask row: a leading zero, the box widened by one column on each side, zeros up to a whole block and one more.
  std::size_t mask_stride() const { return static_cast<std::size_t>(max_width_) + 2 + kMaskBlock + 2; }

  /// out[i] = 1 where pixel (x0 + i, y) is foreground, for i in [0, width). In local mode a
  /// tile's stretch of the row at a time, each with its one threshold (a vector compare).
  void foreground_mask(const GrayImageView& image, int y, int x0, int width, bool dark, std::uint8_t* out) const {
    const std::uint8_t* row = image.row(y) + x0;
    if (!local_) return foreground_mask(row, width, threshold_, dark, out);
    for (int i = 0; i < width;) {
      // threshold_at() clamps to the grid: the first and last tiles reach the region's edges.
      const int tx = std::clamp((x0 + i - tile_x0_) >> config_.tile_shift, 0, tile_nx_ - 1);
      const int end = tx == tile_nx_ - 1 ? width : std::min(width, tile_x0_ + ((tx + 1) << config_.tile_shift) - x0);
      foreground_mask(row + i, end - i, threshold_at(x0 + i, y), dark, out + i);
      i = end;
    }
  }
  /// out[i] = 1 where row[i] is foreground for threshold t, for i in [0, n).
  static void foreground_mask(const std::uint8_t* row, int n, int t, bool dark, std::uint8_t* out) {
    if (dark) {
      for (int i = 0; i < n; ++i) out[i] = int(row[i]) < t;
    } else {
      for (int i = 0; i < n; ++i) out[i] = int(row[i]) > t;
    }
  }

  /// Local mode: per tile the background level (the mean of the pixels on the background's side
  /// of the tile mean), spread to the 3×3 neighbouring tiles (so a tile inside a large dot
  /// borrows its neighbours' background), then threshold = background ∓ max(min_contrast,
  /// local_contrast × headroom). Each tile is read twice, the second time from cache
  /// (block_sums.hpp), then a pass over the tiles.
  void local_thresholds(const GrayImageView& image, const Rect& roi, bool dark) {
    const int sh = config_.tile_shift, T = 1 << sh;
    tile_x0_ = roi.x, tile_y0_ = roi.y;
    tile_nx_ = (roi.width + T - 1) >> sh, tile_ny_ = (roi.height + T - 1) >> sh;
    for (int ty = 0; ty < tile_ny_; ++ty)
      for (int tx = 0; tx < tile_nx_; ++tx) {
        const int x0 = tx << sh, y0 = ty << sh, w = std::min(T, roi.width - x0), h = std::min(T, roi.height - y0);
        const std::uint8_t* p = image.row(roi.y + y0) + roi.x + x0;
        const auto mean = static_cast<std::uint8_t>(block_sum(p, image.stride(), w, h) / std::uint32_t(w * h));
        const BackgroundSide side = dark ? background_side<true>(p, image.stride(), w, h, mean)
                                         : background_side<false>(p, image.stride(), w, h, mean);
        tile_scratch_[static_cast<std::size_t>(ty * tile_nx_ + tx)] = int(side.count ? side.sum / side.count : mean);
      }
    for (int ty = 0; ty < tile_ny_; ++ty)
      for (int tx = 0; tx < tile_nx_; ++tx) {
        int bg = dark ? 0 : 255;
        for (int j = std::max(0, ty - 1); j <= std::min(tile_ny_ - 1, ty + 1); ++j)
          for (int i = std::max(0, tx - 1); i <= std::min(tile_nx_ - 1, tx + 1); ++i) {
            const int v = tile_scratch_[static_cast<std::size_t>(j * tile_nx_ + i)];
            bg = dark ? std::max(bg, v) : std::min(bg, v);
          }
        const int headroom = dark ? bg : 255 - bg;
        const int step = std::max(config_.min_contrast, int(config_.local_contrast * headroom));
        tiles_[static_cast<std::size_t>(ty * tile_nx_ + tx)] = dark ? bg - step : bg + step;
      }
    // A dark dot's test v < t is v < min(t, 255) for t ≤ 255, a light dot's v > t is v > max(t, 0)
    // for t ≥ 0: then the row scans can take every pixel's threshold as a byte. Always so unless
    // min_contrast and local_contrast are both negative.
    const auto [lo, hi] = std::minmax_element(tiles_.begin(), tiles_.begin() + tile_nx_ * tile_ny_);
    tile_thresholds_fit_bytes_ = dark ? *hi <= 255 : *lo >= 0;
    threshold_row_tile_ = -1;
  }

  int find(int i) {
    while (components_[static_cast<std::size_t>(i)].parent != i) {
      Component& c = components_[static_cast<std::size_t>(i)];
      c.parent = components_[static_cast<std::size_t>(c.parent)].parent;  // path halving
      i = c.parent;
    }
    return i;
  }

  void merge(int into, int from) {
    Component& a = components_[static_cast<std::size_t>(into)];
    Component& b = components_[static_cast<std::size_t>(from)];
    a.area += b.area, a.sx += b.sx, a.sy += b.sy, a.sxx += b.sxx, a.sxy += b.sxy, a.syy += b.syy;
    a.x0 = std::min(a.x0, b.x0), a.y0 = std::min(a.y0, b.y0), a.x1 = std::max(a.x1, b.x1), a.y1 = std::max(a.y1, b.y1);
    b.parent = into;
  }

  /// Pixels tested at once when skipping background: the tiles of the local mode are at least
  /// this wide (tile_shift ≥ 5), so a block spans at most two of them.
  static constexpr int kBlock = 32;

  /// True when no pixel of p[0, kBlock) is foreground for threshold t. A fixed-length min (max)
  /// reduction: the compiler turns it into a few vector instructions (SSE2, NEON).
  static bool block_is_background(const std::uint8_t* p, int t, bool dark) {
    std::uint8_t lo = 255, hi = 0;
    for (int k = 0; k < kBlock; ++k) lo = std::min(lo, p[k]), hi = std::max(hi, p[k]);
    return dark ? int(lo) >= t : int(hi) <= t;
  }

  /// One pass over the region: runs, union-find, integer moments. With one threshold for the
  /// region the runs are found 16 pixels per test; with the local mode's tiles background is
  /// skipped a block at a time and the blocks holding foreground are scanned pixel by pixel
  /// (RowScan).
  bool label(const GrayImageView& image, const Rect& roi, bool dark) {
    if (local_) return dark ? label_pass<true, true>(image, roi) : label_pass<false, true>(image, roi);
    return dark ? label_pass<true, false>(image, roi) : label_pass<false, false>(image, roi);
  }

  template <bool Dark, bool Local> bool label_pass(const GrayImageView& image, const Rect& roi) {
    n_components_ = 0;
    Run* prev = runs_a_.data();
    Run* cur = runs_b_.data();
    int n_prev = 0;
    for (int y = roi.y; y < roi.bottom(); ++y) {
      const RowScan<Dark, Local> scan = row_scan<Dark, Local>(image, y);
      int n_cur = 0, p = 0;
      const int end = roi.right();
      // Run [a, b) of row y: joins the components of the runs it touches in the row above.
      const auto add_run = [&](int a, int b) {
        int label = -1;
        while (p < n_prev && prev[p].x1 < a) ++p;
        for (int j = p; j < n_prev && prev[j].x0 <= b; ++j) {
          const int r = find(prev[j].component);
          if (label < 0) label = r;
          else if (r != label) {
            if (r < label) {
              merge(r, label);
              label = r;
            } else {
              merge(label, r);
            }
          }
        }
        if (label < 0) {
          if (n_components_ == static_cast<int>(components_.size())) return false;
          label = n_components_++;
          components_[static_cast<std::size_t>(label)] = Component{label, 0, 0, 0, 0, 0, 0, a, y, b - 1, y};
        }
        add_run_moments(components_[static_cast<std::size_t>(label)], a, b, y);
        cur[n_cur++] = Run{a, b, label};
        return true;
      };
      for (int x = scan.next_foreground(roi.x, end); x < end; x = scan.next_foreground(x, end)) {
        const int a = x;
        x = scan.run_end(x, end);
        if (!add_run(a, x)) return false;
      }
      std::swap(prev, cur);
      n_prev = n_cur;
    }
    return true;
  }

  /// Σ k and Σ k² over k = 0 .. m, in closed form (0 for m = −1).
  static constexpr std::int64_t sum_to(std::int64_t m) { return m * (m + 1) / 2; }
  static constexpr std::int64_t sum_of_squares_to(std::int64_t m) { return m * (m + 1) * (2 * m + 1) / 6; }

  /// Adds run [a, b) of row y to a component: its integer moments in closed form, its box.
  [[gnu::always_inline]] static void add_run_moments(Component& c, int a, int b, int y) {
    // Over x = a + k, k = 0 .. n − 1: Σx = n·a + Σk and Σx² = n·a·(a + n − 1) + Σk².
    const std::int64_t n = b - a, na = n * a, s1 = na + sum_to(n - 1);
    c.area += n, c.sx += s1, c.sy += n * y, c.sxx += na * (b - 1) + sum_of_squares_to(n - 1), c.sxy += s1 * y,
        c.syy += n * std::int64_t(y) * y;
    c.x0 = std::min(c.x0, a), c.x1 = std::max(c.x1, b - 1), c.y1 = y;
  }

  /// detect_single()'s pass: each row's run (rejecting a second run, a gap between rows or runs
  /// of consecutive rows that do not touch), the moments, then the interior sums refine() needs,
  /// taken from the runs in closed form (a pixel is interior when it and its 4 neighbours are
  /// foreground: the intersection of its row's run, narrowed by one pixel, with the runs above
  /// and below) instead of from foreground masks.
  template <bool Dark, bool Local> DetectionStatus single_pass(const GrayImageView& image, const Rect& roi) {
    const auto run_of = [&](int y) -> Run& { return row_runs_[static_cast<std::size_t>(y - roi.y)]; };
    Component c{};
    int first = -1, last = -1;  // the rows with foreground
    for (int y = roi.y; y < roi.bottom(); ++y) {
      const RowScan<Dark, Local> scan = row_scan<Dark, Local>(image, y);
      const int end = roi.right();
      const int a = scan.next_foreground(roi.x, end);
      if (a == end) continue;
      const int b = scan.run_end(a, end);
      if (scan.next_foreground(b, end) != end) return DetectionStatus::not_one_dot;
      if (first < 0) {
        first = y;
        c.x0 = a, c.y0 = y, c.x1 = b - 1;
      } else if (last != y - 1 || run_of(y - 1).x1 < a || run_of(y - 1).x0 > b) {
        return DetectionStatus::not_one_dot;  // a gap, or runs that do not touch (label()'s test)
      }
      last = y;
      run_of(y) = Run{a, b, 0};
      add_run_moments(c, a, b, y);
    }
    if (first < 0) return DetectionStatus::no_blob;
    Blob<S> blob;
    if (!describe(c, roi, blob)) {
      // Otsu's split in the shaded background (see detect()): detect() splits again, this does not.
      const bool split_again = config_.threshold_mode == ThresholdMode::otsu && crosses(c, roi);
      return split_again ? DetectionStatus::not_one_dot : DetectionStatus::no_blob;
    }
    const Rect g = refine_box(image, blob.box);
    InteriorSums interior;
    for (int y = first + 1; y < last; ++y) {
      const int x0 = std::max({run_of(y).x0 + 1, run_of(y - 1).x0, run_of(y + 1).x0});
      const int x1 = std::min({run_of(y).x1 - 1, run_of(y - 1).x1, run_of(y + 1).x1});
      if (x1 <= x0) continue;
      const std::int64_t n = x1 - x0;
      interior.n += n;
      interior.v += block_sum(image.row(y) + x0, image.stride(), x1 - x0, 1);
      interior.x += n * (x0 - g.x) + sum_to(n - 1);  // Σ (x − g.x) over x0 .. x1 − 1
      interior.y += n * (y - g.y);
    }
    refine(image, Dark, blob, g, interior);
    blobs_.push_back(blob);
    return DetectionStatus::ok;
  }

  /// One row's foreground test, the threshold fixed or per tile (compile-time), and the scans
  /// label_pass() and single_pass() make with it.
  template <bool Dark, bool Local> struct RowScan {
    const std::uint8_t* row;
    const int* tile_row;  ///< Local: this row's tile thresholds, the region's origin being the grid's
    int shift, x_origin, global;
    bool blocks;  ///< whole blocks of background may be skipped (Local: tiles at least kBlock wide)
    /// With one threshold for the region, as a byte (dark: foreground ≤ it, light: > it), or
    /// (Local) each pixel's own tile threshold as a byte (the detector's test: dark < it, light
    /// > it), the scans test 16 pixels at a time (foreground_bits16(),
    /// foreground_bits16_of_thresholds()), background and run ends alike.
    bool bits16;
    std::uint8_t threshold_byte;
    const std::uint8_t* threshold_bytes;  ///< Local, bits16: column x's threshold at [x − x_origin]

    int threshold_of(int at) const {
      if constexpr (Local) return tile_row[(at - x_origin) >> shift];
      else return global;
    }
    bool fg(int at) const { return is_foreground(row[at], threshold_of(at), Dark); }
    /// The threshold under which a whole block [at, at + kBlock) is background (its two tiles').
    int block_threshold(int at) const {
      if constexpr (!Local) return global;
      const int t0 = threshold_of(at), t1 = threshold_of(at + kBlock - 1);
      return Dark ? std::max(t0, t1) : std::min(t0, t1);
    }
    /// Bit k of the result is set when pixel at + k is foreground (k < 16). Needs `bits16`.
    std::uint32_t fg_bits(int at) const {
      if constexpr (Local) return foreground_bits16_of_thresholds<Dark>(row + at, threshold_bytes + (at - x_origin));
      else return foreground_bits16<Dark>(row + at, threshold_byte);
    }
    /// The first pixel in [x, end) whose foreground test is Want, or end.
    template <bool Want> int next_with(int x, int end) const {
      if (bits16) {
        const auto want = [&](int at) { return Want ? fg_bits(at) : ~fg_bits(at) & 0xFFFFu; };
        for (; x + 16 <= end; x += 16)
          if (const std::uint32_t w = want(x)) return x + std::countr_zero(w);
        // The last pixels: the 16 that end at `end`, those before x shifted out (Local: within the grid).
        if (x < end && end - 16 >= (Local ? x_origin : 0)) {
          const std::uint32_t w = want(end - 16) >> (x - (end - 16));
          return w ? x + std::countr_zero(w) : end;
        }
      }
      while (x < end && fg(x) != Want) ++x;
      return x;
    }
    /// The first foreground pixel in [x, end), or end; background skipped 16 pixels (bits16) or a
    /// block (per-pixel tests) at a time.
    int next_foreground(int x, int end) const {
      if (bits16) return next_with<true>(x, end);
      while (x < end) {
        if (blocks && x + kBlock <= end && block_is_background(row + x, block_threshold(x), Dark)) {
          x += kBlock;
          continue;
        }
        const int stop = std::min(end, x + kBlock);
        x = next_with<true>(x, stop);
        if (x < stop) return x;
      }
      return end;
    }
    /// One past the last pixel of the foreground run that starts at x (x itself when it is background).
    int run_end(int x, int end) const { return next_with<false>(x, end); }
  };

  template <bool Dark, bool Local> RowScan<Dark, Local> row_scan(const GrayImageView& image, int y) {
    const int tile_y = Local ? std::min((y - tile_y0_) >> config_.tile_shift, tile_ny_ - 1) : 0;
    const int* tile_row = Local ? &tiles_[static_cast<std::size_t>(tile_y * tile_nx_)] : nullptr;
    // One threshold: dark v < t ⇔ v ≤ t − 1 for t ≥ 1; light v > t as a byte for t ≤ 254;
    // otherwise no pixel is foreground and the scalar test says so. Tiles: see local_thresholds().
    const int t = threshold_;
    const bool bits16 = Local ? tile_thresholds_fit_bytes_ : (Dark ? t >= 1 : t <= 254);
    const auto threshold_byte = static_cast<std::uint8_t>(std::clamp(Dark ? t - 1 : t, 0, 255));
    if (Local && bits16 && tile_y != threshold_row_tile_) {
      // Each column's threshold, for the rows of this tile row (built once per tile row).
      const int T = 1 << config_.tile_shift;
      std::uint8_t* bytes = threshold_row_.data();
      for (int tx = 0, x0 = 0; tx < tile_nx_; ++tx, x0 += T)
        std::fill(bytes + x0, bytes + std::min(x0 + T, max_width_), static_cast<std::uint8_t>(std::clamp(tile_row[tx], 0, 255)));
      threshold_row_tile_ = tile_y;
    }
    return {image.row(y), tile_row, config_.tile_shift, tile_x0_, t, !Local || config_.tile_shift >= 5, bits16,
            threshold_byte, threshold_row_.data()};
  }

  /// refine()'s per-pixel weights and their column sums are computed in float whatever S; the
  /// sums over the columns, and the centre, in S. The weights come from 8-bit pixels and lie in
  /// [0, 1], a column's running sums below H(H + 1)/2 for a box of H rows; float's rounding
  /// (2^-24 of a value) is far below what the pixels' noise leaves of a centre. Measured against
  /// double weights: on the benchmarks' 64 tracked frames and 10 full-frame detections the double
  /// centres moved by at most 3e-7 px, on 400 rendered dots of radius 3-20 px by 4.5e-7 px, and
  /// by 1.2e-6 px at radius 59 px (it grows with the box); they are ~0.01 px from the truth.
  /// Double weights would give the double detector twice the vector work (two doubles per SSE2
  /// register against four floats) for nothing.
  using Weight = float;
  /// refine()'s weight loop runs over whole blocks of this many columns (two SSE float vectors).
  /// 32-bit ARM GCC keeps float loops off NEON unless -ffast-math (NEON flushes denormals): the
  /// loop is scalar there, and padding would only add pixels.
#if defined(__arm__) && !defined(__FAST_MATH__)
  static constexpr int kWeightBlock = 1;
#else
  static constexpr int kWeightBlock = 8;
#endif
  /// The largest DetectorConfig::refine_margin honoured (refine()'s column sums are sized for it).
  static constexpr int kMaxRefineMargin = 16;

  /// Otsu mode: how many times a foreground class that crosses the region is split again.
  static constexpr int kMaxResplits = 2;

  /// threshold_ from Otsu's split of histogram_; false when its two classes are not
  /// min_contrast apart (a uniform region).
  bool set_otsu_threshold(bool dark) {
    const OtsuSplit split = otsu(histogram_);
    if (split.threshold < 0 || split.light_mean - split.dark_mean < double(config_.min_contrast)) return false;
    threshold_ = dark ? split.threshold + 1 : split.threshold;
    return true;
  }

  /// A component touching the region's edge (its centre would be biased by the cut).
  static bool touches_edge(const Component& c, const Rect& roi) {
    return c.x0 <= roi.x || c.y0 <= roi.y || c.x1 >= roi.right() - 1 || c.y1 >= roi.bottom() - 1;
  }

  /// Describes, filters and refines the labelled components into blobs_.
  DetectionStatus collect_blobs(const GrayImageView& image, const Rect& roi, bool dark) {
    for (int i = 0; i < n_components_; ++i) {
      const Component& c = components_[static_cast<std::size_t>(i)];
      if (c.parent != i) continue;
      Blob<S> blob;
      if (!describe(c, roi, blob)) continue;
      if (static_cast<int>(blobs_.size()) == max_blobs_) return DetectionStatus::too_many_blobs;
      refine(image, dark, blob);
      blobs_.push_back(blob);
    }
    return blobs_.empty() ? DetectionStatus::no_blob : DetectionStatus::ok;
  }

  /// True when a labelled component touches the region's edge and spans at least 3/4 of its
  /// width or height (noise may cut a few pixels off a shaded background's corner). A dot cut by
  /// the edge spans at most its diameter, and the tracker's windows (default window_factor) are
  /// 1.5 diameters + 6 px and more.
  bool crosses_region(const Rect& roi) const {
    for (int i = 0; i < n_components_; ++i) {
      const Component& c = components_[static_cast<std::size_t>(i)];
      if (c.parent == i && crosses(c, roi)) return true;
    }
    return false;
  }
  static bool crosses(const Component& c, const Rect& roi) {
    return touches_edge(c, roi) && (4 * (c.x1 - c.x0 + 1) >= 3 * roi.width || 4 * (c.y1 - c.y0 + 1) >= 3 * roi.height);
  }

  /// Moments, shape and filters of a component; false when it is rejected.
  bool describe(const Component& c, const Rect& roi, Blob<S>& blob) const {
    if (c.area < config_.min_area || c.area > config_.max_area) return false;
    if (touches_edge(c, roi)) return false;
    const double A = double(c.area), mx = double(c.sx) / A, my = double(c.sy) / A;
    // Central moments of unit squares: the discrete ones plus each square's own 1/12.
    const double m20 = double(c.sxx) / A - mx * mx + 1.0 / 12, m02 = double(c.syy) / A - my * my + 1.0 / 12;
    const double m11 = double(c.sxy) / A - mx * my;
    const double half_tr = 0.5 * (m20 + m02), disc = std::sqrt(std::max(0.0, 0.25 * (m20 - m02) * (m20 - m02) + m11 * m11));
    const double l1 = half_tr + disc, l2 = std::max(1e-12, half_tr - disc);
    const double a = 2 * std::sqrt(l1), b = 2 * std::sqrt(l2);  // a filled ellipse has μ20/A = a²/4
    const double ellipse_area = M_PI * a * b;
    const double fit = std::min(A, ellipse_area) / std::max(A, ellipse_area);
    if (a / b > config_.max_aspect || fit < config_.min_ellipse_fit) return false;
    blob.area = int(c.area);
    blob.box = Rect{c.x0, c.y0, c.x1 - c.x0 + 1, c.y1 - c.y0 + 1};
    blob.binary_centre = Vec2<S>(S(mx), S(my));
    blob.centre = blob.binary_centre;
    blob.mu20 = S(m20), blob.mu11 = S(m11), blob.mu02 = S(m02);
    blob.semi_major = S(a), blob.semi_minor = S(b);
    blob.ellipse_fit = S(fit);
    return true;
  }

  /// The background plane I ≈ a + b·X + c·Y of a box's outer ring (X, Y relative to the box's
  /// corner), by least squares, and the ring's noise σ (RMS residual to the plane). The sums are
  /// integers, exact, and taken in closed form where they are geometry; the 3×3 normal equations
  /// are solved in double whatever S (once per blob: the sums pass float's 24-bit mantissa), and
  /// the residual comes from the same sums: Σr² = ΣI² − 2·pᵀ·rhs + pᵀ·M·p.
  struct RingPlane {
    Vec3<S> plane;
    S sigma;
  };
  static RingPlane fit_ring_plane(const GrayImageView& image, const Rect& g) {
    const std::int64_t W = g.width, H = g.height;
    std::int64_t n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, si = 0, sxi = 0, syi = 0, sii = 0;
    const auto add_row = [&](std::int64_t Y) {  // the whole row Y
      const std::uint8_t* p = image.row(g.y + int(Y)) + g.x;
      std::int64_t i0 = 0, i1 = 0, i2 = 0;
      for (int X = 0; X < int(W); ++X) i0 += p[X], i1 += std::int64_t(X) * p[X], i2 += std::int64_t(p[X]) * p[X];
      n += W, sx += sum_to(W - 1), sy += W * Y, sxx += sum_of_squares_to(W - 1), sxy += Y * sum_to(W - 1),
          syy += W * Y * Y;
      si += i0, sxi += i1, syi += Y * i0, sii += i2;
    };
    const auto add_column = [&](std::int64_t X) {  // rows 1 .. H − 2 of column X
      std::int64_t i0 = 0, i1 = 0, i2 = 0;
      for (int Y = 1; Y < int(H) - 1; ++Y) {
        const std::int64_t v = image.row(g.y + Y)[g.x + int(X)];
        i0 += v, i1 += std::int64_t(Y) * v, i2 += v * v;
      }
      const std::int64_t m = std::max<std::int64_t>(0, H - 2);
      n += m, sx += m * X, sy += sum_to(m), sxx += m * X * X, sxy += X * sum_to(m), syy += sum_of_squares_to(m);
      si += i0, sxi += X * i0, syi += i1, sii += i2;
    };
    add_row(0);
    if (H > 1) add_row(H - 1);
    add_column(0);
    if (W > 1) add_column(W - 1);
    Eigen::Matrix3d M;
    M << double(n), double(sx), double(sy), double(sx), double(sxx), double(sxy), double(sy), double(sxy), double(syy);
    const Eigen::Vector3d rhs{double(si), double(sxi), double(syi)};
    Eigen::Vector3d p(rhs(0) / double(n), 0.0, 0.0);
    const double N = double(n);
    if (std::abs(M.determinant()) > 1e-6 * N * N * N) p = M.inverse() * rhs;
    const double residual = double(sii) - 2 * p.dot(rhs) + p.dot(M * p);
    return {p.cast<S>(), S(std::sqrt(std::max(0.0, residual) / N))};
  }

  /// Sums over a blob's interior pixels (foreground, and so are their 4 neighbours): count,
  /// gray levels, and coordinates relative to the grown box's corner.
  struct InteriorSums {
    std::int64_t n = 0, v = 0, x = 0, y = 0;
  };

  /// The box refine() looks at: the blob's, grown by refine_margin, in the image.
  Rect refine_box(const GrayImageView& image, const Rect& box) const {
    const int margin = std::clamp(config_.refine_margin, 0, kMaxRefineMargin);
    return Rect{box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin}.clipped_to(image.bounds());
  }

  /// The interior sums of the pixels of `box` from foreground masks. The masks of three rows roll
  /// over the box's columns widened by one (in the image: blobs do not touch the region's edge);
  /// each mask has a zero before it and zeros after it, so the columns next to the widened box
  /// are never interior, and like refine()'s weights the rows run to whole blocks of kMaskBlock
  /// columns when the image is that wide.
  InteriorSums interior_sums(const GrayImageView& image, bool dark, const Rect& box, const Rect& g) {
    const int mask_x0 = box.x - 1, mask_width = box.width + 2;
    const int mask_padded = (mask_width + kMaskBlock - 1) / kMaskBlock * kMaskBlock;
    const int mask_run = mask_x0 + mask_padded <= image.width() ? mask_padded : mask_width;
    std::uint8_t* above = mask_.data() + 1;
    std::uint8_t* here = above + mask_stride();
    std::uint8_t* below = here + mask_stride();
    const auto mask_row = [&](int y, std::uint8_t* out) {
      foreground_mask(image, y, mask_x0, mask_run, dark, out);
      std::fill(out + mask_width, out + mask_run + 1, std::uint8_t(0));
    };
    above[-1] = here[-1] = below[-1] = 0;
    mask_row(box.y - 1, above);
    mask_row(box.y, here);
    InteriorSums sums;
    std::int64_t columns = 0;  // Σ (x − mask_x0)
    for (int y = box.y; y < box.bottom(); ++y) {
      mask_row(y + 1, below);
      const std::uint8_t* row = image.row(y) + mask_x0;
      std::int32_t row_n = 0, row_v = 0, row_x = 0;
      for (int i = 0; i < mask_run; ++i) {
        const std::int32_t in = here[i] & here[i - 1] & here[i + 1] & above[i] & below[i];
        row_n += in, row_v += in * row[i], row_x += in * i;
      }
      sums.n += row_n, sums.v += row_v, columns += row_x, sums.y += std::int64_t(row_n) * (y - g.y);
      std::uint8_t* t = above;
      above = here, here = below, below = t;
    }
    sums.x = columns + sums.n * (mask_x0 - g.x);
    return sums;
  }

  void refine(const GrayImageView& image, bool dark, Blob<S>& blob) {
    const Rect g = refine_box(image, blob.box);
    refine(image, dark, blob, g, interior_sums(image, dark, blob.box, g));
  }

  /// The gray-weighted sub-pixel centre (see the header comment) from the grown box g and the
  /// blob's interior sums. Coordinates relative to the grown box keep float sums exact enough.
  void refine(const GrayImageView& image, bool dark, Blob<S>& blob, const Rect& g, const InteriorSums& interior) {
    const int ox = g.x, oy = g.y;
    const RingPlane ring = fit_ring_plane(image, g);
    const Vec3<S>& plane = ring.plane;
    const S sigma = ring.sigma;
    const S sign = dark ? S(-1) : S(1);
    const auto background = [&](int x, int y) { return plane(0) + plane(1) * S(x - ox) + plane(2) * S(y - oy); };
    // Illumination multiplies both levels, so the dot's contrast at a pixel scales like the
    // background there: contrasts are brought to the level of the box centre.
    const S centre_level = std::max(S(1), background(ox + g.width / 2, oy + g.height / 2));
    const auto contrast = [&](std::uint8_t v, int x, int y) {
      const S b = std::max(S(1), background(x, y));
      return sign * (S(v) - b) * (centre_level / b);
    };

    // Dot level C: the contrast of the mean interior pixel at the interior's mean position
    // (integer sums, no division per pixel).
    S C = 0;
    if (interior.n > 0) {
      const S n_in = S(interior.n);
      const S mean_x = S(interior.x) / n_in, mean_y = S(interior.y) / n_in;
      const S b = std::max(S(1), plane(0) + plane(1) * mean_x + plane(2) * mean_y);
      C = sign * (S(interior.v) / n_in - b) * (centre_level / b);
    } else {  // too small for an interior: the most contrasted foreground pixel
      for (int y = blob.box.y; y < blob.box.bottom(); ++y)
        for (int x = blob.box.x; x < blob.box.right(); ++x)
          if (is_foreground(image.at(x, y), x, y, dark)) C = std::max(C, contrast(image.at(x, y), x, y));
    }
    blob.contrast = C;
    blob.background = centre_level;
    if (!(C > S(0))) return;  // keep the binary centre
    const S delta = std::min(S(config_.noise_dead_zone) * sigma, S(0.25) * C);
    const S scale = S(1) / (C - S(2) * delta);
    // Rows are run to a multiple of kWeightBlock columns when the image is that wide: the extra
    // columns' sums are never read, and the loop has no scalar tail.
    const int padded = (g.width + kWeightBlock - 1) / kWeightBlock * kWeightBlock;
    const int run = g.x + padded <= image.width() ? padded : g.width;
    // Per column X, over the rows so far, R = Σu (u = 2w − 1) and the running sum of R (see
    // add_weights_of_rows()), in Weight.
    Weight* col_u = columns_.data();
    Weight* col_s = col_u + padded;
    Weight* ramp = col_s + padded;  // the plane's change along the row, per column
    std::fill(col_u, col_u + 2 * padded, Weight(0));
    for (int i = 0; i < run; ++i) ramp[i] = Weight(plane(1) * S(i));
    // w = clamp(v·gain/b − gain_offset, 0, 1): gain = ±centre level/(C − 2δ), gain_offset = gain + δ/(C − 2δ).
    const S gain_s = sign * centre_level * scale;
    const Weight gain = Weight(gain_s), gain_offset = Weight(gain_s + delta * scale);
    // Two rows at a time (one load and store of the column sums for both), an odd last row alone.
    for (int y = g.y; y < g.bottom(); y += 2) {
      const bool pair = y + 1 < g.bottom();
      const RowPair rows{image.row(y) + g.x, image.row(pair ? y + 1 : y) + g.x, Weight(plane(0) + plane(2) * S(y - oy)),
                         Weight(plane(0) + plane(2) * S(y + 1 - oy))};
      // The plane is linear along the row, so the box's two ends bound it: max(1, b) is needed
      // only when one is below 1, and then both rows take it (for b ≥ 1 it is b up to rounding).
      // Padding columns, never read, may then divide by b ≤ 0.
      const auto needs_clamp = [&](Weight level) { return std::min(level, level + ramp[g.width - 1]) < Weight(1); };
      const bool clamp = needs_clamp(rows.level0) || (pair && needs_clamp(rows.level1));
      if (pair && clamp) add_weights_of_rows<true, 2>(rows, run, ramp, gain, gain_offset, col_u, col_s);
      else if (pair) add_weights_of_rows<false, 2>(rows, run, ramp, gain, gain_offset, col_u, col_s);
      else if (clamp) add_weights_of_rows<true, 1>(rows, run, ramp, gain, gain_offset, col_u, col_s);
      else add_weights_of_rows<false, 1>(rows, run, ramp, gain, gain_offset, col_u, col_s);
    }
    // Per column, over the H rows: Σu·Y = H·R − ΣR (summation by parts: u at row Y is counted
    // by the H − Y running sums from row Y on, and Y = H − (H − Y)). Then Σw = (Σu + H)/2 and
    // Σw·Y = (Σu·Y + ΣY)/2 with ΣY = H(H − 1)/2; the halves cancel in the centre.
    const S height = S(g.height), sum_y = S(g.height) * S(g.height - 1) / S(2);
    S sw = 0, swx = 0, swy = 0;
    for (int i = 0; i < g.width; ++i) {
      const S u = S(col_u[i]), w = u + height;
      sw += w, swx += w * S(i), swy += height * u - S(col_s[i]) + sum_y;
    }
    if (sw > S(0)) blob.centre = Vec2<S>(S(ox) + swx / sw, S(oy) + swy / sw);
  }

  /// One or two rows of the grown box for add_weights_of_rows(): their pixels from the box's left
  /// column and the background plane's level at X = 0. A single row leaves the second unused
  /// (p1 = p0).
  struct RowPair {
    const std::uint8_t* p0;
    const std::uint8_t* p1;
    Weight level0, level1;
  };

  /// For the n pixels of Rows (1 or 2) rows of the grown box, X = 0 .. n − 1, adds each row's u
  /// to the running sum col_u[X] and then adds the new col_u[X] to col_s[X]: no multiplication by
  /// the row's Y, which refine() recovers from both. u = 2w − 1, w = clamp(t, 0, 1),
  /// t = v·gain/b − gain_offset the coverage of refine(), b = level + ramp[X] the background
  /// (ramp[X] = plane(1)·X), taken as max(1, b) when Clamp. Branch-free, so the compiler vectorizes
  /// it (floating-point min and max, like the comparisons, would need -fno-trapping-math):
  /// u = |t| − |t − 1| and max(1, b) = (1 + b + |b − 1|)/2, exact up to rounding. Sums per column
  /// keep the loop element-wise (no floating-point reduction to reorder); the constant 1 of
  /// 2w = u + 1 is added once per column afterwards. Two rows per call load and store the column
  /// sums once for both. col_u, col_s and ramp are disjoint segments of columns_, and the pixels
  /// are only read: `__restrict` spares the run-time overlap checks the compiler would otherwise
  /// make on every call.
  template <bool Clamp, int Rows>
  static void add_weights_of_rows(const RowPair& rows, int n, const Weight* __restrict ramp, Weight gain,
                                  Weight gain_offset, Weight* __restrict col_u, Weight* __restrict col_s) {
    static_assert(Rows == 1 || Rows == 2);
    const std::uint8_t* __restrict p0 = rows.p0;
    const std::uint8_t* __restrict p1 = rows.p1;
    using W = Weight;
    const W level0 = rows.level0, level1 = rows.level1;
    const W gain_offset_1 = gain_offset + W(1);
    const auto u_of = [&](std::uint8_t v, W level, W slope_x) {
      const W b_raw = level + slope_x;
      const W b = Clamp ? W(0.5) * (W(1) + b_raw + std::abs(b_raw - W(1))) : b_raw;
      const W m = W(v) * (gain / b);
      return std::abs(m - gain_offset) - std::abs(m - gain_offset_1);
    };
    for (int i = 0; i < n; ++i) {
      const W s0 = col_u[i] + u_of(p0[i], level0, ramp[i]);
      if constexpr (Rows == 1) {
        col_u[i] = s0, col_s[i] += s0;
      } else {
        const W s1 = s0 + u_of(p1[i], level1, ramp[i]);
        col_u[i] = s1, col_s[i] += s0 + s1;
      }
    }
  }

  DetectorConfig config_;
  int max_width_;
  int max_height_;
  int max_blobs_ = 64;
  bool local_ = false;
  int tile_x0_ = 0, tile_y0_ = 0, tile_nx_ = 1, tile_ny_ = 1;
  std::vector<int> tiles_, tile_scratch_;
  bool tile_thresholds_fit_bytes_ = false;  ///< see local_thresholds()
  std::vector<std::uint8_t> threshold_row_;  ///< row_scan(), Local: each column's threshold in tile row threshold_row_tile_
  int threshold_row_tile_ = -1;
  int threshold_ = 128;
  int n_components_ = 0;
  Histogram histogram_{};
  std::vector<Run> runs_a_, runs_b_;
  std::vector<Run> row_runs_;  ///< detect_single(): the run of each row of the region
  std::vector<std::uint8_t> mask_;  ///< refine(): foreground masks of three rows
  std::vector<Weight> columns_;     ///< refine(): per column X of the grown box, Σu (u = 2w − 1), the running sum of Σu, and the plane's slope·X
  std::vector<Component> components_;
  std::vector<Blob<S>> blobs_;
};

using BlobDetectorf = BlobDetector<float>;
using BlobDetectord = BlobDetector<double>;
using Blobf = Blob<float>;
using Blobd = Blob<double>;

}  // namespace ibvs::vision
