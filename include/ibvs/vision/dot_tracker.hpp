// Tracking N dots from frame to frame with identities kept: each dot is searched in a window
// around its prediction (last position plus last displacement), thresholded halfway between the
// levels of the dot and of its background in the last frame (in TrackerConfig::window_threshold,
// Otsu by default, when that finds nothing), the window grown on a miss; the
// tracked set is checked for consistency (each dot against the similarity its companions
// predict), and a lost dot is searched again where the others say it should be, or, when at most
// one dot is left, by a full-frame detection matched to the last complete configuration. A lost
// dot is reported lost, never replaced by a blob that does not fit. A dot partly hidden or cut off
// (its gray levels not centrally symmetric, or its area fallen against its companions') is
// flagged damaged and, by default, reported lost: its centre would be biased. Nothing is
// allocated after construction.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

#include "ibvs/camera.hpp"
#include "ibvs/nodiscard.hpp"
#include "ibvs/types.hpp"
#include "ibvs/vision/blob_detector.hpp"
#include "ibvs/vision/dot_ordering.hpp"
#include "ibvs/vision/gray_image.hpp"

namespace ibvs::vision {

enum class DotStatus : std::uint8_t { tracked, lost };

/// Why a dot's last measurement looks damaged: bits of TrackedDot::damage.
struct DotDamage {
  /// Its gray levels are not centrally symmetric (Blob::skewness over
  /// TrackerConfig::max_skewness), as when part of it is hidden or cut off.
  static constexpr std::uint8_t asymmetric = 1;
  /// Its area shrank against its companions' since the last complete view, by more than
  /// TrackerConfig::max_area_loss.
  static constexpr std::uint8_t shrunk = 2;
};

enum class IBVS_NODISCARD_ENUM TrackingStatus : std::uint8_t {
  all_tracked,  ///< every dot found in this frame
  some_lost,    ///< at least one dot found and at least one lost: the features are incomplete
  all_lost,
  not_initialised,  ///< initialise() has not succeeded yet
  invalid_image,    ///< null data, non-positive size or stride < width
  frame_too_wide,   ///< wider (or, for full-frame detection, taller) than the tracker was built
                    ///< for
};

enum class IBVS_NODISCARD_ENUM InitStatus : std::uint8_t {
  ok,
  /// N − 1 dots found and placed (N ≥ 4): tracking started, the missing dot is lost and is
  /// taken where the others put it once it shows (status() is some_lost until then)
  partial,
  invalid_image,
  frame_too_wide,
  too_few_dots,         ///< fewer blobs than dots
  too_many_candidates,  ///< more blobs than TrackerConfig::max_candidates
  no_consistent_set,    ///< no N blobs look like the desired configuration
  damaged_dot,          ///< a dot of the set looks partly hidden (TrackerConfig::reject_damaged)
};

constexpr const char* to_string(TrackingStatus s) {
  switch (s) {
    case TrackingStatus::all_tracked: return "all_tracked";
    case TrackingStatus::some_lost: return "some_lost";
    case TrackingStatus::all_lost: return "all_lost";
    case TrackingStatus::not_initialised: return "not_initialised";
    case TrackingStatus::invalid_image: return "invalid_image";
    case TrackingStatus::frame_too_wide: return "frame_too_wide";
  }
  return "unknown";
}

constexpr const char* to_string(InitStatus s) {
  switch (s) {
    case InitStatus::ok: return "ok";
    case InitStatus::partial: return "partial";
    case InitStatus::invalid_image: return "invalid_image";
    case InitStatus::frame_too_wide: return "frame_too_wide";
    case InitStatus::too_few_dots: return "too_few_dots";
    case InitStatus::too_many_candidates: return "too_many_candidates";
    case InitStatus::no_consistent_set: return "no_consistent_set";
    case InitStatus::damaged_dot: return "damaged_dot";
  }
  return "unknown";
}

template <class S> struct TrackerConfig {
  /// What a dot is (polarity, shape filters, refinement). Its threshold_mode is not used: the
  /// tracker thresholds windows and full frames with the two modes below.
  DetectorConfig detector{};
  int min_half_window = 8;   ///< [pixel] smallest half-size of a search window
  S window_factor = S(1.5);  ///< half window = factor·semi-major + |displacement| + 2
  int growths = 2;           ///< times a window is doubled after a miss, in the same frame
  /// [pixel] A dot with a carried threshold, found within half the slack (|displacement|/4 +
  /// this/2) of its prediction in the last frame, is first looked for in a window of half-size
  /// semi-major + |displacement|/2 + this, just big enough for it where it is predicted (about
  /// half the full window's pixels), measured as one dot (BlobDetector::detect_single); the
  /// full window follows when that finds nothing or more than the dot. Motion that
  /// the prediction does not follow (jitter) goes straight to the full window. ≤ 0: no first look.
  S tight_window_margin = S(4);
  S max_area_ratio = S(2.5);  ///< a blob whose area differs more from the dot's is not it
  S gate_factor =
      S(1.5);  ///< accept within factor·semi-major + |displacement|/2 + 2 px of the prediction
  S shape_tolerance =
      S(0.15);  ///< a dot off its companions' prediction by more than this × scale is dropped
  S redetect_gate = S(0.2);  ///< a lost dot is taken back within this × scale of its prediction
  S init_tolerance =
      S(0.35);  ///< initialisation: similarity residual / scale allowed with extra blobs
  int max_candidates = 12;  ///< full-frame detections considered for initialisation
  /// Thresholding of full-frame detections (initialisation, re-detection of a lost set): local
  /// tiles survive an illumination gradient across the frame.
  ThresholdMode full_frame_threshold = ThresholdMode::local;
  /// Thresholding of a window around one dot (after the first frame, at the dot's own level).
  ThresholdMode window_threshold = ThresholdMode::otsu;
  /// A dot of semi-minor axis b, noise σ and contrast C is asymmetric (DotDamage) when its
  /// skewness exceeds max_skewness · (min_skewness_semi_minor / b) · max(1, (σ/C) / 0.03):
  /// noise moves the skewness of a whole dot less on a larger dot and more with more noise.
  /// A quarter of a dot hidden gives about 0.06, a seventh 0.04 (docs/vision.md).
  S max_skewness = S(0.05);
  /// [pixel] Dots with a smaller semi-minor axis are not judged by their skewness: on a few
  /// pixels noise alone gives more than max_skewness. Their area is judged.
  S min_skewness_semi_minor = S(6);
  /// A dot whose area, relative to the last complete view, falls under (1 − this) times the
  /// median of its companions' is shrunk (DotDamage).
  S max_area_loss = S(0.2);
  /// Damaged dots are reported lost (their centre is kept from the last frame); false: they
  /// stay tracked with their damage bits set, for a consumer that weighs them.
  bool reject_damaged = true;
};

/// Whether a blob's skewness says part of the dot is hidden or cut off (TrackerConfig's
/// max_skewness and min_skewness_semi_minor).
template <class S> bool looks_asymmetric(const Blob<S>& b, const TrackerConfig<S>& config) {
  if (!(b.semi_minor >= config.min_skewness_semi_minor) || !(b.contrast > S(0))) return false;
  const S noise_scale = std::max(S(1), b.noise / b.contrast / S(0.03));
  return b.skewness >
         config.max_skewness * (config.min_skewness_semi_minor / b.semi_minor) * noise_scale;
}

/// The largest frame a DotTracker is built for; its buffers are allocated once, for this size.
struct TrackerCapacity {
  int max_width = 1920;   ///< [pixel]
  int max_height = 1088;  ///< [pixel]
};

template <class S> struct TrackedDot {
  Vec2<S> centre = Vec2<S>::Zero();        ///< last measured centre [pixel]
  Vec2<S> displacement = Vec2<S>::Zero();  ///< centre change over the last frame [pixel/frame]
  int area = 0;                            ///< thresholded pixels
  S coverage = S(0);  ///< Blob::coverage: the area to a fraction of a pixel (0: not refined)
  S semi_major = S(0);
  /// Its quality when last measured: contrast to the background [gray level] and ellipse fit
  /// (area / area of the moments' ellipse, 1 for a filled ellipse), as the detector gave them.
  S contrast = S(0);
  S ellipse_fit = S(0);
  S skewness = S(0);  ///< Blob::skewness
  /// Blob::ellipse_covariance, for the image of the disc's centre (disc_centre_image()).
  Mat2<S> ellipse_covariance = Mat2<S>::Zero();
  /// DotDamage bits of the last measurement; with reject_damaged, why a dot measured in this
  /// frame is lost.
  std::uint8_t damage = 0;
  DotStatus status = DotStatus::lost;
  int lost_frames = 0;  ///< consecutive frames without a measurement
  /// Halfway between the dot's level and its background when it was last measured: the fixed
  /// threshold its next window is searched with (the window's own threshold mode when that
  /// finds nothing); -1 when unknown.
  int threshold = -1;
  /// How far from its prediction the last frame's windowed search found it [pixel]; -1 when it
  /// was not found that way (lost, re-detected, or the first frame).
  S prediction_error = S(-1);
};

template <class S, int N> class DotTracker {
  static constexpr std::size_t M = static_cast<std::size_t>(N);
  static constexpr int kMaxCandidates = 16;

 public:
  explicit DotTracker(const TrackerConfig<S>& config = {}, const TrackerCapacity& capacity = {})
      : config_(config),
        detector_(config.detector, {.max_width = capacity.max_width,
                                    .max_height = capacity.max_height,
                                    .max_blobs = kMaxCandidates}) {
    config_.max_candidates = std::clamp(config_.max_candidates, N, kMaxCandidates);
  }

  const TrackerConfig<S>& config() const { return config_; }
  const std::array<TrackedDot<S>, M>& dots() const { return dots_; }
  const TrackedDot<S>& dot(int i) const { return dots_[std::size_t(i)]; }
  bool initialised() const { return initialised_; }
  TrackingStatus status() const { return status_; }
  /// What the last full-frame detection (initialise(), or the search for a lost set) found and
  /// what it rejected: after too_few_dots, why (describe() puts it in words).
  const DetectionCounts& full_frame_counts() const { return full_frame_counts_; }

  /// The centres as s = (u_1, v_1, ..., u_N, v_N) [pixel]; lost dots keep their last centre.
  Features<S, N> pixels() const {
    Features<S, N> s;
    for (std::size_t i = 0; i < M; ++i)
      s.template segment<2>(2 * Eigen::Index(i)) = dots_[i].centre;
    return s;
  }

  /// Finds the N dots in a full frame and orders them like `desired` (pixel positions of the
  /// desired features): by angle about the centroid, smallest rotation (order_by_angle). With more
  /// blobs than dots, the N that best fit a similarity of the desired configuration are taken.
  /// When no N fit (one dot out of the frame or hidden), N − 1 blobs that fit the desired
  /// configuration less one dot, within shape_tolerance and with the smallest rotation, start
  /// the tracking: partial.
  InitStatus initialise(const GrayImageView& image, const std::array<Vec2<S>, M>& desired) {
    initialised_ = false;
    status_ = TrackingStatus::not_initialised;
    if (!image.valid()) return InitStatus::invalid_image;
    if (image.width() > detector_.max_width()) return InitStatus::frame_too_wide;
    const DetectionStatus ds = detect_full_frame(image);
    if (ds == DetectionStatus::region_too_tall) return InitStatus::frame_too_wide;
    if (ds == DetectionStatus::too_many_blobs) return InitStatus::too_many_candidates;
    const int n = int(detector_.blobs().size());
    if (n > config_.max_candidates) return InitStatus::too_many_candidates;
    std::array<int, M> chosen{};
    S residual = S(0);
    const bool whole = n >= N && best_subset(desired, chosen, residual) &&
                       (n == N || residual <= config_.init_tolerance);
    if (!whole) {
      if (N >= 4 && n >= N - 1) return initialise_partial(desired);
      return n < N ? InitStatus::too_few_dots : InitStatus::no_consistent_set;
    }
    for (std::size_t i = 0; i < M; ++i) take(i, detector_.blobs()[std::size_t(chosen[i])]);
    if (any_damaged(M)) return InitStatus::damaged_dot;
    for (std::size_t i = 0; i < M; ++i) {
      TrackedDot<S>& d = dots_[i];
      reference_[i] = d.centre;
      reference_area_[i] = measured_area(d);
      d.displacement.setZero();
      d.status = DotStatus::tracked;  // as status() says: the next frame searches their windows
      d.lost_frames = 0;
      d.prediction_error = S(-1);
    }
    initialised_ = true;
    status_ = TrackingStatus::all_tracked;
    return InitStatus::ok;
  }

  /// Starts from known centres (e.g. clicked by a user); their blobs are measured on the next
  /// frame.
  void initialise_at(const std::array<Vec2<S>, M>& centres, S semi_major = S(6)) {
    for (std::size_t i = 0; i < M; ++i) {
      dots_[i] = TrackedDot<S>{};
      dots_[i].centre = centres[i];
      dots_[i].semi_major = semi_major;
      dots_[i].area = 0;  // unknown: no area gate on the first frame
      dots_[i].status = DotStatus::tracked;
      reference_[i] = centres[i];
      reference_area_[i] = S(0);
    }
    initialised_ = true;
    status_ = TrackingStatus::all_tracked;
  }

  /// One frame. Allocates nothing, throws nothing.
  TrackingStatus track(const GrayImageView& image) {
    if (!initialised_) return status_ = TrackingStatus::not_initialised;
    if (!image.valid()) return status_ = TrackingStatus::invalid_image;
    if (image.width() > detector_.max_width()) return status_ = TrackingStatus::frame_too_wide;

    const std::array<TrackedDot<S>, M> before = dots_;
    for (TrackedDot<S>& d : dots_) d.damage = 0;
    std::array<Vec2<S>, M> previous{};
    std::array<bool, M> was_tracked{}, found{};
    std::array<S, M> window_error{};
    window_error.fill(S(-1));
    for (std::size_t i = 0; i < M; ++i) {
      previous[i] = dots_[i].centre;
      was_tracked[i] = dots_[i].status == DotStatus::tracked;
      found[i] = false;
    }

    // 1. Windowed search around each tracked dot's prediction.
    for (std::size_t i = 0; i < M; ++i) {
      if (!was_tracked[i]) continue;
      const TrackedDot<S>& d = dots_[i];
      const Vec2<S> predicted = d.centre + d.displacement;
      const S motion = d.displacement.norm();
      const S gate = config_.gate_factor * d.semi_major + S(0.5) * motion + S(2);
      S half = std::max(S(config_.min_half_window),
                        config_.window_factor * d.semi_major + motion + S(2));
      const S slack = S(0.5) * motion + config_.tight_window_margin, tight = d.semi_major + slack;
      if (d.threshold >= 0 && config_.tight_window_margin > S(0) && tight < half &&
          d.prediction_error >= S(0) && d.prediction_error <= S(0.5) * slack)
        if (const Blob<S>* blob =
                search(image, predicted, tight, gate, d.area, S(1), found, d.threshold, true)) {
          take(i, *blob);
          found[i] = true;
        }
      for (int attempt = 0; attempt <= config_.growths && !found[i]; ++attempt, half *= S(2)) {
        const Blob<S>* blob =
            search(image, predicted, half, gate, d.area, S(1), found, d.threshold);
        if (!blob && d.threshold >= 0)
          blob = search(image, predicted, half, gate, d.area, S(1), found);
        if (blob) {
          take(i, *blob);
          found[i] = true;
        }
      }
      if (found[i]) window_error[i] = (dots_[i].centre - predicted).norm();
    }

    // 2. Consistency: with three or more found, drop the worst dot while it is off the similarity
    //    of its companions from the previous frame.
    while (count(found) >= 3) {
      std::size_t worst = M;
      S worst_error = S(0), scale = S(0);
      for (std::size_t j = 0; j < M; ++j) {
        if (!found[j]) continue;
        std::array<bool, M> others = found;
        others[j] = false;
        const Similarity<S> sim = fit_similarity(previous, current(), others);
        if (!sim.valid) continue;
        const S e = (sim.apply(previous[j]) - dots_[j].centre).norm();
        if (e > worst_error) {
          worst_error = e;
          worst = j;
          scale = sim.scale;
        }
      }
      if (worst == M || worst_error <= config_.shape_tolerance * std::max(scale, S(1))) break;
      found[worst] = false;
      window_error[worst] = S(-1);
      dots_[worst] = before[worst];  // the last good area, size and threshold, not this blob's
      dots_[worst].damage = 0;
    }

    // 3. Lost dots: where the found ones say they are, or a full-frame search.
    if (count(found) >= 2) {
      const Similarity<S> sim = fit_similarity(reference_, current(), found);
      for (std::size_t i = 0; i < M && sim.valid; ++i) {
        if (found[i]) continue;
        const Vec2<S> predicted = sim.apply(reference_[i]);
        const S size = dots_[i].semi_major * std::abs(sim.a);
        if (predicted.x() < -size || predicted.y() < -size ||
            predicted.x() > S(image.width()) + size || predicted.y() > S(image.height()) + size)
          continue;  // out of the image: stays lost
        const S gate = config_.redetect_gate * sim.scale + S(1);
        const S half =
            std::max(S(config_.min_half_window), config_.window_factor * size + gate + S(2));
        const Blob<S>* blob =
            search(image, predicted, half, gate, dots_[i].area, std::norm(sim.a), found);
        if (blob) {
          take(i, *blob);
          found[i] = true;
        }
      }
    } else {
      redetect_all(image, found);
    }

    // 4. Damage: a dot shrunk against its companions (take() judged its symmetry).
    for (std::size_t i = 0; i < M; ++i)
      if (found[i] && shrunk(i, found)) dots_[i].damage |= DotDamage::shrunk;
    bool damaged = false;
    for (std::size_t i = 0; i < M; ++i) {
      if (!found[i] || dots_[i].damage == 0) continue;
      damaged = true;
      if (!config_.reject_damaged) continue;
      const std::uint8_t damage = dots_[i].damage;
      const S skewness = dots_[i].skewness;
      dots_[i] = before[i];  // the last good measurement's area, size and threshold
      dots_[i].damage = damage;
      dots_[i].skewness = skewness;
      found[i] = false;
    }

    for (std::size_t i = 0; i < M; ++i) {
      TrackedDot<S>& d = dots_[i];
      if (found[i]) {
        d.displacement =
            was_tracked[i] ? Vec2<S>(d.centre - previous[i]) : Vec2<S>(Vec2<S>::Zero());
        d.status = DotStatus::tracked;
        d.lost_frames = 0;
        d.prediction_error = window_error[i];
      } else {
        d.prediction_error = S(-1);
        d.centre = previous[i];
        d.displacement.setZero();
        d.status = DotStatus::lost;
        ++d.lost_frames;
      }
    }
    const int n = count(found);
    if (n == N) {
      if (!damaged)
        for (std::size_t i = 0; i < M; ++i) {
          reference_[i] = dots_[i].centre;
          reference_area_[i] = measured_area(dots_[i]);
        }
      return status_ = TrackingStatus::all_tracked;
    }
    return status_ = n == 0 ? TrackingStatus::all_lost : TrackingStatus::some_lost;
  }

 private:
  static int count(const std::array<bool, M>& f) {
    int n = 0;
    for (bool b : f) n += b ? 1 : 0;
    return n;
  }

  std::array<Vec2<S>, M> current() const {
    std::array<Vec2<S>, M> c{};
    for (std::size_t i = 0; i < M; ++i) c[i] = dots_[i].centre;
    return c;
  }

  /// With reject_damaged, whether a dot initialise() took (all but `skip`) is damaged.
  bool any_damaged(std::size_t skip) const {
    for (std::size_t i = 0; i < M; ++i)
      if (config_.reject_damaged && i != skip && dots_[i].damage != 0) return true;
    return false;
  }

  /// A dot's area as shrunk() compares it: its coverage when it was refined, else its pixel
  /// count, which moves by a tenth on a sub-pixel step when the dot is small.
  static S measured_area(const TrackedDot<S>& d) {
    return d.coverage > S(0) ? d.coverage : S(d.area);
  }

  /// Whether found dot i's area, relative to the last complete view, fell under (1 −
  /// max_area_loss) times the median of its found companions'.
  bool shrunk(std::size_t i, const std::array<bool, M>& found) const {
    if (!(reference_area_[i] > S(0))) return false;
    std::array<S, M> ratios{};
    std::size_t n = 0;
    for (std::size_t j = 0; j < M; ++j)
      if (j != i && found[j] && reference_area_[j] > S(0))
        ratios[n++] = measured_area(dots_[j]) / reference_area_[j];
    if (n == 0) return false;
    std::sort(ratios.begin(), ratios.begin() + std::ptrdiff_t(n));
    const S median = n % 2 == 1 ? ratios[n / 2] : S(0.5) * (ratios[n / 2 - 1] + ratios[n / 2]);
    return measured_area(dots_[i]) / reference_area_[i] < (S(1) - config_.max_area_loss) * median;
  }

  void take(std::size_t i, const Blob<S>& b) {
    dots_[i].centre = b.centre;
    dots_[i].area = b.area;
    dots_[i].coverage = b.coverage;
    dots_[i].semi_major = b.semi_major;
    dots_[i].contrast = b.contrast;
    dots_[i].ellipse_fit = b.ellipse_fit;
    dots_[i].skewness = b.skewness;
    dots_[i].ellipse_covariance = b.ellipse_covariance;
    dots_[i].damage = looks_asymmetric(b, config_) ? DotDamage::asymmetric : 0;
    const bool dark = detector_.config().polarity == Polarity::dark_on_light;
    const S level = b.background + (dark ? S(-0.5) : S(0.5)) * b.contrast;
    dots_[i].threshold = b.contrast > S(0) && std::isfinite(level)
                             ? std::clamp(int(std::lround(level)), 0, 255)
                             : -1;
  }

  /// The blob nearest `predicted` inside a square window, within `gate`, of a plausible area
  /// (area_scale: expected area change), and not the blob of an already found dot. The window
  /// is thresholded at `threshold` when it is ≥ 0, else in the window_threshold mode.
  /// one_dot: the window is expected to hold the dot alone, and is measured as one dot
  /// (BlobDetector::detect_single); nothing is found when it holds anything else.
  const Blob<S>* search(const GrayImageView& image, const Vec2<S>& predicted, S half, S gate,
                        int area, S area_scale, const std::array<bool, M>& found,
                        int threshold = -1, bool one_dot = false) {
    // Far outside any frame (or not finite): nothing to search, and the int casts stay defined.
    if (!(std::abs(predicted.x()) < S(1e6)) || !(std::abs(predicted.y()) < S(1e6))) return nullptr;
    const int h = int(std::ceil(std::min(half, S(4 * std::max(image.width(), image.height())))));
    const Rect window{int(std::floor(predicted.x())) - h, int(std::floor(predicted.y())) - h,
                      2 * h + 2, 2 * h + 2};
    const DetectorConfig& c = detector_.config();
    const DetectionStatus ds =
        threshold >= 0 ? detect_with(image, window, ThresholdMode::fixed, threshold, one_dot)
                       : detect_with(image, window, config_.window_threshold, c.threshold, one_dot);
    if (ds != DetectionStatus::ok && ds != DetectionStatus::too_many_blobs) return nullptr;
    const Blob<S>* best = nullptr;
    S best_distance = gate;
    for (const Blob<S>& b : detector_.blobs()) {
      if (area > 0) {
        const S expected = S(area) * area_scale;
        const S ratio = S(b.area) / expected;
        if (ratio > config_.max_area_ratio || ratio < S(1) / config_.max_area_ratio) continue;
      }
      bool claimed = false;
      for (std::size_t j = 0; j < M; ++j)
        if (found[j] && (dots_[j].centre - b.centre).norm() < S(1)) claimed = true;
      if (claimed) continue;
      const S dist = (b.centre - predicted).norm();
      if (dist <= best_distance) {
        best_distance = dist;
        best = &b;
      }
    }
    return best;
  }

  /// The subset of the detector's blobs, in desired order, that best fits a similarity of `model`
  /// (residual relative to the scale). The detector's blobs stay valid until its next detect().
  bool best_subset(const std::array<Vec2<S>, M>& model, std::array<int, M>& chosen, S& residual) {
    bool any = false;
    residual = S(1e30);
    each_subset_fit(model, [&](const std::array<int, M>& idx, const Similarity<S>& sim) {
      const S r = sim.rms_residual / sim.scale;
      if (r < residual) {
        residual = r;
        chosen = idx;
        any = true;
      }
    });
    return any;
  }

  /// For every K of the detector's first max_candidates blobs, ordered like `model`
  /// (order_by_angle), with a valid similarity from `model` to them: visit(their indices in
  /// the model's order, the similarity).
  template <std::size_t K, class Visit>
  void each_subset_fit(const std::array<Vec2<S>, K>& model, Visit visit) const {
    const int n = std::min(int(detector_.blobs().size()), config_.max_candidates);
    for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
      if (std::popcount(mask) != int(K)) continue;
      std::array<int, K> idx{};
      std::array<Vec2<S>, K> pts{};
      for (int b = 0, k = 0; b < n; ++b)
        if (mask & (1u << b)) {
          idx[std::size_t(k)] = b;
          pts[std::size_t(k++)] = detector_.blobs()[std::size_t(b)].centre;
        }
      const std::array<int, K> order = order_by_angle<S, K>(pts, model);
      std::array<Vec2<S>, K> ordered{};
      std::array<int, K> chosen{};
      for (std::size_t j = 0; j < K; ++j) {
        ordered[j] = pts[std::size_t(order[j])];
        chosen[j] = idx[std::size_t(order[j])];
      }
      std::array<bool, K> all{};
      all.fill(true);
      const Similarity<S> sim = fit_similarity(model, ordered, all);
      if (sim.valid && sim.scale > S(0)) visit(chosen, sim);
    }
  }

