// Rendering circular dots on a plane into 8-bit gray frames, with the ground truth the detector is
// measured against. Plain geometry in, so it depends on nothing but the camera model:
//   - intrinsics K (eq 45: u = u0 + px·X/Z, v = v0 + py·Y/Z; pixel (x, y) has its centre at (x,
//   y)),
//   - the camera pose in the target frame: X_target = R·X_camera + t (R's columns are the camera's
//     x right, y down, z forward axes; t is the optical centre),
//   - the discs: centres on one plane, the plane normal, radii.
// Each pixel's coverage is the fraction of n×n sub-pixel rays whose intersection with the plane
// falls inside a disc (perspective-correct, anti-aliased). Then, optionally: a multiplicative
// illumination gradient, a Gaussian blur, distractor blobs and occluding bars, Gaussian noise
// (deterministic: its own Box–Muller on std::mt19937, whose sequence the standard fixes), and
// rounding to 8 bits.
//
// Ground truth per disc (DotTruth):
//   projected_centre: the image of the disc's 3D centre, K·R_cᵀ(c − t) — the point feature of
//     eq 20-21 whose interaction matrix (eq 27) the law uses. This is what the law should get.
//   image_centroid: the centre of the ellipse that is the disc's image (the area centroid the
//     detector measures). Under perspective the two differ: the near half of a tilted disc looks
//     larger, so the centroid moves towards the near edge. The bias grows like (radius/depth)²
//     times the tilt; it is zero for a fronto-parallel disc (see docs/vision.md for figures).
//   Both are exact (the image conic of the circle, not a pixel sum).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "ibvs/camera.hpp"
#include "ibvs/nodiscard.hpp"
#include "ibvs/types.hpp"
#include "ibvs/vision/gray_image.hpp"

