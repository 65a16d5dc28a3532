// Connected components of a region's foreground in one pass over its pixels, without a label
// image. Each row is cut into runs of foreground pixels; a run joins the components of the runs
// it touches in the row above (8-connectivity, union-find with path halving), and the integer
// moments of a component (area, Σx, Σy, Σx², Σxy, Σy²) are summed per run in closed form. Only
// two rows of runs and a fixed table of components are kept: memory is fixed at construction.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "ibvs/vision/gray_image.hpp"

namespace ibvs::vision {

/// Σ k over k = 0 .. m, in closed form (0 for m = −1).
constexpr std::int64_t sum_to(std::int64_t m) { return m * (m + 1) / 2; }
/// Σ k² over k = 0 .. m, in closed form (0 for m = −1).
constexpr std::int64_t sum_of_squares_to(std::int64_t m) { return m * (m + 1) * (2 * m + 1) / 6; }

/// A connected component: its pixels' integer moments and bounding box. `parent` is its own
/// index for a root; a component merged into another points towards that one.
struct Component {
  int parent = 0;
  std::int64_t area = 0;
  std::int64_t sx = 0;
  std::int64_t sy = 0;
  std::int64_t sxx = 0;
  std::int64_t sxy = 0;
  std::int64_t syy = 0;
  int x0 = 0;  ///< inclusive box
  int y0 = 0;
  int x1 = 0;
  int y1 = 0;

  /// Adds the run [a, b) of row y: Σx = n·a + Σk and Σx² = n·a·(b − 1) + Σk² over
  /// x = a + k, k = 0 .. n − 1.
  void add_run(int a, int b, int y) {
    const std::int64_t n = b - a;
    const std::int64_t na = n * a;
    const std::int64_t s1 = na + sum_to(n - 1);
    area += n;
    sx += s1;
    sy += n * y;
    sxx += na * (b - 1) + sum_of_squares_to(n - 1);
    sxy += s1 * y;
    syy += n * std::int64_t(y) * y;
    x0 = std::min(x0, a);
    x1 = std::max(x1, b - 1);
    y1 = y;
  }

  /// Takes in the moments and box of `other`.
  void absorb(const Component& other) {
    area += other.area;
    sx += other.sx;
    sy += other.sy;
    sxx += other.sxx;
    sxy += other.sxy;
    syy += other.syy;
    x0 = std::min(x0, other.x0);
    y0 = std::min(y0, other.y0);
    x1 = std::max(x1, other.x1);
    y1 = std::max(y1, other.y1);
  }

  /// Whether the box touches the edge of `roi` (its centre would be biased by the cut).
  bool touches_edge(const Rect& roi) const {
    return x0 <= roi.x || y0 <= roi.y || x1 >= roi.right() - 1 || y1 >= roi.bottom() - 1;
  }

  /// Whether it touches the edge of `roi` and spans at least 3/4 of its width or height (noise
  /// may cut a few pixels off a shaded background's corner). A dot cut by the edge spans at most
  /// its diameter, and the tracker's windows (default window_factor) are 1.5 diameters + 6 px
  /// and more.
  bool crosses(const Rect& roi) const {
    const bool wide = 4 * (x1 - x0 + 1) >= 3 * roi.width;
    const bool tall = 4 * (y1 - y0 + 1) >= 3 * roi.height;
    return touches_edge(roi) && (wide || tall);
  }
};

/// The foreground test along one row: a pixel is foreground when it is below (Dark) or above its
/// threshold, the region's one or (Local) its tile's.
template <bool Dark, bool Local> struct RowScan {
  /// Pixels tested at once when skipping background: a block spans at most two tiles when the
  /// tiles are at least this wide.
  static constexpr int kBlock = 32;

  const std::uint8_t* row;
  int threshold;     ///< !Local: the region's threshold
  const int* tiles;  ///< Local: this row's tile thresholds, by tile column (x − x0) >> shift
  int x0;            ///< Local: the first column of the tiles
  int shift;         ///< Local: tiles of 2^shift pixels
  bool skip_blocks;  ///< whole blocks of background may be skipped

  int threshold_at(int x) const {
    if constexpr (Local)
      return tiles[(x - x0) >> shift];
    else
      return threshold;
  }
  bool foreground(int x) const {
    const int t = threshold_at(x);
    return Dark ? int(row[x]) < t : int(row[x]) > t;
  }

  /// The first foreground pixel in [x, end), or end. Background is skipped a block at a time.
  int next_foreground(int x, int end) const {
    while (x < end) {
      if (skip_blocks && x + kBlock <= end && block_is_background(x)) {
        x += kBlock;
        continue;
      }
      const int stop = std::min(end, x + kBlock);
      for (; x < stop; ++x)
        if (foreground(x)) return x;
    }
    return end;
  }

  /// One past the last pixel of the foreground run that starts at x (x when it is background).
  int run_end(int x, int end) const {
    while (x < end && foreground(x)) ++x;
    return x;
  }

 private:
  /// True when no pixel of [x, x + kBlock) is foreground: the block's darkest (lightest) pixel
  /// is not foreground for the stricter of its two tiles' thresholds. A fixed-length min (max)
  /// that GCC vectorises.
  bool block_is_background(int x) const {
    const std::uint8_t* p = row + x;
    if constexpr (Dark) {
      const int t = std::max(threshold_at(x), threshold_at(x + kBlock - 1));
      std::uint8_t lo = 255;
      for (int k = 0; k < kBlock; ++k) lo = std::min(lo, p[k]);
      return int(lo) >= t;
    } else {
      const int t = std::min(threshold_at(x), threshold_at(x + kBlock - 1));
      std::uint8_t hi = 0;
      for (int k = 0; k < kBlock; ++k) hi = std::max(hi, p[k]);
      return int(hi) <= t;
    }
  }
};

/// Labels the foreground of a region into a fixed table of components.
class RunLabeller {
 public:
  RunLabeller(int max_width, int max_components)
      : prev_(static_cast<std::size_t>(std::max(1, max_width) / 2 + 1)),
        cur_(prev_.size()),
        components_(static_cast<std::size_t>(std::max(1, max_components))) {}

