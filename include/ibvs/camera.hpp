// Pinhole camera: intrinsics, pixel ↔ normalized coordinates (eq 20-21, 45-47) and projection.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

#include "ibvs/types.hpp"

namespace ibvs {

/// Pinhole intrinsics without distortion, named as in ViSP's vpCameraParameters:
/// px = f_c·k_u and py = f_c·k_v are the focal length in pixels, (u0, v0) the principal point.
template <class S> struct Intrinsics {
  S px;
  S py;
  S u0;
  S v0;

  /// W of eq 45-46: (x_m, y_m, 1) → (u, v, 1).
  Mat3<S> W() const {
    Mat3<S> w;
    w << px, S(0), u0, S(0), py, v0, S(0), S(0), S(1);
    return w;
  }

  /// Pixel (u, v) → normalized (x_m, y_m): eq 20-21, or eq 47 with these as the assumed Ŵ.
  Vec2<S> normalized(const Vec2<S>& pixel) const {
    return {(pixel.x() - u0) / px, (pixel.y() - v0) / py};
  }

  /// Normalized (x_m, y_m) → pixel (u, v): eq 45.
  Vec2<S> pixel(const Vec2<S>& xy) const { return {u0 + px * xy.x(), v0 + py * xy.y()}; }

  /// Every point of (u_1, v_1, …, u_N, v_N) from pixels to normalized coordinates. N comes from
  /// the argument's size; when given, it must match.
  template <int N = 0, class Pixels>
  Features<S, (N > 0 ? N : Pixels::RowsAtCompileTime / 2)> normalized_features(
      const Eigen::MatrixBase<Pixels>& pixels) const {
    constexpr int points = N > 0 ? N : Pixels::RowsAtCompileTime / 2;
    static_assert(
        points > 0 && Pixels::RowsAtCompileTime == 2 * points && Pixels::ColsAtCompileTime == 1,
        "pixels are a fixed-size vector (u_1, v_1, ..., u_N, v_N)");
    static_assert(std::is_same_v<typename Pixels::Scalar, S>, "pixels of the intrinsics' scalar");
    Features<S, points> s;
    for (int i = 0; i < points; ++i) {
      s.template segment<2>(2 * i) = normalized(pixels.template segment<2>(2 * i));
    }
    return s;
  }

  /// Finite, with focal lengths > 0.
  bool valid() const {
    return px > S(0) && py > S(0) && std::isfinite(px) && std::isfinite(py) && std::isfinite(u0) &&
           std::isfinite(v0);
  }

  template <class T> Intrinsics<T> cast() const { return {T(px), T(py), T(u0), T(v0)}; }
};

using Intrinsicsf = Intrinsics<float>;
using Intrinsicsd = Intrinsics<double>;

/// How far inside a width × height image the nearest of the points (u_1, v_1, …, u_N, v_N) is
/// [pixel]: negative when one is outside.
template <class S, int N> S border_distance(const Features<S, N>& pixels, int width, int height) {
  S d = std::numeric_limits<S>::infinity();
  for (int i = 0; i < N; ++i) {
    const S u = pixels(2 * i), v = pixels(2 * i + 1);
    d = std::min({d, u, S(width) - u, v, S(height) - v});
  }
  return d;
}

/// Perspective projection of a point given in the camera frame (z forward, x right, y down):
/// (x_m, y_m) = (X/Z, Y/Z), eq 20-21. Empty when the point is not in front of the camera
/// (Z ≤ 0) or not finite: such a point has no image and is never divided by.
template <class S> std::optional<Vec2<S>> project(const Vec3<S>& point) {
  if (!point.allFinite() || !(point.z() > S(0))) return std::nullopt;
  return Vec2<S>(point.x() / point.z(), point.y() / point.z());
}

}  // namespace ibvs
