// "Teach by showing": the robot's planar pose relative to the goal from the homography between
// the goal image s* and the current image s of N coplanar dots (a wall). Hartley's normalized
// DLT gives H with x ~ H x*; H = R + t n*ᵀ/d* (X = R X* + t, n*ᵀX* = d*) is then decomposed
// under the constraints of a planar robot in front of a vertical wall.
#pragma once

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "ibvs/angle.hpp"
#include "ibvs/feature_check.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/status.hpp"
#include "ibvs/twist.hpp"
#include "ibvs/types.hpp"

namespace ibvs::pose {

namespace detail {

/// Finite, pairwise distinct and not on one line; for four points no three on one line either
/// (the DLT of four points needs them in general position).
template <class S, int N> Status check_homography_points(const Features<S, N>& s) {
  if (!s.allFinite()) return Status::non_finite_input;
  const FeatureCheckOptions<S> o{};
  PointCoordinates<S, N> p;
  for (int i = 0; i < N; ++i) {
    p.xs[i] = s[2 * i];
    p.ys[i] = s[2 * i + 1];
  }
  if (any_pair_closer<S, N>(p, o.min_separation)) return Status::coincident_points;
  if (points_are_collinear<S, N>(p, o.collinearity_tolerance)) return Status::collinear_points;
  if constexpr (N == 4) {
    for (int skip = 0; skip < 4; ++skip) {
      PointCoordinates<S, 3> q;
      for (int i = 0, k = 0; i < 4; ++i) {
        if (i == skip) continue;
        q.xs[k] = p.xs[i];
        q.ys[k++] = p.ys[i];
      }
      if (points_are_collinear<S, 3>(q, o.collinearity_tolerance)) return Status::collinear_points;
    }
  }
  return Status::ok;
}

/// Hartley's normalization T: centroid to the origin, mean distance from it √2.
template <class S, int N> Mat3<S> hartley_normalization(const Features<S, N>& s) {
  const Eigen::Map<const Eigen::Matrix<S, 2, N>> p(s.data());
  const Vec2<S> c = p.rowwise().mean();
  const S mean_distance = (p.colwise() - c).colwise().norm().mean();
  const S k = std::sqrt(S(2)) / mean_distance;
  Mat3<S> t;
  t << k, S(0), -k * c.x(), S(0), k, -k * c.y(), S(0), S(0), S(1);
  return t;
}

/// The mount's rotation orthonormal and proper, both parts finite.
template <class S> bool mount_is_valid(const CameraMount<S>& m) {
  if (!m.rotation.allFinite() || !m.translation.allFinite()) return false;
  const Mat3<S> RtR = m.rotation.transpose() * m.rotation;
  return (RtR - Mat3<S>::Identity()).template lpNorm<Eigen::Infinity>() < S(1e-3) &&
         m.rotation.determinant() > S(0);
}

/// 2×2 rotation by a.
template <class S> Mat2<S> rotation2(S a) {
  Mat2<S> r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return r;
}

/// The planar model in robot axes: H_d = blkdiag(R(α) + τ nᵀ, 1), n = (cos φ, sin φ), τ = t_d/d*.
template <class S> struct PlanarModel {
  S alpha;
  Vec2<S> tau;
  S phi;

  Mat3<S> robot_axes_homography() const {
    Mat3<S> h = Mat3<S>::Identity();
    h.template topLeftCorner<2, 2>() =
        rotation2(alpha) + tau * Vec2<S>(std::cos(phi), std::sin(phi)).transpose();
    return h;
  }
};

/// Σ‖π(H x*_i) − x_i‖² of the model, H = R_mᵀ H_d R_m in camera axes (eq x ~ H x*), and whether
/// every point maps in front of the current camera ((H x*_i)_z > 0, i.e. Z_i/Z*_i > 0).
template <class S, int N> S transfer_cost(const PlanarModel<S>& m, const Mat3<S>& Rm,
                                          const Features<S, N>& from, const Features<S, N>& to,
                                          bool* in_front) {
  const Mat3<S> H = Rm.transpose() * m.robot_axes_homography() * Rm;
  S cost = S(0);
  bool front = true;
  for (int i = 0; i < N; ++i) {
    const Vec3<S> g = H * Vec3<S>(from[2 * i], from[2 * i + 1], S(1));
    front = front && g.z() > S(0);
    cost += (g.template head<2>() / g.z() - to.template segment<2>(2 * i)).squaredNorm();
  }
  if (in_front) *in_front = front;
  return cost;
}

/// Levenberg-Marquardt on (α, τ₁, τ₂, φ) minimizing the transfer cost: the constraints
/// exact, the reprojection error least squares. Analytic Jacobian of π(H(p) x*_i).
template <class S, int N> PlanarModel<S> refine(PlanarModel<S> m, const Mat3<S>& Rm,
                                                const Features<S, N>& from,
                                                const Features<S, N>& to) {
  using Mat4 = Eigen::Matrix<S, 4, 4>;
  using Vec4 = Eigen::Matrix<S, 4, 1>;
  S cost = transfer_cost<S, N>(m, Rm, from, to, nullptr);
  S mu = S(1e-3);
  for (int iteration = 0; iteration < 30; ++iteration) {
    const Vec2<S> n(std::cos(m.phi), std::sin(m.phi)), n_perp(-std::sin(m.phi), std::cos(m.phi));
    Mat2<S> dR;
    dR << -std::sin(m.alpha), -std::cos(m.alpha), std::cos(m.alpha), -std::sin(m.alpha);
    // ∂H_d/∂p_k in the top-left 2×2 block, then brought to camera axes.
    Mat3<S> dH[4];
    for (auto& d : dH) d.setZero();
    dH[0].template topLeftCorner<2, 2>() = dR;
    dH[1].template topLeftCorner<2, 2>() = Vec2<S>::UnitX() * n.transpose();
    dH[2].template topLeftCorner<2, 2>() = Vec2<S>::UnitY() * n.transpose();
    dH[3].template topLeftCorner<2, 2>() = m.tau * n_perp.transpose();
    for (auto& d : dH) d = (Rm.transpose() * d * Rm).eval();
    const Mat3<S> H = Rm.transpose() * m.robot_axes_homography() * Rm;
    Mat4 JtJ = Mat4::Zero();
    Vec4 Jtr = Vec4::Zero();
    for (int i = 0; i < N; ++i) {
      const Vec3<S> x(from[2 * i], from[2 * i + 1], S(1));
      const Vec3<S> g = H * x;
      const S iz = S(1) / g.z();
      const Vec2<S> r = g.template head<2>() * iz - to.template segment<2>(2 * i);
      Eigen::Matrix<S, 2, 3> dpi;
      dpi << iz, S(0), -g.x() * iz * iz, S(0), iz, -g.y() * iz * iz;
      Eigen::Matrix<S, 2, 4> J;
      for (int k = 0; k < 4; ++k) J.col(k) = dpi * (dH[k] * x);
      JtJ.noalias() += J.transpose() * J;
      Jtr.noalias() += J.transpose() * r;
    }
    const S scale = JtJ.diagonal().maxCoeff();
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Mat4 A = JtJ;
      A.diagonal() += mu * (JtJ.diagonal() + Vec4::Constant(scale * S(1e-6)));
      const Vec4 step = A.ldlt().solve(-Jtr);
      const PlanarModel<S> next{m.alpha + step(0), m.tau + step.template segment<2>(1),
                                m.phi + step(3)};
      bool front = false;
      const S next_cost = transfer_cost<S, N>(next, Rm, from, to, &front);
      if (front && next_cost <= cost) {
        const bool converged = cost - next_cost <= cost * S(16) * Eigen::NumTraits<S>::epsilon();
        m = next;
        cost = next_cost;
        mu = std::max(mu / S(10), S(1e-9));
        improved = true;
        if (converged) return m;
      } else {
        mu *= S(10);
      }
    }
    if (!improved) return m;
  }
  return m;
}

/// The plane's horizontal normal in robot axes from the desired points X*_i (robot axes): the
/// normal of the principal axis of their floor projection, pointing away from the camera.
template <class S, int N> Vec2<S> wall_normal_from_points(const Eigen::Matrix<S, 3, N>& X) {
  const Eigen::Matrix<S, 2, N> P = X.template topRows<2>();
  const Vec2<S> c = P.rowwise().mean();
  const Eigen::Matrix<S, 2, N> D = P.colwise() - c;
  const Mat2<S> C = D * D.transpose();
  const S axis = std::atan2(S(2) * C(0, 1), C(0, 0) - C(1, 1)) / S(2);  // major axis angle
  const Vec2<S> n(-std::sin(axis), std::cos(axis));
  return n.dot(c) < S(0) ? Vec2<S>(-n) : n;
}

/// With the normal n fixed, H = R_mᵀ blkdiag(R(α) + τ nᵀ, 1) R_m is affine in (cos α, sin α, τ):
/// the two rows of [x]× H x* = 0 per point are a linear least-squares problem (2N×4).
template <class S, int N> PlanarModel<S> linear_planar_fit(const Vec2<S>& n, const Mat3<S>& Rm,
                                                           const Features<S, N>& from,
                                                           const Features<S, N>& to) {
  Mat3<S> G[5];  // H = G₀ + v₁G₁ + … + v₄G₄, v = (cos α, sin α, τ₁, τ₂)
  for (auto& g : G) g.setZero();
  G[0](2, 2) = S(1);
  G[1].template topLeftCorner<2, 2>().setIdentity();
  G[2](0, 1) = S(-1);
  G[2](1, 0) = S(1);
  G[3].template topLeftCorner<2, 2>() = Vec2<S>::UnitX() * n.transpose();
  G[4].template topLeftCorner<2, 2>() = Vec2<S>::UnitY() * n.transpose();
  for (auto& g : G) g = (Rm.transpose() * g * Rm).eval();
  Eigen::Matrix<S, 2 * N, 4> M;
  Eigen::Matrix<S, 2 * N, 1> b;
  for (int i = 0; i < N; ++i) {
    const Vec3<S> x(from[2 * i], from[2 * i + 1], S(1));
    const S u = to[2 * i], v = to[2 * i + 1];
    for (int k = 0; k < 5; ++k) {
      const Vec3<S> g = G[k] * x;
      const Vec2<S> e(v * g.z() - g.y(), g.x() - u * g.z());
      if (k == 0)
        b.template segment<2>(2 * i) = -e;
      else
        M.template block<2, 1>(2 * i, k - 1) = e;
    }
  }
  const Eigen::Matrix<S, 4, 1> sol = (M.transpose() * M).ldlt().solve(M.transpose() * b);
  return {std::atan2(sol(1), sol(0)), sol.template tail<2>(), std::atan2(n.y(), n.x())};
}

}  // namespace detail

