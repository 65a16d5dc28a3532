// The options of the dot detector (BlobDetector): what it looks for, how it thresholds, what it
// is built to hold, and the statuses it answers with.
#pragma once

#include <algorithm>

#include <cstdint>
#include <cstdio>
#include <string>

#include "ibvs/nodiscard.hpp"

namespace ibvs::vision {

enum class Polarity : std::uint8_t {
  dark_on_light,  ///< dark dots on a light target (the paper's black dots on white)
  light_on_dark,
};

enum class ThresholdMode : std::uint8_t {
  fixed,  ///< DetectorConfig::threshold
  otsu,   ///< Otsu's threshold of the searched region: right for a window around one dot
  local,  ///< per tile, relative to the tile's background: survives illumination gradients
};

struct DetectorConfig {
  Polarity polarity = Polarity::dark_on_light;
  ThresholdMode threshold_mode = ThresholdMode::local;  ///< local: works on full frames
  int threshold = 128;  ///< fixed mode: a dark dot's pixels are < it, a light one's > it
  /// [gray level] Otsu: class means closer than this are a uniform region; every mode: a blob
  /// whose measured contrast to its background is less is not a dot (a clump of noise)
  int min_contrast = 20;
  int min_area = 5;  ///< [pixel] blobs outside [min_area, max_area] are rejected
  int max_area = 40000;
  double max_aspect = 4.0;       ///< semi-major / semi-minor of the moments' ellipse
  double min_ellipse_fit = 0.8;  ///< area / area of the moments' ellipse (or its inverse)
  int tile_shift = 5;            ///< local mode: tiles of 2^tile_shift pixels (32)
  double local_contrast = 0.1;   ///< local mode: a dot differs from its tile's background by this
  int refine_margin = 2;         ///< [pixel] box growth for the sub-pixel centre (at most 16)
  double noise_dead_zone = 2.0;  ///< k of δ = k·σ (subpixel_centre.hpp)
};

/// What a BlobDetector is built to hold: every buffer is sized from it at construction.
struct DetectorCapacity {
  int max_width = 1920;       ///< the widest region
  int max_height = 1088;      ///< the tallest region of the local mode and of detect_single()
  int max_components = 8192;  ///< components of a region, before merging
  int max_blobs = 64;

  /// Every size at least 1.
  DetectorCapacity at_least_one() const {
    return {std::max(1, max_width), std::max(1, max_height), std::max(1, max_components),
            std::max(1, max_blobs)};
  }
};

/// Why the last detection found what it found: the foreground components of the region and
/// what each filter rejected. No component at all means nothing in the region differed enough
/// from its background (too little contrast for the threshold).
struct DetectionCounts {
  int components = 0;    ///< foreground components of the region
  int too_small = 0;     ///< area < min_area
  int too_large = 0;     ///< area > max_area
  int at_edge = 0;       ///< touching the region's edge (its centre would be biased)
  int elongated = 0;     ///< aspect > max_aspect
  int not_elliptic = 0;  ///< ellipse fit < min_ellipse_fit
  int faint = 0;         ///< its measured contrast to the background < min_contrast
  int accepted = 0;
  /// Local mode with no component: the largest difference of a pixel from its tile's background
  /// [gray level], and the step the threshold asked of it there.
  int contrast = 0;
  int contrast_needed = 0;
};

/// The counts in words with the limits they were judged by, for a program's message when too
/// few blobs were found (allocates: not for the control path).
inline std::string describe(const DetectionCounts& n, const DetectorConfig& c) {
  char text[384];
  if (n.components == 0 && n.contrast_needed > 0) {
    std::snprintf(text, sizeof text,
                  "nothing differs enough from its background: the most contrasted pixel is %d "
                  "gray levels off it, the threshold asks %d there (local_contrast %.2f of the "
                  "headroom, at least min_contrast %d)",
                  n.contrast, n.contrast_needed, c.local_contrast, c.min_contrast);
    return text;
  }
  if (n.components == 0)
    return "nothing differs enough from its background: too little contrast for the threshold";
  std::snprintf(text, sizeof text,
                "%d component(s), %d accepted: %d smaller than min_area %d, %d larger than "
                "max_area %d, %d at the edge, %d longer than max_aspect %.1f, %d fit under "
                "min_ellipse_fit %.2f, %d fainter than min_contrast %d",
                n.components, n.accepted, n.too_small, c.min_area, n.too_large, c.max_area,
                n.at_edge, n.elongated, c.max_aspect, n.not_elliptic, c.min_ellipse_fit, n.faint,
                c.min_contrast);
  return text;
}

enum class IBVS_NODISCARD_ENUM DetectionStatus : std::uint8_t {
  ok,                   ///< at least one blob
  no_blob,              ///< the region was searched and no blob passed the filters
  invalid_image,        ///< null data, non-positive size or stride < width
  empty_region,         ///< the region does not overlap the image
  region_too_wide,      ///< wider than the detector was built for
  region_too_tall,      ///< local mode or detect_single(): taller than the detector was built for
  uniform_region,       ///< Otsu found no two classes, and nothing stands out of the noise (flat)
  too_many_components,  ///< more components than the table holds (a textured or noisy scene)
  too_many_blobs,       ///< more blobs than the output holds: the first ones are kept
  not_one_dot,          ///< detect_single(): the foreground is not one dot (see there)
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

}  // namespace ibvs::vision
