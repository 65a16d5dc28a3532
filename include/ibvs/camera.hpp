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

  /// The feature vector of N points, N given or, when 0, from the size of `Points`.
  template <int N, class Points> using PointsOf =
      Features<S, (N > 0 ? N : Points::RowsAtCompileTime / 2)>;

  /// Every point of (u_1, v_1, …, u_N, v_N) from pixels to normalized coordinates. N comes from
  /// the argument's size; when given, it must match.
  template <int N = 0, class Pixels>
  PointsOf<N, Pixels> normalized_features(const Eigen::MatrixBase<Pixels>& pixels) const {
    return each_point<N>(pixels, [this](const Vec2<S>& uv) { return normalized(uv); });
  }

  /// Every point of (x_1, y_1, …, x_N, y_N) from normalized coordinates to pixels (eq 45).
  template <int N = 0, class Normalized>
  PointsOf<N, Normalized> pixel_features(const Eigen::MatrixBase<Normalized>& s) const {
    return each_point<N>(s, [this](const Vec2<S>& xy) { return pixel(xy); });
  }

  /// Finite, with focal lengths > 0.
  bool valid() const {
    return px > S(0) && py > S(0) && std::isfinite(px) && std::isfinite(py) && std::isfinite(u0) &&
           std::isfinite(v0);
  }

  template <class T> Intrinsics<T> cast() const { return {T(px), T(py), T(u0), T(v0)}; }

 private:
  template <int N, class Points, class Map>
  static PointsOf<N, Points> each_point(const Eigen::MatrixBase<Points>& in, const Map& map) {
    constexpr int points = PointsOf<N, Points>::RowsAtCompileTime / 2;
    static_assert(Points::RowsAtCompileTime > 0 && Points::RowsAtCompileTime == 2 * points &&
                      Points::ColsAtCompileTime == 1,
                  "points are a fixed-size vector (p_1, q_1, ..., p_N, q_N)");
    static_assert(std::is_same_v<typename Points::Scalar, S>, "points of the intrinsics' scalar");
    PointsOf<N, Points> out;
    for (int i = 0; i < points; ++i)
      out.template segment<2>(2 * i) = map(in.template segment<2>(2 * i));
    return out;
  }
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