/// Hartley's normalized DLT (Hartley & Zisserman, Alg. 4.2): the H with x_to ~ H x_from for N ≥ 4
/// points, scaled to ‖H‖_F = 1 with (H x_from)_z > 0 on average. Bad points (non-finite,
/// coincident, collinear, or for N = 4 three on one line) give *status ≠ ok and H = 0.
template <class S, int N> Mat3<S> normalized_dlt_homography(const Features<S, N>& from,
                                                            const Features<S, N>& to,
                                                            Status* status = nullptr) {
  static_assert(N >= 4, "a homography needs four points");
  Status why = detail::check_homography_points<S, N>(from);
  if (why == Status::ok) why = detail::check_homography_points<S, N>(to);
  if (why != Status::ok) {
    if (status) *status = why;
    return Mat3<S>::Zero();
  }
  const Mat3<S> Tf = detail::hartley_normalization<S, N>(from);
  const Mat3<S> Tt = detail::hartley_normalization<S, N>(to);
  // Two rows of x̂_to × (Ĥ x̂_from) = 0 per point; zero rows pad four points to a square 9×9.
  constexpr int rows = 2 * N > 9 ? 2 * N : 9;
  Eigen::Matrix<S, rows, 9> A = Eigen::Matrix<S, rows, 9>::Zero();
  for (int i = 0; i < N; ++i) {
    const Vec3<S> x = Tf * Vec3<S>(from[2 * i], from[2 * i + 1], S(1));
    const Vec3<S> y = Tt * Vec3<S>(to[2 * i], to[2 * i + 1], S(1));
    A.row(2 * i) << S(0), S(0), S(0), -x.transpose(), y.y() * x.transpose();
    A.row(2 * i + 1) << x.transpose(), S(0), S(0), S(0), -y.x() * x.transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix<S, rows, 9>> svd(A, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  // A second (near) null vector: the points do not fix H, which only lines do to points.
  if (!(sv(7) > S(64) * Eigen::NumTraits<S>::epsilon() * sv(0))) {
    if (status) *status = Status::collinear_points;
    return Mat3<S>::Zero();
  }
  const Eigen::Matrix<S, 9, 1> h = svd.matrixV().col(8);
  const Mat3<S> Hn = Eigen::Map<const Eigen::Matrix<S, 3, 3, Eigen::RowMajor>>(h.data());
  Mat3<S> Tt_inverse;
  const S k = Tt(0, 0);
  Tt_inverse << S(1) / k, S(0), -Tt(0, 2) / k, S(0), S(1) / k, -Tt(1, 2) / k, S(0), S(0), S(1);
  Mat3<S> H = Tt_inverse * Hn * Tf;  // H = T_to⁻¹ Ĥ T_from
  S z = S(0);
  for (int i = 0; i < N; ++i) z += H.row(2).dot(Vec3<S>(from[2 * i], from[2 * i + 1], S(1)));
  H /= (z < S(0) ? -H.norm() : H.norm());
  if (status) *status = H.allFinite() ? Status::ok : Status::numerical_failure;
  return H.allFinite() ? H : Mat3<S>::Zero();
}

template <class S> struct PlanarMotionOptions {
  /// RMS transfer error [normalized units] above which the planar model does not explain the
  /// images (≈ 6 px at f = 600): Status::no_planar_solution.
  S max_residual = S(0.01);
  /// Of two minima that both explain the images, one whose transfer error is above
  /// residual_ratio times the other's plus residual_floor (≈ 0.06 px at f = 600: exact images
  /// leave both roots near 0) is not taken, however well its plane fits the desired points.
  S residual_ratio = S(1.25);
  S residual_floor = S(1e-4);
};

/// The robot's pose in the goal robot frame (x forward of the goal, y to its left, θ counter-
/// clockwise [m, rad]), and `residual`: the RMS over the points of ‖π(H x*_i) − x_i‖, the planar
/// model's transfer error in normalized image units.
template <class S> struct [[nodiscard]] PlanarMotion {
  Pose2<S> pose{};
  Status status = Status::ok;
  S residual = S(0);

  bool ok() const { return status == Status::ok; }
};

/// The current pose relative to the goal from the desired image s* with its depths Z*_i and the
/// current image s, all N dots on one vertical plane.
///
/// Method: not a general (Faugeras or Malis-Vargas) decomposition but its planar special case,
/// in closed form, then refined. In robot axes, H_d = R_m H R_mᵀ = R_d + t_d n_dᵀ/d* with R_d a
/// rotation about z and t_d, n_d horizontal, so H_d = λ·blkdiag(A, 1): the constraints are
/// imposed, not checked after the fact on a 6-dof solution, whose normal and rotation axis are
/// poorly conditioned when t is small. A = R(α) + τ nᵀ has A − R(α) of rank one,
/// det(A − R(α)) = 0 ⇔ p cos α + q sin α = 1 + det A with p = tr A, q = a₂₁ − a₁₂: two roots α,
/// the two physical solutions of the decomposition. Each, and linear fits with fixed normals, is
/// refined by Levenberg-Marquardt on (α, τ, φ) over the transfer error; the one whose plane
/// n*ᵀX*_i = d* fits the desired points X*_i = Z*_i (x*_i, y*_i, 1) best is kept and scaled by
/// d* = mean n*ᵀX*_i.
template <class S, int N>
PlanarMotion<S> planar_motion_from_homography(const Features<S, N>& desired,
                                              const Depths<S, N>& desired_depths,
                                              const Features<S, N>& current,
                                              const CameraMount<S>& mount,
                                              const PlanarMotionOptions<S>& options = {}) {
  const auto fail = [](Status why, S residual = S(0)) {
    return PlanarMotion<S>{Pose2<S>{}, why, residual};
  };
  if (!detail::mount_is_valid(mount)) return fail(Status::invalid_camera_mount);
  if (const Status z = check_depths<S, N>(desired_depths); z != Status::ok) return fail(z);
  Status why = Status::ok;
  const Mat3<S> H = normalized_dlt_homography<S, N>(desired, current, &why);
  if (why != Status::ok) return fail(why);

  const Mat3<S>& Rm = mount.rotation;
  const Mat3<S> Hd = Rm * H * Rm.transpose();
  const Mat2<S> A = Hd.template topLeftCorner<2, 2>() / Hd(2, 2);  // λ = H_d(2,2)
  const S p = A(0, 0) + A(1, 1), q = A(1, 0) - A(0, 1), r = S(1) + A.determinant();
  const S spread = std::acos(std::clamp(r / std::hypot(p, q), S(-1), S(1)));  // NaN: no roots

  // X*_i in robot axes: the plane fit of each candidate is checked against them.
  Eigen::Matrix<S, 3, N> X;
  for (int i = 0; i < N; ++i) {
    X.col(i) = Rm * Vec3<S>(desired[2 * i], desired[2 * i + 1], S(1)) * desired_depths(i);
  }
  // Five starts, as noisy images can leave one in a local minimum: the two roots, and the linear
  // fits with their normals and with the normal of the desired points.
  std::array<detail::PlanarModel<S>, 5> starts;
  for (int k = 0; k < 2; ++k) {
    const S alpha = std::atan2(q, p) + (k == 0 ? spread : -spread);
    const Mat2<S> B = A - detail::rotation2(alpha);  // τ nᵀ
    const Vec2<S> row = B.row(0).squaredNorm() >= B.row(1).squaredNorm()
                            ? Vec2<S>(B.row(0).transpose())
                            : Vec2<S>(B.row(1).transpose());
    Vec2<S> n = row.norm() > S(1e-9) ? Vec2<S>(row.normalized()) : Vec2<S>::UnitX();
    if ((n.transpose() * X.template topRows<2>()).mean() < S(0)) n = -n;  // d* > 0
    starts[k] = {alpha, B * n, std::atan2(n.y(), n.x())};
  }
  starts[2] = detail::linear_planar_fit<S, N>(detail::wall_normal_from_points<S, N>(X), Rm, desired,
                                              current);
  for (int k = 0; k < 2; ++k) {
    const Vec2<S> n(std::cos(starts[k].phi), std::sin(starts[k].phi));
    starts[3 + k] = detail::linear_planar_fit<S, N>(n, Rm, desired, current);
  }
  // Each refined. Of those that explain the images about as well as the best one does, the one
  // whose plane n*ᵀX*_i = d* the desired points fit best (the other root's plane is tilted
  // against them). A candidate whose transfer error is far above the best one's is another
  // minimum, however well its plane fits.
  std::array<detail::PlanarModel<S>, 5> refined;
  std::array<S, 5> residuals;
  residuals.fill(std::numeric_limits<S>::infinity());
  std::array<bool, 5> in_front{};
  S best_residual = std::numeric_limits<S>::infinity(), lowest = best_residual;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const auto& start = starts[k];
    if (!std::isfinite(start.alpha) || !start.tau.allFinite() || !std::isfinite(start.phi))
      continue;
    refined[k] = detail::refine<S, N>(start, Rm, desired, current);
    residuals[k] = std::sqrt(
        detail::transfer_cost<S, N>(refined[k], Rm, desired, current, &in_front[k]) / S(N));
    lowest = std::min(lowest, residuals[k]);
    if (in_front[k]) best_residual = std::min(best_residual, residuals[k]);
  }
  detail::PlanarModel<S> best{};
  S best_score = S(0);
  bool found = false;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const detail::PlanarModel<S>& m = refined[k];
    const Vec2<S> n(std::cos(m.phi), std::sin(m.phi));
    const Eigen::Matrix<S, 1, N> distances = n.transpose() * X.template topRows<2>();
    const S d = distances.mean();
    const S score = (distances.array() - d).matrix().norm() / d;
    if (!in_front[k] || !(d > S(0)) || !(residuals[k] <= options.max_residual) ||
        !(residuals[k] <= options.residual_ratio * best_residual + options.residual_floor))
      continue;
    if (!found || score < best_score) {
      best = m;
      best_score = score;
      found = true;
    }
  }
  if (!found) return fail(Status::no_planar_solution, lowest);
  const S residual =
      std::sqrt(detail::transfer_cost<S, N>(best, Rm, desired, current, nullptr) / S(N));

  // t_d = d* τ (horizontal); t_d = R_zᵀ(t_m − T) − t_m ⇒ T = t_m − R_z(θ)(t_d + t_m), θ = −α.
  const Vec2<S> n(std::cos(best.phi), std::sin(best.phi));
  const S d = (n.transpose() * X.template topRows<2>()).mean();
  if (!(d > S(0))) return fail(Status::no_planar_solution, residual);
  const S theta = wrap_angle(-best.alpha);
  const Vec2<S> tm = mount.translation.template head<2>();
  const Vec2<S> T = tm - detail::rotation2(theta) * (d * best.tau + tm);
  if (!T.allFinite() || !std::isfinite(theta)) return fail(Status::numerical_failure, residual);
  return {Pose2<S>{T.x(), T.y(), theta}, Status::ok, residual};
}

}  // namespace ibvs::pose