  /// initialise() without dot m: the N − 1 blobs, in the desired order less m, that fit a
  /// similarity of the desired configuration within shape_tolerance with the smallest rotation
  /// (a square's three corners fit any three of its corners, a quarter turn apart).
  InitStatus initialise_partial(const std::array<Vec2<S>, M>& desired) {
    constexpr std::size_t K = M - 1;
    std::size_t best_missing = M;
    std::array<int, K> best{};
    Similarity<S> best_sim;
    S best_rotation = S(1e30);
    for (std::size_t m = 0; m < M; ++m) {
      std::array<Vec2<S>, K> model{};
      for (std::size_t j = 0, k = 0; j < M; ++j)
        if (j != m) model[k++] = desired[j];
      each_subset_fit(model, [&](const std::array<int, K>& idx, const Similarity<S>& sim) {
        const S rotation = std::abs(std::arg(sim.a));
        if (sim.rms_residual / sim.scale <= config_.shape_tolerance && rotation < best_rotation) {
          best_rotation = rotation;
          best_missing = m;
          best_sim = sim;
          best = idx;
        }
      });
    }
    if (best_missing == M) return InitStatus::no_consistent_set;
    for (std::size_t i = 0, k = 0; i < M; ++i)
      if (i != best_missing) take(i, detector_.blobs()[std::size_t(best[k++])]);
    S semi_major = S(0);
    for (std::size_t i = 0; i < M; ++i)
      if (i != best_missing) semi_major += dots_[i].semi_major / S(K);
    if (any_damaged(best_missing)) return InitStatus::damaged_dot;
    for (std::size_t i = 0; i < M; ++i) {
      TrackedDot<S>& d = dots_[i];
      if (i == best_missing) {  // where the others put it, to be searched there
        d = TrackedDot<S>{};
        d.centre = best_sim.apply(desired[i]);
        d.semi_major = semi_major;
        d.status = DotStatus::lost;
      } else {
        d.status = DotStatus::tracked;
      }
      d.displacement.setZero();
      d.lost_frames = 0;
      d.prediction_error = S(-1);
      reference_[i] = d.centre;
      reference_area_[i] = measured_area(d);
    }
    initialised_ = true;
    status_ = TrackingStatus::some_lost;
    return InitStatus::partial;
  }