  /// Labels the foreground of the rows of `roi`, scan_of_row(y) giving row y's RowScan. False
  /// when there are more components than the table holds.
  template <class ScanOfRow> bool label(const Rect& roi, ScanOfRow scan_of_row) {
    n_components_ = 0;
    one_run_per_row_ = true;
    int n_prev = 0;
    for (int y = roi.y; y < roi.bottom(); ++y) {
      const auto scan = scan_of_row(y);
      int n_cur = 0;
      int p = 0;  // the first run of the row above that may touch the next run
      const int end = roi.right();
      for (int a = scan.next_foreground(roi.x, end); a < end; a = scan.next_foreground(a, end)) {
        const int b = scan.run_end(a, end);
        // Runs [x0, x1) of the row above touch [a, b) when x1 ≥ a and x0 ≤ b (8-connectivity).
        while (p < n_prev && prev_[std::size_t(p)].x1 < a) ++p;
        int label = -1;
        for (int j = p; j < n_prev && prev_[std::size_t(j)].x0 <= b; ++j)
          label = join(label, find(prev_[std::size_t(j)].component));
        if (label < 0) {
          if (n_components_ == static_cast<int>(components_.size())) return false;
          label = n_components_++;
          components_[std::size_t(label)] =
              Component{.parent = label, .x0 = a, .y0 = y, .x1 = b - 1, .y1 = y};
        }
        components_[std::size_t(label)].add_run(a, b, y);
        cur_[std::size_t(n_cur++)] = Run{a, b, label};
        a = b;
      }
      one_run_per_row_ = one_run_per_row_ && n_cur <= 1;
      std::swap(prev_, cur_);
      n_prev = n_cur;
    }
    return true;
  }

  /// The components of the last label(), in the order their first row was met; the roots
  /// (parent == index) hold the moments of the connected components.
  std::span<const Component> components() const {
    return {components_.data(), static_cast<std::size_t>(n_components_)};
  }
  /// True when no row of the last label() held more than one run.
  bool one_run_per_row() const { return one_run_per_row_; }

 private:
  struct Run {
    int x0;  ///< [x0, x1)
    int x1;
    int component;
  };

  int find(int i) {
    while (components_[std::size_t(i)].parent != i) {
      Component& c = components_[std::size_t(i)];
      c.parent = components_[std::size_t(c.parent)].parent;  // path halving
      i = c.parent;
    }
    return i;
  }

  /// The root of the union of the components of roots `label` (none when −1) and r: the lower
  /// index, so that components stay in the order their first row was met.
  int join(int label, int r) {
    if (label < 0 || r == label) return r;
    const int into = std::min(label, r);
    const int from = std::max(label, r);
    components_[std::size_t(into)].absorb(components_[std::size_t(from)]);
    components_[std::size_t(from)].parent = into;
    return into;
  }

  std::vector<Run> prev_;  ///< the runs of the row above
  std::vector<Run> cur_;   ///< the runs of this row
  std::vector<Component> components_;
  int n_components_ = 0;
  bool one_run_per_row_ = true;
};

}  // namespace ibvs::vision
