// Skew-symmetric matrices and velocity twist transforms (eq 25, 32-35), and the camera mount.
#pragma once

#include "ibvs/types.hpp"

namespace ibvs {

/// [t]× of eq 25 and 33: skew(t) · p = t × p.
template <class S> Mat3<S> skew(const Vec3<S>& t) {
  Mat3<S> m;
  m << S(0), -t.z(), t.y(), t.z(), S(0), -t.x(), -t.y(), t.x(), S(0);
  return m;
}

/// The velocity twist matrix of eq 32, V = [R, [t]×R; 0, R]. With R = ᵃR_b and t = ᵃt_b (frame b's
/// orientation and origin expressed in frame a), it maps a twist (v, ω) expressed at b's origin in
/// b's axes to the same rigid motion expressed at a's origin in a's axes. ViSP:
/// vpVelocityTwistMatrix.
template <class S> Mat6<S> velocity_twist(const Mat3<S>& R, const Vec3<S>& t) {
  Mat6<S> v;
  v.template topLeftCorner<3, 3>() = R;
  v.template topRightCorner<3, 3>() = skew(t) * R;
  v.template bottomLeftCorner<3, 3>().setZero();
  v.template bottomRightCorner<3, 3>() = R;
  return v;
}

/// V(R, t)⁻¹ in closed form: the twist of the inverse transform (Rᵀ, −Rᵀt) of eq 34-35,
/// [Rᵀ, −Rᵀ[t]×; 0, Rᵀ]. No matrix inversion.
template <class S> Mat6<S> inverse_velocity_twist(const Mat3<S>& R, const Vec3<S>& t) {
  return velocity_twist<S>(R.transpose(), -(R.transpose() * t));
}

/// The inverse of a velocity twist matrix given only as the 6×6 matrix: with V = [R, B; 0, R]
/// and B = [t]×R, V⁻¹ = [Rᵀ, −RᵀBRᵀ; 0, Rᵀ].
template <class S> Mat6<S> inverse_velocity_twist(const Mat6<S>& V) {
  const Mat3<S> Rt = V.template topLeftCorner<3, 3>().transpose();
  Mat6<S> inv;
  inv.template topLeftCorner<3, 3>() = Rt;
  inv.template topRightCorner<3, 3>() = -Rt * V.template topRightCorner<3, 3>() * Rt;
  inv.template bottomLeftCorner<3, 3>().setZero();
  inv.template bottomRightCorner<3, 3>() = Rt;
  return inv;
}

/// Where the camera sits on the robot: its pose in the robot frame F_d (x forward, y left, z up,
/// origin mid-axle). The camera frame F_c is z along the optical axis, x right, y down.
template <class S> struct CameraMount {
  Mat3<S> rotation;     ///< R_c^d: the camera's axes expressed in the robot frame (columns)
  Vec3<S> translation;  ///< t_c^d: the camera centre in the robot frame [m]

  /// A camera looking straight ahead along the robot's x axis, upright, at `position` in F_d:
  /// z_c = x_d, x_c = −y_d, y_c = −z_d.
  static CameraMount forward_looking(const Vec3<S>& position) {
    Mat3<S> r;
    r << S(0), S(0), S(1),  //
        S(-1), S(0), S(0),  //
        S(0), S(-1), S(0);
    return {r, position};
  }

  /// V_d^c of eq 32 with R_d^c = (R_c^d)ᵀ and t_d^c = −(R_c^d)ᵀ t_c^d (eq 34-35): maps a twist of
  /// the robot frame (in F_d) to the twist of the camera frame (in F_c). ViSP calls it cVe.
  Mat6<S> robot_to_camera_twist() const { return inverse_velocity_twist<S>(rotation, translation); }

  /// [V_d^c]⁻¹ = V(R_c^d, t_c^d): camera-frame twist → robot-frame twist, the factor of eq 31/37.
  Mat6<S> camera_to_robot_twist() const { return velocity_twist<S>(rotation, translation); }

  /// Finite, with a rotation orthonormal to 1e-3.
  bool valid() const {
    const Mat3<S> RtR = rotation.transpose() * rotation;
    return rotation.allFinite() && translation.allFinite() &&
           (RtR - Mat3<S>::Identity()).template lpNorm<Eigen::Infinity>() < S(1e-3);
  }

  template <class T> CameraMount<T> cast() const {
    return {rotation.template cast<T>(), translation.template cast<T>()};
  }
};

using CameraMountf = CameraMount<float>;
using CameraMountd = CameraMount<double>;

}  // namespace ibvs