  /// At most one dot left: detect in the whole frame and match the last complete configuration.
  void redetect_all(const GrayImageView& image, std::array<bool, M>& found) {
    const DetectionStatus ds = detect_full_frame(image);
    if (ds != DetectionStatus::ok) return;
    const int n = int(detector_.blobs().size());
    if (n < N || n > config_.max_candidates) return;
    std::array<int, M> chosen{};
    S residual = S(0);
    if (!best_subset(reference_, chosen, residual)) return;
    if (residual > config_.shape_tolerance) return;
    // The one dot still found must agree with the set, or the set is not the target.
    for (std::size_t i = 0; i < M; ++i)
      if (found[i] &&
          (detector_.blobs()[std::size_t(chosen[i])].centre - dots_[i].centre).norm() > S(2))
        return;
    for (std::size_t i = 0; i < M; ++i) {
      take(i, detector_.blobs()[std::size_t(chosen[i])]);
      found[i] = true;
    }
  }

  DetectionStatus detect_full_frame(const GrayImageView& image) {
    const DetectionStatus ds = detect_with(image, image.bounds(), config_.full_frame_threshold,
                                           detector_.config().threshold);
    full_frame_counts_ = detector_.counts();
    return ds;
  }

  /// One detection in `region` with the given threshold mode (and fixed threshold), by
  /// detect_single() when one_dot; the detector's own configuration is restored afterwards.
  DetectionStatus detect_with(const GrayImageView& image, const Rect& region, ThresholdMode mode,
                              int threshold, bool one_dot = false) {
    DetectorConfig& c = detector_.config();
    const ThresholdMode own_mode = c.threshold_mode;
    const int own_threshold = c.threshold;
    c.threshold_mode = mode;
    c.threshold = threshold;
    const DetectionStatus ds =
        one_dot ? detector_.detect_single(image, region) : detector_.detect(image, region);
    c.threshold_mode = own_mode;
    c.threshold = own_threshold;
    return ds;
  }

  TrackerConfig<S> config_;
  BlobDetector<S> detector_;
  std::array<TrackedDot<S>, M> dots_{};
  std::array<Vec2<S>, M> reference_{};  ///< the last configuration where every dot was found
  std::array<S, M> reference_area_{};   ///< their measured_area() (0: unknown)
  DetectionCounts full_frame_counts_{};
  bool initialised_ = false;
  TrackingStatus status_ = TrackingStatus::not_initialised;
};

template <int N> using DotTrackerf = DotTracker<float, N>;
template <int N> using DotTrackerd = DotTracker<double, N>;
using FourDotTrackerf = DotTracker<float, 4>;
using FourDotTrackerd = DotTracker<double, 4>;

}  // namespace ibvs::vision
