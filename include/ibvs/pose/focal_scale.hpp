// The focal length from the dots: the scale s of the model's focal lengths (true over assumed)
// that best explains a view, the pose being fitted at each s. A wrong focal length leaves a
// residual in an oblique view that no planar pose removes, and the pose that comes closest is off
// in lateral offset and heading (research/full-pose.md, ŷ ≈ k·y + 0.85·d·(k − 1/k)·θ). Seen head
// on, s only trades with the distance, and the prior keeps it.
#pragma once

#include <algorithm>
#include <cmath>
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
  if (!prior.valid() || frames < 1 || !(tolerance > S(0)) || !mean_pixels.allFinite())
    return std::nullopt;
  const S sigma = model.options().pixel_sigma;
  const S data_weight = S(frames) / (sigma * sigma);
  const Vec2<S> centre = model.layout().centre().template head<2>();
  const Vec2<S> mount = model.mount().translation.template head<2>();
  const Eigen::Rotation2D<S> turn(near.theta);
  const Vec2<S> camera = Vec2<S>(near.x, near.y) + turn * mount;
  // Seeded by another s's fit, one that slid into another minimum would take the search along.
  const auto fit_at = [&](S s) {
    const Vec2<S> origin = centre + (camera - centre) * (s / prior.scale) - turn * mount;
    return model.with_camera(scaled_focal(model.camera(), s))
        .estimate_mean(mean_pixels, frames, {origin.x(), origin.y(), near.theta});
  };
  const auto value = [&](S s, const PlanarPoseEstimate<S>& e) {
    if (!e.ok()) return std::numeric_limits<S>::infinity();
    return data_weight * S(2 * N) * e.rms * e.rms +
           (s - prior.scale) * (s - prior.scale) / prior.variance;
  };
  const auto objective = [&](S s) { return value(s, fit_at(s)); };

  const S spread = S(4) * std::sqrt(prior.variance);
  const S lo = std::max(prior.scale - spread, prior.scale / S(2));
  const S hi = std::min(prior.scale + spread, prior.scale * S(2));
  constexpr int grid = 9;
  const S spacing = (hi - lo) / S(grid - 1);
  int least = 0;
  S least_value = std::numeric_limits<S>::infinity();
  for (int i = 0; i < grid; ++i) {
    if (const S v = objective(lo + S(i) * spacing); v < least_value) {
      least_value = v;
      least = i;
    }
  }
  if (!std::isfinite(least_value)) return std::nullopt;
  S a = lo + S(std::max(least - 1, 0)) * spacing;
  S b = lo + S(std::min(least + 1, grid - 1)) * spacing;
  const S inverse_phi = (std::sqrt(S(5)) - S(1)) / S(2);
  S c = b - inverse_phi * (b - a);
  S d = a + inverse_phi * (b - a);
  S fc = objective(c);
  S fd = objective(d);
  while (b - a > tolerance) {
    if (fc <= fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - inverse_phi * (b - a);
      fc = objective(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + inverse_phi * (b - a);
      fd = objective(d);
    }
  }
  const S s = (a + b) / S(2);
  FocalScaleFit<S> out;
  out.estimate = fit_at(s);
  if (!out.estimate.ok()) return std::nullopt;
  const S h = std::max(S(10) * tolerance, S(1e-2) * std::sqrt(prior.variance));
  S curvature = (objective(s - h) - S(2) * value(s, out.estimate) + objective(s + h)) / (h * h);
  if (!std::isfinite(curvature)) curvature = S(0);  // a fit beside it failed: say nothing more
  out.posterior.scale = s;
  // The prior alone has curvature 2/σ̄²: the data can only add to it.
  out.posterior.variance = S(2) / std::max(curvature, S(2) / prior.variance);
  if (!out.posterior.valid()) return std::nullopt;
  return out;
}

}  // namespace ibvs::pose
