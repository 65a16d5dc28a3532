// Lens distortion between the pinhole's normalized coordinates (x_m, y_m) of eq 20-21 and the
// distorted ones a real lens images them at. Two models, with the coefficients' order of OpenCV
// and of ROS's camera_info:
// - Brown–Conrady ("plumb_bob"; OpenCV's k1, k2, p1, p2, k3): with r² = x² + y²,
//     x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + 2 p1 x y + p2 (r² + 2 x²)
//     y_d = y (1 + k1 r² + k2 r⁴ + k3 r⁶) + p1 (r² + 2 y²) + 2 p2 x y
// - equidistant fisheye (OpenCV's cv::fisheye, ROS's "equidistant"; k1 … k4): with θ = atan r,
//     θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),   (x_d, y_d) = (θ_d / r) (x, y)
// A measured dot centre is distorted; undistort() inverts the model by Newton's method, fixed
// size and allocation-free, before eq 47 uses the point.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "ibvs/camera.hpp"
#include "ibvs/nodiscard.hpp"
#include "ibvs/types.hpp"

namespace ibvs {

enum class DistortionModel : std::uint8_t {
  none,           ///< an ideal pinhole
  brown_conrady,  ///< radial k1, k2, k3 and tangential p1, p2
  equidistant,    ///< fisheye: θ_d polynomial in the angle θ from the optical axis
};

constexpr const char* to_string(DistortionModel m) {
  switch (m) {
    case DistortionModel::none: return "none";
    case DistortionModel::brown_conrady: return "brown_conrady";
    case DistortionModel::equidistant: return "equidistant";
  }
  return "unknown";
}

enum class IBVS_NODISCARD_ENUM UndistortStatus : std::uint8_t {
  ok,
  invalid_point,  ///< NaN or infinite
  not_converged,  ///< no inverse within the iterations: beyond where the lens model folds over
};

constexpr const char* to_string(UndistortStatus s) {
  switch (s) {
    case UndistortStatus::ok: return "ok";
    case UndistortStatus::invalid_point: return "invalid_point";
    case UndistortStatus::not_converged: return "not_converged";
  }
  return "unknown";
}

template <class S> struct [[nodiscard]] Undistorted {
  Vec2<S> point = Vec2<S>::Zero();  ///< ideal normalized (x_m, y_m); zero unless ok
  UndistortStatus status = UndistortStatus::ok;
  bool ok() const { return status == UndistortStatus::ok; }
};

template <class S> struct LensDistortion {
  DistortionModel model = DistortionModel::none;
  /// brown_conrady: k1, k2, p1, p2, k3 (OpenCV's order); equidistant: k1, k2, k3, k4 (the fifth
  /// is unused and must be 0).
  std::array<S, 5> k{};

  static constexpr int max_iterations = 20;

  /// Ideal normalized (x, y) → distorted normalized (x_d, y_d).
  Vec2<S> distort(const Vec2<S>& p) const {
    switch (model) {
      case DistortionModel::none: return p;
      case DistortionModel::brown_conrady: return brown_conrady(p, nullptr);
      case DistortionModel::equidistant: {
        const S r = p.norm();
        return r > S(0) ? Vec2<S>(p * (theta_d(std::atan(r), nullptr) / r)) : p;
      }
    }
    return p;
  }

  /// Distorted normalized (x_d, y_d) → ideal (x, y): the inverse of distort() on the part of the
  /// image where the model is one-to-one, to 1e-6 of a normalized unit in float (under 1e-3 px
  /// at f = 600 px) and 1e-12 in double.
  Undistorted<S> undistort(const Vec2<S>& d) const {
    if (!d.allFinite()) return {Vec2<S>::Zero(), UndistortStatus::invalid_point};
    switch (model) {
      case DistortionModel::none: return {d, UndistortStatus::ok};
      case DistortionModel::brown_conrady: return undistort_brown_conrady(d);
      case DistortionModel::equidistant: return undistort_equidistant(d);
    }
    return {Vec2<S>::Zero(), UndistortStatus::not_converged};
  }

  /// ∂(x_d, y_d)/∂(x, y) of the Brown–Conrady model at p.
  Mat2<S> brown_conrady_jacobian(const Vec2<S>& p) const {
    Mat2<S> J;
    (void)brown_conrady(p, &J);
    return J;
  }

  /// Finite coefficients, of a known model, and none where the model has none.
  bool valid() const {
    for (const S c : k)
      if (!std::isfinite(c)) return false;
    if (model == DistortionModel::none) return k == std::array<S, 5>{};
    if (model == DistortionModel::equidistant) return k[4] == S(0);
    return model == DistortionModel::brown_conrady;
  }

  template <class T> LensDistortion<T> cast() const {
    return {model, {T(k[0]), T(k[1]), T(k[2]), T(k[3]), T(k[4])}};
  }

 private:
  static constexpr S tolerance() { return std::is_same_v<S, float> ? S(1e-6) : S(1e-12); }

  Vec2<S> brown_conrady(const Vec2<S>& p, Mat2<S>* J) const {
    const S x = p.x(), y = p.y(), r2 = x * x + y * y;
    const S k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3], k3 = k[4];
    const S radial = S(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
    if (J) {
      const S dradial = k1 + r2 * (S(2) * k2 + S(3) * k3 * r2);  // ∂radial/∂(r²)
      (*J)(0, 0) = radial + S(2) * x * x * dradial + S(2) * p1 * y + S(6) * p2 * x;
      (*J)(0, 1) = S(2) * x * y * dradial + S(2) * p1 * x + S(2) * p2 * y;
      (*J)(1, 0) = S(2) * x * y * dradial + S(2) * p1 * x + S(2) * p2 * y;
      (*J)(1, 1) = radial + S(2) * y * y * dradial + S(6) * p1 * y + S(2) * p2 * x;
    }
    return {x * radial + S(2) * p1 * x * y + p2 * (r2 + S(2) * x * x),
            y * radial + p1 * (r2 + S(2) * y * y) + S(2) * p2 * x * y};
  }

  /// θ_d(θ) and, if asked, dθ_d/dθ.
  S theta_d(S t, S* derivative) const {
    const S t2 = t * t;
    const S poly = S(1) + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])));
    if (derivative)
      *derivative =
          S(1) + t2 * (S(3) * k[0] + t2 * (S(5) * k[1] + t2 * (S(7) * k[2] + t2 * S(9) * k[3])));
    return t * poly;
  }

  /// Newton's method on distort(p) = d from p = d; every step must shrink the residual, and the
  /// Jacobian must stay orientation-preserving (a fold of the model is no inverse).
  Undistorted<S> undistort_brown_conrady(const Vec2<S>& d) const {
    Vec2<S> p = d;
    const S scale = std::max(S(1), d.norm());
    for (int i = 0; i < max_iterations; ++i) {
      Mat2<S> J;
      const Vec2<S> residual = brown_conrady(p, &J) - d;
      const S det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
      if (!(det > S(0))) break;
      if (residual.norm() <= tolerance() * scale) return {p, UndistortStatus::ok};
      const Vec2<S> step{(J(1, 1) * residual.x() - J(0, 1) * residual.y()) / det,
                         (J(0, 0) * residual.y() - J(1, 0) * residual.x()) / det};
      p -= step;
      if (!p.allFinite()) break;
    }
    return {Vec2<S>::Zero(), UndistortStatus::not_converged};
  }

  /// θ from θ_d by Newton's method on [0, π/2), then r = tan θ along the distorted direction.
  Undistorted<S> undistort_equidistant(const Vec2<S>& d) const {
    const S td = d.norm();
    if (td == S(0)) return {d, UndistortStatus::ok};
    constexpr S quarter_turn = S(1.5707963267948966);
    S t = std::min(td, S(0.99) * quarter_turn);
    for (int i = 0; i < max_iterations; ++i) {
      S slope = 0;
      const S residual = theta_d(t, &slope) - td;
      if (std::abs(residual) <= tolerance() * std::max(S(1), td)) {
        if (!(slope > S(0)) || !(t < quarter_turn)) break;
        return {Vec2<S>(d * (std::tan(t) / td)), UndistortStatus::ok};
      }
      if (!(slope > S(0))) break;
      t -= residual / slope;
      if (!(t >= S(0) && t < quarter_turn)) break;
    }
    return {Vec2<S>::Zero(), UndistortStatus::not_converged};
  }
};

using LensDistortionf = LensDistortion<float>;
using LensDistortiond = LensDistortion<double>;

/// Measured pixels (u_1, v_1, …) of a distorted image → ideal normalized features (eq 47 after
/// the lens is undone). The first point that cannot be undistorted gives its status; the features
/// are then zero.
template <class S, int N>
UndistortStatus undistorted_features(const Features<S, N>& pixels, const Intrinsics<S>& K,
                                     const LensDistortion<S>& lens, Features<S, N>& out) {
  for (int i = 0; i < N; ++i) {
    const Undistorted<S> u = lens.undistort(K.normalized(pixels.template segment<2>(2 * i)));
    if (!u.ok()) {
      out.setZero();
      return u.status;
    }
    out.template segment<2>(2 * i) = u.point;
  }
  return UndistortStatus::ok;
}

}  // namespace ibvs
