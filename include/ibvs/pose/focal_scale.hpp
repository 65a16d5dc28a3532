// The focal length from the dots: the scale s of the model's focal lengths (true over assumed)
// that best explains a view, the pose being fitted at each s. A wrong focal length leaves a
// residual in an oblique view that no planar pose removes, and the pose that comes closest is off
// in lateral offset and heading (research/full-pose.md, ŷ ≈ k·y + 0.85·d·(k − 1/k)·θ). Seen head
// on, s only trades with the distance, and the prior keeps it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ibvs/camera.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/pose/planar_pose.hpp"
#include "ibvs/types.hpp"

namespace ibvs::pose {

/// A Gaussian belief about the focal scale s: the true focal lengths are s times the model's.
template <class S> struct FocalScale {
  S scale = S(1);
  S variance = S(0.04);  ///< σ = 0.2: a focal length within about ±20 % of the true one

  bool valid() const {
    return scale > S(0) && std::isfinite(scale) && variance > S(0) && std::isfinite(variance);
  }
};

/// The intrinsics with both focal lengths times s, the principal point kept.
template <class S> Intrinsics<S> scaled_focal(const Intrinsics<S>& camera, S s) {
  return {camera.px * s, camera.py * s, camera.u0, camera.v0};
}

template <class S> struct [[nodiscard]] FocalScaleFit {
  FocalScale<S> posterior;
  PlanarPoseEstimate<S>
      estimate;  ///< the pose's fit with the focal lengths times the posterior's s
};

/// The minimisation of fit_focal_scale (below), a pose fit at a time, so that a caller can spread
/// it over frames: start() takes the view, each advance() runs at most `fits` pose fits, and the
/// one that finishes returns the fit (or nothing, when none succeeded). Fixed-size: it holds the
/// model and the view, and allocates nothing.
template <class S, int N> class FocalScaleSearch {
 public:
  /// Starts the search of one view (fit_focal_scale's arguments); false, and nothing running,
  /// when they are invalid.
  bool start(const PlanarPoseEstimator<S, N>& model, const Features<S, N>& mean_pixels, int frames,
             const Pose2<S>& near, const FocalScale<S>& prior, S tolerance = S(1e-3)) {
    phase_ = Phase::idle;
    if (!prior.valid() || frames < 1 || !(tolerance > S(0)) || !mean_pixels.allFinite())
      return false;
    model_.emplace(model);
    pixels_ = mean_pixels;
    frames_ = frames;
    prior_ = prior;
    tolerance_ = tolerance;
    const S sigma = model.options().pixel_sigma;
    data_weight_ = S(frames) / (sigma * sigma);
    centre_ = model.layout().centre().template head<2>();
    mount_ = model.mount().translation.template head<2>();
    heading_ = near.theta;
    camera_ = Vec2<S>(near.x, near.y) + Eigen::Rotation2D<S>(near.theta) * mount_;
    const S spread = S(4) * std::sqrt(prior.variance);
    lo_ = std::max(prior.scale - spread, prior.scale / S(2));
    spacing_ = (std::min(prior.scale + spread, prior.scale * S(2)) - lo_) / S(grid - 1);
    scanned_ = 0;
    least_ = 0;
    least_value_ = std::numeric_limits<S>::infinity();
    phase_ = Phase::scan;
    return true;
  }

  bool running() const { return phase_ != Phase::idle; }

  /// Runs at most `fits` pose fits. The fit when this call finishes the search; empty while it
  /// runs, when it failed, and when nothing runs.
  std::optional<FocalScaleFit<S>> advance(int fits) {
    for (int i = 0; i < fits && phase_ != Phase::idle; ++i)
      if (auto done = step()) return done;
    return std::nullopt;
  }

 private:
  enum class Phase : std::uint8_t { idle, scan, inner_c, inner_d, golden, least, below, above };
  static constexpr int grid = 9;

  /// The pose fitted with the focal lengths times s, seeded from `near` moved as s moves it.
  /// Seeded by another s's fit, one that slid into another minimum would take the search along.
  PlanarPoseEstimate<S> fit_at(S s) const {
    const Eigen::Rotation2D<S> turn(heading_);
    const Vec2<S> origin = centre_ + (camera_ - centre_) * (s / prior_.scale) - turn * mount_;
    return model_->with_camera(scaled_focal(model_->camera(), s))
        .estimate_mean(pixels_, frames_, {origin.x(), origin.y(), heading_});
  }

  S value(S s, const PlanarPoseEstimate<S>& e) const {
    if (!e.ok()) return std::numeric_limits<S>::infinity();
    return data_weight_ * S(2 * N) * e.rms * e.rms +
           (s - prior_.scale) * (s - prior_.scale) / prior_.variance;
  }

  S objective(S s) const { return value(s, fit_at(s)); }

  /// One pose fit of the search; the fit when it was the last.
  std::optional<FocalScaleFit<S>> step() {
    static const S inverse_phi = (std::sqrt(S(5)) - S(1)) / S(2);
    switch (phase_) {
      case Phase::idle: return std::nullopt;
      case Phase::scan: {
        if (const S v = objective(lo_ + S(scanned_) * spacing_); v < least_value_) {
          least_value_ = v;
          least_ = scanned_;
        }
        if (++scanned_ < grid) return std::nullopt;
        if (!std::isfinite(least_value_)) return fail();
        a_ = lo_ + S(std::max(least_ - 1, 0)) * spacing_;
        b_ = lo_ + S(std::min(least_ + 1, grid - 1)) * spacing_;
        c_ = b_ - inverse_phi * (b_ - a_);
        d_ = a_ + inverse_phi * (b_ - a_);
        phase_ = Phase::inner_c;
        return std::nullopt;
      }
      case Phase::inner_c:
        fc_ = objective(c_);
        phase_ = Phase::inner_d;
        return std::nullopt;
      case Phase::inner_d:
        fd_ = objective(d_);
        phase_ = b_ - a_ > tolerance_ ? Phase::golden : Phase::least;
        return std::nullopt;
      case Phase::golden:
        if (fc_ <= fd_) {
          b_ = d_;
          d_ = c_;
          fd_ = fc_;
          c_ = b_ - inverse_phi * (b_ - a_);
          fc_ = objective(c_);
        } else {
          a_ = c_;
          c_ = d_;
          fc_ = fd_;
          d_ = a_ + inverse_phi * (b_ - a_);
          fd_ = objective(d_);
        }
        if (!(b_ - a_ > tolerance_)) phase_ = Phase::least;
        return std::nullopt;
      case Phase::least:
        s_ = (a_ + b_) / S(2);
        out_.estimate = fit_at(s_);
        if (!out_.estimate.ok()) return fail();
        h_ = std::max(S(10) * tolerance_, S(1e-2) * std::sqrt(prior_.variance));
        phase_ = Phase::below;
        return std::nullopt;
      case Phase::below:
        below_ = objective(s_ - h_);
        phase_ = Phase::above;
        return std::nullopt;
      case Phase::above: {
        phase_ = Phase::idle;
        S curvature = (below_ - S(2) * value(s_, out_.estimate) + objective(s_ + h_)) / (h_ * h_);
        if (!std::isfinite(curvature)) curvature = S(0);  // a fit beside it failed
        out_.posterior.scale = s_;
        // The prior alone has curvature 2/σ̄²: the data can only add to it.
        out_.posterior.variance = S(2) / std::max(curvature, S(2) / prior_.variance);
        if (!out_.posterior.valid()) return std::nullopt;
        return out_;
      }
    }
    return std::nullopt;
  }

  std::optional<FocalScaleFit<S>> fail() {
    phase_ = Phase::idle;
    return std::nullopt;
  }

  std::optional<PlanarPoseEstimator<S, N>> model_;
  Features<S, N> pixels_ = Features<S, N>::Zero();
  int frames_ = 1;
  FocalScale<S> prior_{};
  S tolerance_ = S(1e-3);
  S data_weight_ = S(0);
  Vec2<S> centre_ = Vec2<S>::Zero();
  Vec2<S> mount_ = Vec2<S>::Zero();
  Vec2<S> camera_ = Vec2<S>::Zero();
  S heading_ = S(0);
  S lo_ = S(0), spacing_ = S(0);
  int scanned_ = 0, least_ = 0;
  S least_value_ = S(0);
  S a_ = S(0), b_ = S(0), c_ = S(0), d_ = S(0), fc_ = S(0), fd_ = S(0);
  S s_ = S(0), h_ = S(0), below_ = S(0);
  FocalScaleFit<S> out_{};
  Phase phase_ = Phase::idle;
};

/// The focal scale after one view: argmin over s of C(s)/σ² + (s − s̄)²/σ̄², for the prior
/// (s̄, σ̄²) and C(s) the least reprojection cost over the pose with `model`'s focal lengths times
/// s, σ² = pixel_sigma²/frames for the mean of `frames` frames (PlanarPoseEstimator::
/// estimate_mean). A scan of nine scales over s̄ ± 4σ̄ (within s̄/2 … 2s̄) brackets the least, and
/// golden sections narrow it to `tolerance`. Each fit starts from `near`, a pose fitted with the
/// focal lengths times s̄, moved as s would move it: the camera's distance to the dots' centre
/// times s/s̄, its bearing and heading kept (scaling both keeps the image). The posterior's
/// variance is 2 over the objective's second difference at the minimum. Empty when the input is
/// invalid or no fit succeeds.
template <class S, int N>
std::optional<FocalScaleFit<S>> fit_focal_scale(const PlanarPoseEstimator<S, N>& model,
                                                const Features<S, N>& mean_pixels, int frames,
                                                const Pose2<S>& near, const FocalScale<S>& prior,
                                                S tolerance = S(1e-3)) {
  FocalScaleSearch<S, N> search;
  if (!search.start(model, mean_pixels, frames, near, prior, tolerance)) return std::nullopt;
  return search.advance(std::numeric_limits<int>::max());
}

}  // namespace ibvs::pose
