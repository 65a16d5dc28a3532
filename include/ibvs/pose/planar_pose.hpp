// The robot's planar pose (x, y, θ) from the pixels of N dots with a known metric layout:
// Gauss–Newton with a line search on the 2N reprojection residuals, with the camera's mount
// (height, tilt) known, so that three unknowns remain instead of six.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/QR>

#include "ibvs/angle.hpp"
#include "ibvs/camera.hpp"
#include "ibvs/kinematics.hpp"
#include "ibvs/pose/pose_difference.hpp"
#include "ibvs/pose/target_layout.hpp"
#include "ibvs/pose/world_to_camera.hpp"
#include "ibvs/status.hpp"
#include "ibvs/twist.hpp"
#include "ibvs/types.hpp"

namespace ibvs::pose {

template <class S> struct PlanarPoseOptions {
  S pixel_sigma = S(0.1);  ///< assumed noise of each pixel coordinate [px], scales the covariance
  S max_rms = S(3);        ///< a reprojection RMS above this [px] is layout_mismatch
  S min_depth = S(0.01);   ///< a dot nearer than this along the optical axis [m] is behind it
  S step_tolerance = S(1e-4);  ///< a step moving the image by less [px RMS] has converged
  int max_iterations = 50;
  int seed_headings = 72;  ///< headings the closed-form seed tries over the full turn

  bool valid() const {
    return pixel_sigma > S(0) && std::isfinite(pixel_sigma) && max_rms > S(0) && min_depth > S(0) &&
           std::isfinite(min_depth) && step_tolerance >= S(0) && max_iterations >= 1 &&
           seed_headings >= 4;
  }
};

/// An estimate of the robot's pose in the layout's frame. Anything but `ok` comes with the pose
/// of the last iterate (or zeros) and must not be used.
template <class S> struct [[nodiscard]] PlanarPoseEstimate {
  Pose2<S> pose{};
  Mat3<S> covariance = Mat3<S>::Zero();         ///< of (x, y, θ): σ²(JᵀJ)⁻¹ at the solution
  S rms = std::numeric_limits<S>::quiet_NaN();  ///< reprojection error over the 2N coordinates [px]
  int iterations = 0;
  Status status = Status::no_convergence;

  bool ok() const { return status == Status::ok; }
};

template <class S, int N> class PlanarPoseEstimator {
 public:
  PlanarPoseEstimator(const TargetLayout<S, N>& layout, const CameraMount<S>& mount,
                      const Intrinsics<S>& camera, const PlanarPoseOptions<S>& options = {})
      : layout_(layout), mount_(mount), camera_(camera), options_(options) {
    problem_ = check_configuration();
    if (problem_ == Status::ok) find_normal();
  }

  /// ok, or why every estimate fails: invalid_layout, invalid_camera_mount or
  /// invalid_configuration (intrinsics or options).
  Status configuration_problem() const { return problem_; }

  /// From the pixels alone: the seed is the closed-form solution of seed().
  PlanarPoseEstimate<S> estimate(const Features<S, N>& pixels) const {
    return estimate_mean(pixels, 1);
  }

  /// From the pixels and a pose near the answer (the last estimate, or the filter's prediction).
  PlanarPoseEstimate<S> estimate(const Features<S, N>& pixels, const Pose2<S>& near) const {
    return estimate_mean(pixels, 1, near);
  }

  /// From the mean pixels of `frames` frames of one view (a robot at rest): as estimate(), with
  /// the covariance of the mean (the σ² of one frame divided by `frames`). Averaging the pixels
  /// keeps the noise Gaussian; averaging the frames' poses would not (flipped()). `frames` ≥ 1.
  PlanarPoseEstimate<S> estimate_mean(const Features<S, N>& mean_pixels, int frames) const {
    if (const Status s = check_input(mean_pixels); s != Status::ok) return failed(s);
    if (frames < 1) return failed(Status::invalid_configuration);
    const auto start = seed(mean_pixels);
    if (!start) return failed(Status::layout_mismatch);
    return refine(mean_pixels, *start, frames);
  }

  /// The same, seeded by a pose near the answer.
  PlanarPoseEstimate<S> estimate_mean(const Features<S, N>& mean_pixels, int frames,
                                      const Pose2<S>& near) const {
    if (const Status s = check_input(mean_pixels); s != Status::ok) return failed(s);
    if (frames < 1) return failed(Status::invalid_configuration);
    if (!finite(near)) return failed(Status::non_finite_input);
    return refine(mean_pixels, near, frames);
  }

  /// The other minimum of a planar target's two-fold ambiguity. The image barely tells a view
  /// from one side of the target's normal from the view from the other side, turned so that the
  /// target stays where it is in the image (far away, or under noise: research/full-pose.md), and
  /// the cost can have a minimum at each. This is Gauss–Newton from `e`'s pose reflected across
  /// the normal through the dots' centre, with the centre's bearing kept. Empty when the fit comes
  /// back to e's minimum (within 1σ of it), fails, or the target's plane has no horizontal normal.
  /// `frames` as for estimate_mean().
  std::optional<PlanarPoseEstimate<S>> flipped(const Features<S, N>& pixels,
                                               const PlanarPoseEstimate<S>& e,
                                               int frames = 1) const {
    if (!e.ok() || !normal_ || frames < 1 || check_input(pixels) != Status::ok) return {};
    const Vec2<S> t = mount_.translation.template head<2>();
    const Vec2<S> camera = Vec2<S>(e.pose.x, e.pose.y) + Eigen::Rotation2D<S>(e.pose.theta) * t;
    const Vec2<S> to_centre = centre_ - camera;
    const Vec2<S> reflected = S(2) * to_centre.dot(*normal_) * *normal_ - to_centre;
    const Vec2<S> camera_flipped = centre_ - reflected;
    const S theta = e.pose.theta + std::atan2(reflected.y(), reflected.x()) -
                    std::atan2(to_centre.y(), to_centre.x());
    const Vec2<S> origin = camera_flipped - Eigen::Rotation2D<S>(theta) * t;
    const auto f = refine(pixels, {origin.x(), origin.y(), wrap_angle<S>(theta)}, frames);
    if (!f.ok()) return {};
    if (mahalanobis_squared(f.pose, e.pose, e.covariance) < S(1)) return {};
    return f;
  }

  /// How much worse `other` explains the pixels than `e`, in units of e's pixel variance as in
  /// its covariance (the larger of σ² and e's residual variance, over `frames`): twice the
  /// log-likelihood ratio of the two under Gaussian pixel noise.
  S cost_margin(const PlanarPoseEstimate<S>& e, const PlanarPoseEstimate<S>& other,
                int frames = 1) const {
    const S cost = S(2 * N) * e.rms * e.rms;
    const S variance = std::max(options_.pixel_sigma * options_.pixel_sigma, cost / S(2 * N - 3)) /
                       S(std::max(frames, 1));
    return (S(2 * N) * other.rms * other.rms - cost) / variance;
  }

  /// The pixels the model predicts from `pose`, and the smallest depth of a dot (≤ 0: a dot is
  /// behind the camera and its pixel is meaningless).
  Features<S, N> predicted_pixels(const Pose2<S>& pose, S* min_depth = nullptr) const {
    Features<S, N> uv;
    S nearest = std::numeric_limits<S>::infinity();
    for (int i = 0; i < N; ++i) {
      const Vec3<S> p = world_to_camera<S>(layout_.points.col(i), pose, mount_);
      nearest = std::min(nearest, p.z());
      const S z = p.z() != S(0) ? p.z() : std::numeric_limits<S>::min();
      uv.template segment<2>(2 * i) = camera_.pixel(Vec2<S>(p.x() / z, p.y() / z));
    }
    if (min_depth) *min_depth = nearest;
    return uv;
  }

  /// The closed-form seed: for a fixed heading θ the camera centre (c_x, c_y) at the mount's
  /// known height is linear in the rays, (P_i − C) × d_i = 0 (three rows per dot, two
  /// independent); θ is the heading, of `seed_headings` over the full turn, with the least
  /// algebraic residual and every dot in front of the camera. Empty when no heading puts the
  /// dots in front.
  std::optional<Pose2<S>> seed(const Features<S, N>& pixels) const {
    std::array<Vec3<S>, N> ray;  // in the robot frame, unit length
    for (int i = 0; i < N; ++i) {
      const Vec2<S> xy = camera_.normalized(pixels.template segment<2>(2 * i));
      ray[i] = (mount_.rotation * Vec3<S>(xy.x(), xy.y(), S(1))).normalized();
    }
    const S cz = mount_.translation.z();
    S best = std::numeric_limits<S>::infinity();
    std::optional<Pose2<S>> out;
    for (int k = 0; k < options_.seed_headings; ++k) {
      const S theta = S(2) * std::numbers::pi_v<S> * S(k) / S(options_.seed_headings);
      const S c = std::cos(theta), s = std::sin(theta);
      Mat2<S> AtA = Mat2<S>::Zero();
      Vec2<S> Atb = Vec2<S>::Zero();
      std::array<Vec3<S>, N> d;
      for (int i = 0; i < N; ++i) {
        d[i] =
            Vec3<S>(c * ray[i].x() - s * ray[i].y(), s * ray[i].x() + c * ray[i].y(), ray[i].z());
        const Vec3<S> P = layout_.points.col(i);
        accumulate(AtA, Atb, {d[i].z(), S(0)}, d[i].z() * P.x() - (P.z() - cz) * d[i].x());
        accumulate(AtA, Atb, {S(0), d[i].z()}, d[i].z() * P.y() - (P.z() - cz) * d[i].y());
        accumulate(AtA, Atb, {d[i].y(), -d[i].x()}, d[i].y() * P.x() - d[i].x() * P.y());
      }
      const S det = AtA.determinant();
      if (!(std::abs(det) > S(0))) continue;
      const Vec2<S> C = AtA.inverse() * Atb;
      S residual = S(0);
      bool in_front = true;
      for (int i = 0; i < N; ++i) {
        const Vec3<S> PC = layout_.points.col(i) - Vec3<S>(C.x(), C.y(), cz);
        in_front = in_front && PC.dot(d[i]) > S(0);
        residual += PC.cross(d[i]).squaredNorm();
      }
      if (!in_front || !(residual < best)) continue;
      best = residual;
      // The robot's origin is the camera centre less the mount's offset turned by θ.
      const Vec3<S>& t = mount_.translation;
      out = Pose2<S>{C.x() - (c * t.x() - s * t.y()), C.y() - (s * t.x() + c * t.y()),
                     wrap_angle<S>(theta)};
    }
    return out;
  }

  /// The same estimator for another camera (its focal lengths re-estimated: focal_scale.hpp).
  PlanarPoseEstimator with_camera(const Intrinsics<S>& camera) const {
    PlanarPoseEstimator e = *this;
    e.camera_ = camera;
    if (problem_ == Status::ok && !camera.valid()) e.problem_ = Status::invalid_configuration;
    return e;
  }

  const TargetLayout<S, N>& layout() const { return layout_; }
  const CameraMount<S>& mount() const { return mount_; }
  const Intrinsics<S>& camera() const { return camera_; }
  const PlanarPoseOptions<S>& options() const { return options_; }

 private:
  using Residuals = Features<S, N>;
  using Jacobian = Eigen::Matrix<S, 2 * N, 3>;

  static void accumulate(Mat2<S>& AtA, Vec2<S>& Atb, const Vec2<S>& row, S rhs) {
    AtA.noalias() += row * row.transpose();
    Atb += row * rhs;
  }

  static PlanarPoseEstimate<S> failed(Status s) {
    PlanarPoseEstimate<S> e;
    e.status = s;
    return e;
  }

  static bool finite(const Pose2<S>& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
  }

  /// The dots' centre on the floor, and their plane's horizontal unit normal when the plane
  /// stands up (its normal within 60° of the horizontal).
  void find_normal() {
    centre_ = layout_.centre().template head<2>();
    const Vec3<S> n = layout_.principal_axes().eigenvectors().col(0);  // the least spread
    if (n.template head<2>().norm() > S(0.5)) normal_ = n.template head<2>().normalized();
  }

  Status check_configuration() const {
    if (layout_.check() != Status::ok) return Status::invalid_layout;
    if (!mount_.valid()) return Status::invalid_camera_mount;
    if (!camera_.valid() || !options_.valid()) return Status::invalid_configuration;
    return Status::ok;
  }

  Status check_input(const Features<S, N>& pixels) const {
    if (problem_ != Status::ok) return problem_;
    if (!pixels.allFinite()) return Status::non_finite_input;
    return Status::ok;
  }

  /// r = predicted − measured and ∂r/∂(x, y, θ); false if a dot is not in front of the camera.
  bool linearize(const Features<S, N>& pixels, const Pose2<S>& pose, Residuals& r,
                 Jacobian* J) const {
    for (int i = 0; i < N; ++i) {
      const Vec3<S> P = layout_.points.col(i);
      const Vec3<S> p = world_to_camera<S>(P, pose, mount_);
      if (!(p.z() >= options_.min_depth)) return false;
      const S iz = S(1) / p.z();
      const Vec2<S> xy(p.x() * iz, p.y() * iz);
      r.template segment<2>(2 * i) = camera_.pixel(xy) - pixels.template segment<2>(2 * i);
      if (J) {
        Eigen::Matrix<S, 2, 3> dproj;  // ∂(u, v)/∂p_c of eq 45 after eq 20-21
        dproj << camera_.px * iz, S(0), -camera_.px * xy.x() * iz,  //
            S(0), camera_.py * iz, -camera_.py * xy.y() * iz;
        J->template middleRows<2>(2 * i).noalias() =
            dproj * world_to_camera_jacobian<S>(P, pose, mount_);
      }
    }
    return true;
  }

  PlanarPoseEstimate<S> refine(const Features<S, N>& pixels, const Pose2<S>& start,
                               int frames = 1) const {
    PlanarPoseEstimate<S> e;
    Pose2<S> pose = start;
    Residuals r;
    Jacobian J;
    if (!linearize(pixels, pose, r, &J)) return failed(Status::non_positive_depth);
    S cost = r.squaredNorm();
    bool converged = false;
    int it = 0;
    // Gauss–Newton with step halving. Lateral offset and heading make a long narrow valley of
    // the cost (research/full-pose.md), where damping the normal equations would crawl.
    // QR of J, not the normal equations: cond(J) reaches ~4000 at 2.5 m, and cond(JᵀJ) its
    // square is beyond float. The last one gives the covariance.
    Eigen::HouseholderQR<Jacobian> qr;
    for (; it < options_.max_iterations && !converged; ++it) {
      qr.compute(J);
      const Vec3<S> delta = -qr.solve(r);
      if (!delta.allFinite()) return failed(Status::numerical_failure);
      const auto moved = [&](S alpha) {
        return Pose2<S>{pose.x + alpha * delta(0), pose.y + alpha * delta(1),
                        pose.theta + alpha * delta(2)};
      };
      // Converged: the full step moves the image by under step_tolerance pixels RMS (a small
      // fraction of σ in every direction, however weak). It is taken if it lowers the cost;
      // the covariance is this pose's, which so small a step does not change.
      const S rms = std::sqrt(cost / S(2 * N));
      if ((J * delta).norm() <
          std::max(options_.step_tolerance, S(1e-2) * rms) * std::sqrt(S(2 * N))) {
        Residuals rn;
        if (linearize(pixels, moved(S(1)), rn, nullptr) && rn.squaredNorm() <= cost) {
          pose = moved(S(1));
          cost = rn.squaredNorm();
        }
        converged = true;
        continue;
      }
      // The step length: α = 1 when it lowers the cost by half of what the linear model
      // predicts (near the answer, always); else the least cost of α = 1, 2 and the vertex of
      // the parabola through α = 0, 1, 2, else the first of α = 1/2, 1/4, ... that lowers the
      // cost. Along the weak direction the residual's curvature makes plain Gauss–Newton
      // overshoot or crawl (each step ≈ −0.45 of the last at 0.5 px noise).
      const auto cost_at = [&](S alpha) {
        Residuals rn;
        return linearize(pixels, moved(alpha), rn, nullptr) ? rn.squaredNorm()
                                                            : std::numeric_limits<S>::infinity();
      };
      const S c1 = cost_at(S(1));
      const S predicted = cost - (r + J * delta).squaredNorm();
      S best_alpha = S(1), best = c1;
      if (!(c1 <= cost - S(0.5) * predicted)) {
        const S c2 = cost_at(S(2));
        if (c2 < c1) {
          best_alpha = S(2);
          best = c2;
        }
        const S curvature = c2 - S(2) * c1 + cost;  // second difference, 2a of a·α² + b·α + c
        if (curvature > S(0) && std::isfinite(c2)) {
          const S vertex = std::clamp(S(0.5) - (c1 - cost) / curvature, S(0.05), S(4));
          if (const S cv = cost_at(vertex); cv < best) {
            best = cv;
            best_alpha = vertex;
          }
        }
        for (S alpha = S(0.5); !(best <= cost) && alpha > S(1e-3); alpha /= S(2)) {
          best = cost_at(alpha);
          best_alpha = alpha;
        }
      }
      // No step along the direction lowers the cost: a minimum at this scalar's precision.
      converged = !(best <= cost);
      if (!converged) {
        pose = moved(best_alpha);
        cost = best;
      }
      linearize(pixels, pose, r, &J);
    }
    pose.theta = wrap_angle<S>(pose.theta);
    e.pose = pose;
    e.iterations = it;
    e.rms = std::sqrt(cost / S(2 * N));
    if (!(e.rms <= options_.max_rms)) {
      e.status = Status::layout_mismatch;
      return e;
    }
    if (!converged) {
      e.status = Status::no_convergence;
      return e;
    }
    // (JᵀJ)⁻¹ = R⁻¹R⁻ᵀ from J = QR.
    const Mat3<S> R =
        qr.matrixQR().template topLeftCorner<3, 3>().template triangularView<Eigen::Upper>();
    const Vec3<S> d = R.diagonal().cwiseAbs();
    if (!(d.minCoeff() > S(100) * Eigen::NumTraits<S>::epsilon() * d.maxCoeff())) {
      e.status = Status::rank_deficient;
      return e;
    }
    const Mat3<S> Rinv = R.template triangularView<Eigen::Upper>().solve(Mat3<S>::Identity());
    // σ² is the larger of the assumed noise and the residual's own variance (2N − 3 degrees of
    // freedom): a model error (focal length, mount) that the fit cannot absorb widens the
    // covariance instead of making the filter reject every frame. For a mean of frames, both
    // are divided by their number, as fusing the frames one by one would: the model error
    // then counts as noise that averages out.
    const S residual_variance = cost / S(2 * N - 3);
    const S variance =
        std::max(options_.pixel_sigma * options_.pixel_sigma, residual_variance) / S(frames);
    e.covariance = variance * Rinv * Rinv.transpose();
    e.status = Status::ok;
    return e;
  }

  TargetLayout<S, N> layout_;
  CameraMount<S> mount_;
  Intrinsics<S> camera_;
  PlanarPoseOptions<S> options_;
  Status problem_ = Status::ok;
  Vec2<S> centre_ = Vec2<S>::Zero();
  std::optional<Vec2<S>> normal_;
};

}  // namespace ibvs::pose