namespace ibvs::sim {

/// A disc on the target plane, in the target frame [m].
template <class S> struct Disc {
  Vec3<S> centre;
  S radius;
};

/// A blob drawn directly in the image (a distractor: a reflection, a screw head) [pixel].
template <class S> struct ImageBlob {
  Vec2<S> centre;
  S radius;
  S level;  ///< gray level 0-255 before illumination
};

/// A straight bar drawn over everything else in the image (an occluder: a cable, a hand, a
/// frame edge): the points within half_width of the line through `point` along `direction`.
template <class S> struct ImageBar {
  Vec2<S> point;      ///< on its centre line [pixel]
  Vec2<S> direction;  ///< of its centre line (any length but zero)
  S half_width;       ///< [pixel]
  S level;            ///< gray level 0-255 before illumination
};

/// The camera in the target frame: X_target = rotation·X_camera + translation.
template <class S> struct CameraPose {
  Mat3<S> rotation;
  Vec3<S> translation;
};

template <class S> struct DotRenderOptions {
  S background = S(200);  ///< gray level of the target plane and beyond it
  S dot = S(40);          ///< gray level of the discs
  int supersampling = 8;  ///< n: n×n rays per pixel (1-16); 4 leaves ~0.015 px of centroid error
  S gradient_u = S(0);    ///< illumination gain change per pixel along u (0.001 = 0.1 %/px)
  S gradient_v = S(0);    ///< ... along v; the gain is 1 at the image centre
  S blur_sigma = S(0);    ///< Gaussian blur σ [pixel], 0 for none
  S noise_sigma = S(0);   ///< Gaussian noise σ [gray level], 0 for none
};

/// Ground truth of one disc (see the header comment for which one the law should get).
template <class S> struct DotTruth {
  Vec2<S> projected_centre = Vec2<S>::Zero();  ///< image of the disc's 3D centre [pixel]
  Vec2<S> image_centroid = Vec2<S>::Zero();    ///< centre of the disc's image ellipse [pixel]
  S semi_major = S(0);                         ///< the ellipse's semi-axes [pixel]
  S semi_minor = S(0);
  /// Of the filled ellipse [pixel²]: (x − image_centroid)ᵀ(4·covariance)⁻¹(x − image_centroid) ≤ 1.
  Mat2<S> covariance = Mat2<S>::Zero();
  bool in_front = false;      ///< every point of the disc is in front of the camera
  bool inside_image = false;  ///< the whole ellipse lies inside the frame
};

enum class IBVS_NODISCARD_ENUM RenderStatus : std::uint8_t {
  ok,
  invalid_image,
  invalid_intrinsics,
  invalid_pose
};

constexpr const char* to_string(RenderStatus s) {
  switch (s) {
    case RenderStatus::ok: return "ok";
    case RenderStatus::invalid_image: return "invalid_image";
    case RenderStatus::invalid_intrinsics: return "invalid_intrinsics";
    case RenderStatus::invalid_pose: return "invalid_pose";
  }
  return "unknown";
}

/// Renders frames of discs. Holds one float frame buffer, allocated on the first frame (or when a
/// larger frame comes), so memory is fixed after that. Computes in double whatever S is.
template <class S> class DotRenderer {
 public:
  explicit DotRenderer(const DotRenderOptions<S>& options = {}, std::uint32_t seed = 1)
      : options_(options), rng_(seed) {}

  DotRenderOptions<S>& options() { return options_; }
  const DotRenderOptions<S>& options() const { return options_; }
  void reseed(std::uint32_t seed) { rng_.seed(seed); }

  /// Draws the frame into `image`; writes the truth of disc i into truth[i] when truth is large
  /// enough (it may be empty).
  RenderStatus render(const vision::MutableGrayImageView& image, const Intrinsics<S>& K,
                      const CameraPose<S>& pose, const Vec3<S>& plane_normal,
                      std::span<const Disc<S>> discs, std::span<DotTruth<S>> truth,
                      std::span<const ImageBlob<S>> distractors = {},
                      std::span<const ImageBar<S>> occluders = {}) {
    if (!image.valid()) return RenderStatus::invalid_image;
    const double px = double(K.px), py = double(K.py), u0 = double(K.u0), v0 = double(K.v0);
    if (!(px > 0) || !(py > 0) || !std::isfinite(px) || !std::isfinite(py) || !std::isfinite(u0) ||
        !std::isfinite(v0))
      return RenderStatus::invalid_intrinsics;
    const Eigen::Matrix3d R = pose.rotation.template cast<double>();
    const Eigen::Vector3d t = pose.translation.template cast<double>();
    Eigen::Vector3d n = plane_normal.template cast<double>();
    if (!R.allFinite() || !t.allFinite() || !n.allFinite() || n.norm() < 1e-12 ||
        (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6)
      return RenderStatus::invalid_pose;
    n.normalize();

    const int W = image.width(), H = image.height();
    const std::size_t size = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    stride_of_buffer_ = static_cast<std::size_t>(W);
    if (buffer_.size() < size) buffer_.resize(size);
    if (scratch_.size() < size) scratch_.resize(size);
    std::fill(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(size),
              double(options_.background));

    // An orthonormal basis (e1, e2) of the plane.
    const Eigen::Vector3d helper =
        std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d e1 = n.cross(helper).normalized(), e2 = n.cross(e1);
    Eigen::Matrix3d Km;
    Km << px, 0, u0, 0, py, v0, 0, 0, 1;

    const int ss = std::clamp(options_.supersampling, 1, 16);
    for (std::size_t i = 0; i < discs.size(); ++i) {
      const Eigen::Vector3d c = discs[i].centre.template cast<double>();
      const double r = double(discs[i].radius);
      DotTruth<S> tr;
      // Bounding box from boundary samples; a disc reaching behind the camera is drawn over the
      // whole frame (the ray test below only keeps intersections in front).
      double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
      bool in_front = r > 0 && std::isfinite(r) && c.allFinite();
      for (int k = 0; k < 128 && in_front; ++k) {
        const double phi = 2.0 * M_PI * k / 128.0;
        const Eigen::Vector3d Xc =
            R.transpose() * (c + r * (std::cos(phi) * e1 + std::sin(phi) * e2) - t);
        if (!(Xc.z() > 1e-9)) {
          in_front = false;
          break;
        }
        const double u = u0 + px * Xc.x() / Xc.z(), v = v0 + py * Xc.y() / Xc.z();
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
      }
      tr.in_front = in_front;
      vision::Rect box{0, 0, W, H};
      if (in_front) {
        const double margin = 2.0 + 0.01 * (umax - umin + vmax - vmin);
        if (umax + margin < 0 || vmax + margin < 0 || umin - margin > W || vmin - margin > H) {
          box = {0, 0, 0, 0};
        } else {
          const int x0 = int(std::floor(std::max(umin - margin, -1.0))),
                    y0 = int(std::floor(std::max(vmin - margin, -1.0)));
          const int x1 = int(std::ceil(std::min(umax + margin, double(W)))),
                    y1 = int(std::ceil(std::min(vmax + margin, double(H))));
          box = vision::Rect{x0, y0, x1 - x0 + 1, y1 - y0 + 1}.clipped_to({0, 0, W, H});
        }
        fill_truth(Km, R, t, c, e1, e2, r, W, H, tr);
      }
      if (i < truth.size()) truth[i] = tr;
      if (!(r > 0) || !c.allFinite()) continue;
      draw_disc(box, R, t, n, c, r, px, py, u0, v0, ss);
    }
    for (const ImageBlob<S>& b : distractors) draw_image_blob(b, W, H, ss);
    for (const ImageBar<S>& b : occluders) draw_image_bar(b, W, H, ss);

    finish(image);
    return RenderStatus::ok;
  }

 private:
  static void fill_truth(const Eigen::Matrix3d& Km, const Eigen::Matrix3d& R,
                         const Eigen::Vector3d& t, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, double r, int W,
                         int H, DotTruth<S>& tr) {
    // Homography from plane coordinates (a, b, 1) about the disc centre to pixels.
    Eigen::Matrix3d Hm;
    Hm.col(0) = Km * (R.transpose() * e1);
    Hm.col(1) = Km * (R.transpose() * e2);
    Hm.col(2) = Km * (R.transpose() * (c - t));
    const Eigen::Vector3d pc = Hm.col(2);
    tr.projected_centre = Vec2<S>(S(pc.x() / pc.z()), S(pc.y() / pc.z()));
    // Image conic Q = H⁻ᵀ diag(1, 1, −r²) H⁻¹; its centre solves Q₂ₓ₂ x = −q.
    const Eigen::Matrix3d Hi = Hm.inverse();
    const Eigen::Matrix3d Q = Hi.transpose() * Eigen::Vector3d(1, 1, -r * r).asDiagonal() * Hi;
    const Eigen::Matrix2d A = Q.topLeftCorner<2, 2>();
    const Eigen::Vector2d centre = A.inverse() * (-Q.topRightCorner<2, 1>());
    tr.image_centroid = centre.cast<S>();
    // Semi-axes: (x−x0)ᵀA(x−x0) = −(Q(2,2) + qᵀx0) = k.
    const double k = -(Q(2, 2) + Q.topRightCorner<2, 1>().dot(centre));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(A / k);
    tr.semi_major = S(1.0 / std::sqrt(eig.eigenvalues()(0)));
    tr.semi_minor = S(1.0 / std::sqrt(eig.eigenvalues()(1)));
    // Extent of the ellipse along u and v: half-width sqrt((A/k)⁻¹)(0,0).
    const Eigen::Matrix2d Ai = (A / k).inverse();
    tr.covariance = (0.25 * Ai).cast<S>();
    const double hu = std::sqrt(Ai(0, 0)), hv = std::sqrt(Ai(1, 1));
    tr.inside_image = centre.x() - hu >= -0.5 && centre.x() + hu <= W - 0.5 &&
                      centre.y() - hv >= -0.5 && centre.y() + hv <= H - 0.5;
  }

  void draw_disc(const vision::Rect& box, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                 const Eigen::Vector3d& n, const Eigen::Vector3d& c, double r, double px, double py,
                 double u0, double v0, int ss) {
    const double num = n.dot(c - t);  // λ = n·(c − t) / n·d
    const Eigen::Vector3d tc = t - c;
    const double r2 = r * r, inv = 1.0 / (ss * ss), level = double(options_.dot);
    // d_target = R·d_camera with d_camera = ((u−u0)/px, (v−v0)/py, 1): linear in u and v.
    const Eigen::Vector3d du = R.col(0) / px, dv = R.col(1) / py;
    const Eigen::Vector3d d0 = R.col(2) - u0 * du - v0 * dv;
    const double nu = n.dot(du), nv = n.dot(dv), n0 = n.dot(d0);
    // The ray through image point (u, v) meets the plane at tc + λ·d, relative to the disc centre.
    const double T[3] = {tc.x(), tc.y(), tc.z()}, D0[3] = {d0.x(), d0.y(), d0.z()};
    const double DU[3] = {du.x(), du.y(), du.z()}, DV[3] = {dv.x(), dv.y(), dv.z()};
    const auto hit = [&](double u, double v, double& qx, double& qy, double& qz) {
      const double nd = n0 + nu * u + nv * v;
      if (nd == 0.0) return false;
      const double lambda = num / nd;
      if (!(lambda > 0)) return false;
      qx = T[0] + lambda * (D0[0] + u * DU[0] + v * DV[0]);
      qy = T[1] + lambda * (D0[1] + u * DU[1] + v * DV[1]);
      qz = T[2] + lambda * (D0[2] + u * DU[2] + v * DV[2]);
      return true;
    };
    const double r_disc = std::sqrt(r2);
    for (int y = box.y; y < box.bottom(); ++y) {
      double* row = buffer_.data() + static_cast<std::size_t>(y) * stride_of_buffer_;
      for (int x = box.x; x < box.right(); ++x) {
        // The pixel's footprint on the plane is the convex image of a square, inside the circle
        // through its farthest corner: when that circle is wholly inside or outside the disc the
        // coverage is 1 or 0 without sampling.
        double cx, cy, cz;
        bool decided = false;
        if (hit(x, y, cx, cy, cz)) {
          double reach = 0;
          bool all = true;
          for (int k = 0; k < 4 && all; ++k) {
            double px_, py_, pz_;
            all = hit(x + ((k & 1) ? 0.5 : -0.5), y + ((k & 2) ? 0.5 : -0.5), px_, py_, pz_);
            if (all)
              reach = std::max(reach, std::sqrt((px_ - cx) * (px_ - cx) + (py_ - cy) * (py_ - cy) +
                                                (pz_ - cz) * (pz_ - cz)));
          }
          if (all) {
            const double dist = std::sqrt(cx * cx + cy * cy + cz * cz);
            if (dist + reach < r_disc) {
              row[x] = level;
              decided = true;
            } else if (dist - reach > r_disc) {
              decided = true;
            }
          }
        }
        if (decided) continue;
        int inside = 0;
        for (int sy = 0; sy < ss; ++sy) {
          const double v = y - 0.5 + (sy + 0.5) / ss;
          for (int sx = 0; sx < ss; ++sx) {
            const double u = x - 0.5 + (sx + 0.5) / ss;
            double qx, qy, qz;
            if (hit(u, v, qx, qy, qz) && qx * qx + qy * qy + qz * qz <= r2) ++inside;
          }
        }
        if (inside) {
          const double cov = inside * inv;
          row[x] = row[x] * (1.0 - cov) + level * cov;
        }
      }
    }
  }

  void draw_image_blob(const ImageBlob<S>& b, int W, int H, int ss) {
    const double cu = double(b.centre.x()), cv = double(b.centre.y()), r = double(b.radius),
                 level = double(b.level);
    if (!(r > 0) || !(r < 1e6) || !(std::abs(cu) < 1e6) || !(std::abs(cv) < 1e6))
      return;  // also keeps int casts defined
    const vision::Rect box = vision::Rect{int(std::floor(cu - r - 1)), int(std::floor(cv - r - 1)),
                                          int(2 * r + 4), int(2 * r + 4)}
                                 .clipped_to({0, 0, W, H});
    const double inv = 1.0 / (ss * ss);
    for (int y = box.y; y < box.bottom(); ++y) {
      double* row = buffer_.data() + static_cast<std::size_t>(y) * stride_of_buffer_;
      for (int x = box.x; x < box.right(); ++x) {
        int inside = 0;
        for (int sy = 0; sy < ss; ++sy)
          for (int sx = 0; sx < ss; ++sx) {
            const double du = x - 0.5 + (sx + 0.5) / ss - cu, dv = y - 0.5 + (sy + 0.5) / ss - cv;
            if (du * du + dv * dv <= r * r) ++inside;
          }
        if (inside) row[x] = row[x] * (1.0 - inside * inv) + level * inside * inv;
      }
    }
  }

  void draw_image_bar(const ImageBar<S>& b, int W, int H, int ss) {
    const double dx = double(b.direction.x()), dy = double(b.direction.y());
    const double length = std::hypot(dx, dy), half = double(b.half_width), level = double(b.level);
    if (!(length > 0) || !(half > 0) || !std::isfinite(length) || !std::isfinite(half)) return;
    const double nx = -dy / length, ny = dx / length;  // unit normal of the centre line
    const double offset = nx * double(b.point.x()) + ny * double(b.point.y());
    const double inv = 1.0 / (ss * ss);
    for (int y = 0; y < H; ++y) {
      double* row = buffer_.data() + static_cast<std::size_t>(y) * stride_of_buffer_;
      for (int x = 0; x < W; ++x) {
        const double d = nx * x + ny * y - offset;
        if (std::abs(d) > half + 1) continue;  // a pixel reaches at most √2/2 from its centre
        int inside = 0;
        for (int sy = 0; sy < ss; ++sy)
          for (int sx = 0; sx < ss; ++sx) {
            const double u = x - 0.5 + (sx + 0.5) / ss, v = y - 0.5 + (sy + 0.5) / ss;
            if (std::abs(nx * u + ny * v - offset) <= half) ++inside;
          }
        if (inside) row[x] = row[x] * (1.0 - inside * inv) + level * inside * inv;
      }
    }
  }

  /// Illumination, blur, noise and quantisation into the 8-bit frame.
  void finish(const vision::MutableGrayImageView& image) {
    const int W = image.width(), H = image.height();
    const double gu = double(options_.gradient_u), gv = double(options_.gradient_v);
    if (gu != 0.0 || gv != 0.0)
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          buffer_[idx(x, y)] *=
              std::max(0.0, 1.0 + gu * (x - 0.5 * (W - 1)) + gv * (y - 0.5 * (H - 1)));
    if (options_.blur_sigma > S(0)) blur(W, H, double(options_.blur_sigma));
    const double sigma = double(options_.noise_sigma);
    for (int y = 0; y < H; ++y) {
      std::uint8_t* out = image.row(y);
      for (int x = 0; x < W; ++x) {
        double v = buffer_[idx(x, y)];
        if (sigma > 0) v += sigma * gaussian();
        out[x] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    }
  }

  void blur(int W, int H, double sigma) {
    const int radius = std::min(32, int(std::ceil(3 * sigma)));
    double kernel[65];
    double sum = 0;
    for (int k = -radius; k <= radius; ++k)
      sum += kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
    for (int k = 0; k <= 2 * radius; ++k) kernel[k] /= sum;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        double acc = 0;
        for (int k = -radius; k <= radius; ++k)
          acc += kernel[k + radius] * buffer_[idx(std::clamp(x + k, 0, W - 1), y)];
        scratch_[idx(x, y)] = acc;
      }
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        double acc = 0;
        for (int k = -radius; k <= radius; ++k)
          acc += kernel[k + radius] * scratch_[idx(x, std::clamp(y + k, 0, H - 1))];
        buffer_[idx(x, y)] = acc;
      }
  }

  /// Box–Muller on mt19937's 32-bit output: the same numbers on every standard library.
  double gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (double(rng_()) + 1.0) / 4294967296.0, u2 = double(rng_()) / 4294967296.0;
    const double m = std::sqrt(-2.0 * std::log(u1));
    spare_ = m * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return m * std::cos(2.0 * M_PI * u2);
  }

  std::size_t idx(int x, int y) const {
    return static_cast<std::size_t>(y) * stride_of_buffer_ + x;
  }

  DotRenderOptions<S> options_;
  std::mt19937 rng_;
  std::vector<double> buffer_;
  std::vector<double> scratch_;
  std::size_t stride_of_buffer_ = 0;
  double spare_ = 0;
  bool has_spare_ = false;
};

using DotRendererf = DotRenderer<float>;
using DotRendererd = DotRenderer<double>;

}  // namespace ibvs::sim
