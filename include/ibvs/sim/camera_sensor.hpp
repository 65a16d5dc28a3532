// The simulated camera: where the target points are in the camera frame, their pinhole image in
// pixels with the true intrinsics (eq 20-21, 45), Gaussian pixel noise, and which points are lost.
#pragma once

#include <cstdint>
#include <random>

#include "ibvs/camera.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/pose/world_to_camera.hpp"
#include "ibvs/sim/target.hpp"
#include "ibvs/twist.hpp"
#include "ibvs/types.hpp"

namespace ibvs::sim {

/// The pixel grid: a point is seen when 0 ≤ u ≤ width and 0 ≤ v ≤ height.
struct ImageSize {
  int width = 640;
  int height = 480;
};

/// One frame. `pixels` holds the measured (noisy) pixel coordinates of every visible point;
/// `depths` the true depths Z along the optical axis (the simulator's truth, not a measurement).
template <class S, int N> struct Frame {
  Features<S, N> pixels = Features<S, N>::Zero();
  Depths<S, N> depths = Depths<S, N>::Zero();
  int visible = 0;         ///< how many of the N points are in front of the camera and in the image
  std::uint32_t lost = 0;  ///< bit i set: point i is behind the camera or out of the image

  bool all_visible() const { return visible == N; }
};

using pose::world_to_camera;

template <class S> struct CameraSensorOptions {
  Intrinsics<S> intrinsics{S(600), S(600), S(320), S(240)};  ///< the true K of eq 45
  ImageSize image{};
  S pixel_noise = S(0);   ///< σ [pixel] of the Gaussian noise added to u and v
  S min_depth = S(0.01);  ///< closer than this [m] counts as behind the camera
};

/// Deterministic: the noise comes from a std::mt19937 seeded once, so a seed fixes every frame.
template <class S, int N> class CameraSensor {
  static_assert(N >= 1 && N <= 32, "the lost-point mask has 32 bits");

 public:
  CameraSensor(const CameraSensorOptions<S>& options, std::uint32_t seed)
      : options_(options),
        rng_(seed),
        noise_(S(0), options.pixel_noise > S(0) ? options.pixel_noise : S(1)) {}

  /// The frame the camera on `mount` takes from `pose`. No noise is drawn for lost points, so
  /// the sequence of draws depends only on what is seen.
  Frame<S, N> capture(const Target<S, N>& target, const Pose2<S>& pose,
                      const CameraMount<S>& mount) {
    Frame<S, N> f = ideal(target, pose, mount);
    if (options_.pixel_noise > S(0))
      for (int i = 0; i < N; ++i)
        if (!(f.lost & (1u << i))) {
          f.pixels(2 * i) += noise_(rng_);
          f.pixels(2 * i + 1) += noise_(rng_);
        }
    return f;
  }

  /// The noise-free frame (no random draw).
  Frame<S, N> ideal(const Target<S, N>& target, const Pose2<S>& pose,
                    const CameraMount<S>& mount) const {
    Frame<S, N> f;
    for (int i = 0; i < N; ++i) {
      const Vec3<S> p = world_to_camera<S>(target.point(i), pose, mount);
      f.depths(i) = p.z();
      const auto xy = p.z() >= options_.min_depth ? project<S>(p) : std::nullopt;
      bool seen = false;
      if (xy) {
        const Vec2<S> uv = options_.intrinsics.pixel(*xy);
        f.pixels.template segment<2>(2 * i) = uv;
        seen = uv.x() >= S(0) && uv.x() <= S(options_.image.width) && uv.y() >= S(0) &&
               uv.y() <= S(options_.image.height);
      }
      if (seen)
        ++f.visible;
      else
        f.lost |= 1u << i;
    }
    return f;
  }

  const CameraSensorOptions<S>& options() const { return options_; }

 private:
  CameraSensorOptions<S> options_;
  std::mt19937 rng_;
  std::normal_distribution<S> noise_;
};

template <int N> using CameraSensorf = CameraSensor<float, N>;
template <int N> using CameraSensord = CameraSensor<double, N>;

}  // namespace ibvs::sim
