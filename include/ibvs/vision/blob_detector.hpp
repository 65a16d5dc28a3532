// Dot detection: a threshold (fixed, Otsu's or per tile: threshold.hpp), the foreground's
// connected components (run_labelling.hpp), their moments' ellipse as a shape filter (blob.hpp)
// and, for the blobs accepted, a sub-pixel centre from gray levels (subpixel_centre.hpp).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "ibvs/vision/blob.hpp"
#include "ibvs/vision/detector_config.hpp"
#include "ibvs/vision/gray_image.hpp"
#include "ibvs/vision/run_labelling.hpp"
#include "ibvs/vision/subpixel_centre.hpp"
#include "ibvs/vision/threshold.hpp"

namespace ibvs::vision {

/// Finds dots in a frame or a region of it. Every buffer is sized at construction; detect()
/// allocates nothing, throws nothing and prints nothing.
template <class S> class BlobDetector {
 public:
  explicit BlobDetector(const DetectorConfig& config = {}, const DetectorCapacity& capacity = {})
      : config_(config),
        capacity_(capacity.at_least_one()),
        tiles_(capacity_.max_width, capacity_.max_height, config.tile_shift),
        labeller_(capacity_.max_width, capacity_.max_components),
        centre_(capacity_.max_width) {
    blobs_.reserve(static_cast<std::size_t>(capacity_.max_blobs));
  }

  DetectorConfig& config() { return config_; }
  const DetectorConfig& config() const { return config_; }
  int max_width() const { return capacity_.max_width; }

  /// The blobs of the last detect() or detect_single(), in the order their first row was met.
  std::span<const Blob<S>> blobs() const { return {blobs_.data(), blobs_.size()}; }
  /// The threshold of the last detection (dark polarity: foreground is < it); -1 in local mode.
  int threshold() const { return threshold_; }
  /// What the filters did in the last detect() or detect_single() (its last split in Otsu mode).
  const DetectionCounts& counts() const { return counts_; }

  DetectionStatus detect(const GrayImageView& image) { return detect(image, image.bounds()); }

  /// Detects in `region` (clipped to the image). A blob touching the region's edge is rejected:
  /// its centre would be biased by the cut.
  DetectionStatus detect(const GrayImageView& image, const Rect& region) {
    Rect roi;
    const DetectionStatus prepared = prepare(image, region, roi);
    if (prepared != DetectionStatus::ok) return prepared;
    if (!label(image, roi)) return DetectionStatus::too_many_components;
    DetectionStatus status = collect_blobs(image, roi);
    // Under an illumination gradient Otsu can split the shaded background from the lit one: the
    // dots then lie inside a foreground component that crosses the region, and nothing is found.
    // Split the foreground class again (Otsu on its part of the histogram), a bounded number of
    // times. A dot cut by the region's edge does not cross it, so it stays rejected.
    for (int again = 0; again < kMaxResplits && status == DetectionStatus::no_blob &&
                        config_.threshold_mode == ThresholdMode::otsu && crosses_region(roi);
         ++again) {
      for (int v = 0; v < 256; ++v)
        if (!is_foreground(std::uint8_t(v), threshold_)) histogram_[std::size_t(v)] = 0;
      if (!set_histogram_threshold(false)) break;
      if (!label(image, roi)) return DetectionStatus::too_many_components;
      status = collect_blobs(image, roi);
    }
    return status;
  }

  DetectionStatus detect_single(const GrayImageView& image) {
    return detect_single(image, image.bounds());
  }

  /// Detects the one dot a region is expected to hold (a tracker's window around its
  /// prediction): the region's foreground must be one component of one run per row. That
  /// component is then filtered and refined as detect() does, and gives the same blob and status
  /// (ok or no_blob) detect() gives for this region. not_one_dot when the foreground is not one
  /// such component (two blobs, a ragged edge, a ring), or, in Otsu mode, is one that crosses
  /// the region (detect() would split the foreground class again): detect() tells more.
  /// region_too_tall for regions taller than the capacity's max_height.
  DetectionStatus detect_single(const GrayImageView& image, const Rect& region) {
    if (image.valid() && region.clipped_to(image.bounds()).height > capacity_.max_height) {
      blobs_.clear();
      return DetectionStatus::region_too_tall;
    }
    Rect roi;
    const DetectionStatus prepared = prepare(image, region, roi);
    if (prepared != DetectionStatus::ok) return prepared;
    if (!label(image, roi) || !labeller_.one_run_per_row()) return DetectionStatus::not_one_dot;
    const std::span<const Component> components = labeller_.components();
    if (components.empty()) return DetectionStatus::no_blob;
    for (std::size_t i = 1; i < components.size(); ++i)
      if (components[i].parent == int(i)) return DetectionStatus::not_one_dot;
    if (collect_blobs(image, roi) == DetectionStatus::ok) return DetectionStatus::ok;
    const bool split_again = config_.threshold_mode == ThresholdMode::otsu && crosses_region(roi);
    return split_again ? DetectionStatus::not_one_dot : DetectionStatus::no_blob;
  }

 private:
  /// Otsu mode: how many times a foreground class that crosses the region is split again.
  static constexpr int kMaxResplits = 2;

  bool dark() const { return config_.polarity == Polarity::dark_on_light; }
  bool is_foreground(std::uint8_t v, int t) const { return dark() ? int(v) < t : int(v) > t; }
  int threshold_at(int x, int y) const { return local_ ? tiles_.at(x, y) : threshold_; }

  /// Clips `region` to the image into `roi` and sets the threshold for it (threshold_, or the
  /// local mode's tiles); ok, or why nothing can be detected there.
  DetectionStatus prepare(const GrayImageView& image, const Rect& region, Rect& roi) {
    blobs_.clear();
    counts_ = {};
    if (!image.valid()) return DetectionStatus::invalid_image;
    roi = region.clipped_to(image.bounds());
    if (roi.empty()) return DetectionStatus::empty_region;
    if (roi.width > capacity_.max_width) return DetectionStatus::region_too_wide;
    local_ = false;
    if (config_.threshold_mode == ThresholdMode::otsu) {
      histogram(image, roi, histogram_);
      if (!set_histogram_threshold(true)) return DetectionStatus::uniform_region;
    } else if (config_.threshold_mode == ThresholdMode::local) {
      config_.tile_shift = TileThresholds::clamp_shift(config_.tile_shift);
      if (roi.height > capacity_.max_height || !tiles_.fits(roi, config_.tile_shift))
        return DetectionStatus::region_too_tall;
      tiles_.compute(image, roi, dark(), config_.tile_shift, config_.min_contrast,
                     config_.local_contrast);
      threshold_ = -1;
      local_ = true;
    } else {
      threshold_ = std::clamp(config_.threshold, 0, 256);
    }
    return DetectionStatus::ok;
  }

  /// threshold_ from Otsu's split of histogram_, or, when its two classes are not min_contrast
  /// apart and `or_tail`, from tail_threshold(); false when neither gives one (a uniform region).
  bool set_histogram_threshold(bool or_tail) {
    const OtsuSplit split = otsu(histogram_);
    int t =
        split.light_mean - split.dark_mean >= double(config_.min_contrast) ? split.threshold : -1;
    if (t < 0 && or_tail)
      t = tail_threshold(histogram_, dark(), config_.min_contrast, config_.min_area);
    if (t < 0) return false;
    threshold_ = dark() ? t + 1 : t;
    return true;
  }

  bool label(const GrayImageView& image, const Rect& roi) {
    if (local_) return dark() ? label<true, true>(image, roi) : label<false, true>(image, roi);
    return dark() ? label<true, false>(image, roi) : label<false, false>(image, roi);
  }
  template <bool Dark, bool Local> bool label(const GrayImageView& image, const Rect& roi) {
    // Background blocks may be skipped when a block spans at most two tiles.
    const bool skip_blocks = !Local || (1 << tiles_.shift()) >= RowScan<Dark, Local>::kBlock;
    return labeller_.label(roi, [&](int y) {
      const int* tile_row = Local ? tiles_.row(y) : nullptr;
      return RowScan<Dark, Local>{image.row(y), threshold_,     tile_row,
                                  tiles_.x0(),  tiles_.shift(), skip_blocks};
    });
  }

  /// Whether a foreground component crosses the region (Component::crosses).
  bool crosses_region(const Rect& roi) const {
    const std::span<const Component> components = labeller_.components();
    for (std::size_t i = 0; i < components.size(); ++i)
      if (components[i].parent == int(i) && components[i].crosses(roi)) return true;
    return false;
  }

  /// Filters the labelled components and refines those accepted into blobs_.
  DetectionStatus collect_blobs(const GrayImageView& image, const Rect& roi) {
    const std::span<const Component> components = labeller_.components();
    counts_ = {};
    for (std::size_t i = 0; i < components.size(); ++i) {
      const Component& c = components[i];
      if (c.parent != int(i)) continue;
      ++counts_.components;
      if (c.area < config_.min_area) {
        ++counts_.too_small;
        continue;
      }
      if (c.area > config_.max_area) {
        ++counts_.too_large;
        continue;
      }
      if (c.touches_edge(roi)) {
        ++counts_.at_edge;
        continue;
      }
      const MomentEllipse e(c);
      if (e.a / e.b > config_.max_aspect) {
        ++counts_.elongated;
        continue;
      }
      if (e.fit < config_.min_ellipse_fit) {
        ++counts_.not_elliptic;
        continue;
      }
      if (blobs_.size() == std::size_t(capacity_.max_blobs)) return DetectionStatus::too_many_blobs;
      blobs_.push_back(e.template blob<S>(c));
      refine(image, blobs_.back());
      if (!(blobs_.back().contrast >= S(config_.min_contrast))) {  // a clump of noise
        blobs_.pop_back();
        ++counts_.faint;
        continue;
      }
      ++counts_.accepted;
    }
    if (counts_.components == 0 && local_) {  // how close the region came: one more pass
      const TileThresholds::Contrast c = tiles_.strongest_contrast(image, roi, dark());
      counts_.contrast = c.contrast;
      counts_.contrast_needed = c.needed;
    }
    return blobs_.empty() ? DetectionStatus::no_blob : DetectionStatus::ok;
  }

  /// The sub-pixel centre (subpixel_centre.hpp) over the box grown by refine_margin, or wider
  /// where the dot's edge is blurred.
  void refine(const GrayImageView& image, Blob<S>& blob) {
    const auto mask_row = [&](int y, int x0, int n, std::uint8_t* out) {
      const std::uint8_t* row = image.row(y) + x0;
      if (!local_) {
        for (int i = 0; i < n; ++i) out[i] = is_foreground(row[i], threshold_);
        return;
      }
      for (int i = 0; i < n; ++i) out[i] = is_foreground(row[i], tiles_.at(x0 + i, y));
    };
    const auto foreground = [&](int x, int y) {
      return is_foreground(image.at(x, y), threshold_at(x, y));
    };
    centre_.refine_following_blur(image, dark(), S(config_.noise_dead_zone), config_.refine_margin,
                                  mask_row, foreground, blob);
  }

  DetectorConfig config_;
  DetectorCapacity capacity_;
  TileThresholds tiles_;
  RunLabeller labeller_;
  SubpixelCentre<S> centre_;
  std::vector<Blob<S>> blobs_;
  Histogram histogram_{};
  DetectionCounts counts_{};
  int threshold_ = 128;
  bool local_ = false;
};

using BlobDetectorf = BlobDetector<float>;
using BlobDetectord = BlobDetector<double>;

}  // namespace ibvs::vision
