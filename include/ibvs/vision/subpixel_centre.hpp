// The sub-pixel centre of a detected dot, from a second, local look at the pixels of its box
// grown by a margin. The background is a plane fitted to the grown box's outer ring (which
// absorbs an illumination gradient), the dot level the mean of the blob's interior pixels (its
// contrast taken to the plane at their mean position), and each pixel's weight its estimated
// coverage w = (d − δ)/(C − 2δ) clamped to [0, 1], where d is its contrast to the background, C
// the dot's contrast, δ = k·σ a dead zone of k times the ring's noise. Without noise w is the
// anti-aliased coverage itself, so the weighted centroid is the centroid of the dot's image; the
// dead zone stops background noise from pulling the centre towards the box centre and
// saturation removes the interior's noise. Both distortions are symmetric in the contrast, so
// they shift a centrally symmetric image (an ellipse) not at all.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ibvs/types.hpp"
#include "ibvs/vision/gray_image.hpp"
#include "ibvs/vision/blob.hpp"
#include "ibvs/vision/run_labelling.hpp"

namespace ibvs::vision {

/// The background plane I ≈ a + b·X + c·Y of a box's outer ring, X and Y relative to the box's
/// corner, and the ring's noise σ (the RMS residual to the plane).
template <class S> struct RingPlane {
  Vec3<S> plane;
  S sigma;
};

/// The ring plane of box g (in the image) by least squares. The sums are integers, exact, and
/// taken in closed form where they are geometry; the 3×3 normal equations M·p = r are solved in
/// double whatever S (the sums pass float's 24-bit mantissa), and the residual comes from the
/// same sums: Σres² = ΣI² − 2·pᵀ·r + pᵀ·M·p.
template <class S> RingPlane<S> fit_ring_plane(const GrayImageView& image, const Rect& g) {
  const std::int64_t W = g.width;
  const std::int64_t H = g.height;
  // Σ over the ring of 1, X, Y, X², XY, Y², I, X·I, Y·I, I².
  std::int64_t n = 0;
  std::int64_t sx = 0;
  std::int64_t sy = 0;
  std::int64_t sxx = 0;
  std::int64_t sxy = 0;
  std::int64_t syy = 0;
  std::int64_t si = 0;
  std::int64_t sxi = 0;
  std::int64_t syi = 0;
  std::int64_t sii = 0;
  const auto add_row = [&](std::int64_t Y) {  // the whole row Y
    const std::uint8_t* p = image.row(g.y + int(Y)) + g.x;
    std::int64_t i0 = 0;
    std::int64_t i1 = 0;
    std::int64_t i2 = 0;
    for (int X = 0; X < int(W); ++X) {
      i0 += p[X];
      i1 += std::int64_t(X) * p[X];
      i2 += std::int64_t(p[X]) * p[X];
    }
    n += W;
    sx += sum_to(W - 1);
    sy += W * Y;
    sxx += sum_of_squares_to(W - 1);
    sxy += Y * sum_to(W - 1);
    syy += W * Y * Y;
    si += i0;
    sxi += i1;
    syi += Y * i0;
    sii += i2;
  };
  const auto add_column = [&](std::int64_t X) {  // rows 1 .. H − 2 of column X
    std::int64_t i0 = 0;
    std::int64_t i1 = 0;
    std::int64_t i2 = 0;
    for (int Y = 1; Y < int(H) - 1; ++Y) {
      const std::int64_t v = image.row(g.y + Y)[g.x + int(X)];
      i0 += v;
      i1 += std::int64_t(Y) * v;
      i2 += v * v;
    }
    const std::int64_t m = std::max<std::int64_t>(0, H - 2);
    n += m;
    sx += m * X;
    sy += sum_to(m);
    sxx += m * X * X;
    sxy += X * sum_to(m);
    syy += sum_of_squares_to(m);
    si += i0;
    sxi += X * i0;
    syi += i1;
    sii += i2;
  };
  add_row(0);
  if (H > 1) add_row(H - 1);
  add_column(0);
  if (W > 1) add_column(W - 1);
  Eigen::Matrix3d M;
  M << double(n), double(sx), double(sy), double(sx), double(sxx), double(sxy), double(sy),
      double(sxy), double(syy);
  const Eigen::Vector3d rhs{double(si), double(sxi), double(syi)};
  const double N = double(n);
  Eigen::Vector3d p(rhs(0) / N, 0.0, 0.0);
  if (std::abs(M.determinant()) > 1e-6 * N * N * N) p = M.inverse() * rhs;
  const double residual = double(sii) - 2 * p.dot(rhs) + p.dot(M * p);
  return {p.cast<S>(), S(std::sqrt(std::max(0.0, residual) / N))};
}

/// Sums over a blob's interior pixels (foreground, and so are their 4 neighbours): count, gray
/// levels, and coordinates relative to the grown box's corner.
struct InteriorSums {
  std::int64_t n = 0;
  std::int64_t v = 0;
  std::int64_t x = 0;
  std::int64_t y = 0;
};

/// The moments of a weight distribution up to the third order, Σw·x^i·y^j for i + j ≤ 3, and
/// its affine-invariant skewness.
struct CoverageMoments {
  double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m11 = 0, m02 = 0, m30 = 0, m21 = 0, m12 = 0, m03 = 0;

  /// Adds the column at x whose weights sum to c0 and whose y-moments are c1, c2, c3.
  void add_column(double x, double c0, double c1, double c2, double c3) {
    m00 += c0;
    m10 += x * c0;
    m01 += c1;
    m20 += x * x * c0;
    m11 += x * c1;
    m02 += c2;
    m30 += x * x * x * c0;
    m21 += x * x * c1;
    m12 += x * c2;
    m03 += c3;
  }

  /// The covariance of the weights [pixel²].
  Mat2<double> covariance() const {
    Mat2<double> c = Mat2<double>::Zero();
    if (!(m00 > 0)) return c;
    const double a = m10 / m00, b = m01 / m00;
    c << m20 / m00 - a * a, m11 / m00 - a * b, m11 / m00 - a * b, m02 / m00 - b * b;
    return c;
  }

  /// |E[|z|²·z]| with z = Σ^(-1/2)·(p − mean), Σ the covariance: unchanged by any affine map
  /// of the image, 0 for every centrally symmetric shape (an ellipse, so the image of a disc
  /// under perspective, blurred or not). A unit disc with the part beyond a chord hidden: 0.015
  /// with 5 % of its area hidden, 0.061 with 25 %, 0.085 with half. 0 without weight, or with
  /// all of it on a line.
  double skewness() const {
    if (!(m00 > 0)) return 0;
    const double a = m10 / m00, b = m01 / m00;
    const double e20 = m20 / m00, e11 = m11 / m00, e02 = m02 / m00;
    const double u20 = e20 - a * a, u11 = e11 - a * b, u02 = e02 - b * b;
    const double u30 = m30 / m00 - 3 * a * e20 + 2 * a * a * a;
    const double u21 = m21 / m00 - 2 * a * e11 - b * e20 + 2 * a * a * b;
    const double u12 = m12 / m00 - 2 * b * e11 - a * e02 + 2 * a * b * b;
    const double u03 = m03 / m00 - 3 * b * e02 + 2 * b * b * b;
    const double det = u20 * u02 - u11 * u11;
    if (!(det > 1e-9 * u20 * u02)) return 0;  // all weight on a line or a point
    // With P = Σ⁻¹ and v = E[(zᵀz)·(p − mean)] = E[((p − mean)ᵀP(p − mean))·(p − mean)],
    // |E[|z|²z]|² = vᵀPv.
    const double p = u02 / det, q = -u11 / det, r = u20 / det;
    const double vx = p * u30 + 2 * q * u21 + r * u12;
    const double vy = p * u21 + 2 * q * u12 + r * u03;
    return std::sqrt(std::max(0.0, p * vx * vx + 2 * q * vx * vy + r * vy * vy));
  }
};

/// The gray-weighted centre of a blob (see the header comment), with buffers sized at
/// construction for boxes up to a width.
template <class S> class SubpixelCentre {
 public:
  /// The largest margin honoured (the column sums are sized for it).
  static constexpr int kMaxMargin = 16;

  explicit SubpixelCentre(int max_width)
      : masks_(3 * static_cast<std::size_t>(max_width + 2)),
        columns_(kColumnSums * static_cast<std::size_t>(padded(max_width + 2 * kMaxMargin))) {}

  /// The box the centre is taken over: `box` grown by `margin` (clamped to [0, kMaxMargin]),
  /// in the image.
  static Rect grown_box(const GrayImageView& image, const Rect& box, int margin) {
    const int m = std::clamp(margin, 0, kMaxMargin);
    const Rect grown{box.x - m, box.y - m, box.width + 2 * m, box.height + 2 * m};
    return grown.clipped_to(image.bounds());
  }

  /// The centre of `blob` over its box grown by `margin`, or, when the dot's edge is blurred
  /// wider than that margin holds (3.5σ of the edge, refine()'s value), grown by 3.5σ: at most
  /// two more looks, up to kMaxMargin. mask_row as for interior_sums(), is_foreground as for
  /// refine().
  template <class MaskRow, class IsForeground>
  void refine_following_blur(const GrayImageView& image, bool dark, S noise_dead_zone, int margin,
                             MaskRow mask_row, IsForeground is_foreground, Blob<S>& blob) {
    const Blob<S> binary = blob;
    margin = std::clamp(margin, 0, kMaxMargin);
    for (int look = 0; look < 3; ++look) {
      if (look > 0) blob = binary;
      const Rect g = grown_box(image, blob.box, margin);
      const InteriorSums interior = interior_sums(image, blob.box, g, mask_row);
      const S sigma = refine(image, dark, noise_dead_zone, g, interior, is_foreground, blob);
      const int needed = int(std::ceil(S(3.5) * std::min(sigma, S(kMaxMargin))));
      if (needed <= margin || margin == kMaxMargin) return;
      margin = std::min(needed, kMaxMargin);
    }
  }

  /// The interior sums of the foreground of `box`, relative to the corner of g. The box grown
  /// by one pixel must lie in the image; mask_row(y, x0, n, out) sets out[i] to 1 where pixel
  /// (x0 + i, y) is foreground and to 0 elsewhere, for i in [0, n).
  template <class MaskRow> InteriorSums interior_sums(const GrayImageView& image, const Rect& box,
                                                      const Rect& g, MaskRow mask_row) {
    const int x0 = box.x - 1;  // the masks cover the box widened by one column on each side
    const int n = box.width + 2;
    std::uint8_t* above = masks_.data();
    std::uint8_t* here = above + n;
    std::uint8_t* below = here + n;
    mask_row(box.y - 1, x0, n, above);
    mask_row(box.y, x0, n, here);
    InteriorSums sums;
    for (int y = box.y; y < box.bottom(); ++y) {
      mask_row(y + 1, x0, n, below);
      const std::uint8_t* row = image.row(y) + x0;
      std::int32_t row_n = 0;
      std::int32_t row_v = 0;
      std::int32_t row_x = 0;
      for (int i = 1; i < n - 1; ++i) {
        const std::int32_t in = here[i] & here[i - 1] & here[i + 1] & above[i] & below[i];
        row_n += in;
        row_v += in * row[i];
        row_x += in * i;
      }
      sums.n += row_n;
      sums.v += row_v;
      sums.x += row_x + std::int64_t(row_n) * (x0 - g.x);
      sums.y += std::int64_t(row_n) * (y - g.y);
      std::uint8_t* const done = above;
      above = here;
      here = below;
      below = done;
    }
    return sums;
  }

  /// The centre of `blob` from the grown box g and its interior sums, into blob.centre (kept
  /// when the dot has no contrast), blob.contrast, blob.background, blob.noise,
  /// blob.skewness and blob.ellipse_covariance.
  /// is_foreground(x, y) is the detector's test, used when the blob is too small for an interior.
  /// Coordinates relative to the grown box keep float sums exact enough. Returns the width σ of the
  /// dot's edge [pixel] (edge_sigma; 0 without contrast).
  template <class IsForeground> S refine(const GrayImageView& image, bool dark, S noise_dead_zone,
                                         const Rect& g, const InteriorSums& interior,
                                         IsForeground is_foreground, Blob<S>& blob) {
    const RingPlane<S> ring = fit_ring_plane<S>(image, g);
    const Vec3<S>& plane = ring.plane;
    const S sign = dark ? S(-1) : S(1);
    const auto background = [&](S X, S Y) { return plane(0) + plane(1) * X + plane(2) * Y; };
    // Illumination multiplies both levels, so the dot's contrast at a pixel scales like the
    // background there: contrasts are brought to the level of the box centre.
    const S centre_level = std::max(S(1), background(S(g.width / 2), S(g.height / 2)));
    const auto contrast = [&](S v, S X, S Y) {
      const S b = std::max(S(1), background(X, Y));
      return sign * (v - b) * (centre_level / b);
    };

    // Dot level C: the contrast of the mean interior pixel at the interior's mean position.
    S C = 0;
    if (interior.n > 0) {
      const S n = S(interior.n);
      C = contrast(S(interior.v) / n, S(interior.x) / n, S(interior.y) / n);
    } else {  // too small for an interior: the most contrasted foreground pixel
      for (int y = blob.box.y; y < blob.box.bottom(); ++y)
        for (int x = blob.box.x; x < blob.box.right(); ++x)
          if (is_foreground(x, y))
            C = std::max(C, contrast(S(image.at(x, y)), S(x - g.x), S(y - g.y)));
    }
    blob.contrast = C;
    blob.background = centre_level;
    blob.noise = ring.sigma;
    if (!(C > S(0))) return S(0);  // keep the binary centre

    // w = clamp(v·gain/b − offset, 0, 1) with b = max(1, background), gain = ±centre level /
    // (C − 2δ) and offset = gain + δ/(C − 2δ), summed per column (Σw, Σw·Y, ...) as Eigen
    // array expressions, which Eigen vectorises on SSE2 and NEON alike (GCC leaves float loops
    // unvectorised on NEON, which flushes denormals).
    const S delta = std::min(noise_dead_zone * ring.sigma, S(0.25) * C);
    const S scale = S(1) / (C - S(2) * delta);
    const S gain = sign * centre_level * scale;
    const S offset = gain + delta * scale;
    // Every row is padded to whole aligned packets and computed in full, so that each pixel
    // takes the same vector arithmetic wherever the box lies (NEON's division is an
    // approximation that a scalar remainder would not share).
    using Row = Eigen::Map<Eigen::Array<S, Eigen::Dynamic, 1>, Eigen::Aligned16>;
    const Eigen::Index W = padded(g.width);
    const auto column = [&](int k) { return Row(columns_.data() + k * W, W); };
    Row col_w = column(0);
    Row col_wy = column(1);
    Row col_wyy = column(2);
    Row col_wyyy = column(3);
    Row col_ww = column(4);
    Row w = column(5);
    Row v = column(6);
    Row ramp = column(7);
    Row(columns_.data(), 5 * W).setZero();  // the five sums
    for (int X = 0; X < W; ++X) ramp(X) = S(X);
    v.setZero();  // the padding stays 0
    // Coordinates relative to the grown box's centre keep the float powers small.
    const S xc = S(0.5) * S(g.width - 1);
    const S yc = S(0.5) * S(g.height - 1);
    for (int Y = 0; Y < g.height; ++Y) {
      const std::uint8_t* p = image.row(g.y + Y) + g.x;
      for (int X = 0; X < g.width; ++X) v(X) = S(p[X]);
      const S level = plane(0) + plane(2) * S(Y);
      w = (v * (gain / (level + plane(1) * ramp).max(S(1))) - offset).max(S(0)).min(S(1));
      const S y = S(Y) - yc;
      col_w += w;
      col_ww += w.square();
      col_wy += w * y;
      col_wyy += w * (y * y);
      col_wyyy += w * (y * y * y);
    }
    CoverageMoments m;
    double sww = 0;
    for (int X = 0; X < g.width; ++X) {
      m.add_column(double(S(X) - xc), col_w(X), col_wy(X), col_wyy(X), col_wyyy(X));
      sww += double(col_ww(X));
    }
    if (!(m.m00 > 0)) return S(0);
    blob.centre = Vec2<S>(S(double(g.x) + double(xc) + m.m10 / m.m00),
                          S(double(g.y) + double(yc) + m.m01 / m.m00));
    blob.coverage = S(m.m00);
    blob.skewness = S(m.skewness());
    // Each weight is a blurred edge integrated over a pixel: the weights' covariance is the
    // ellipse's plus the edge's σ² on each axis.
    const S sigma = edge_sigma(S(m.m00 - sww), blob.semi_major, blob.semi_minor);
    blob.ellipse_covariance =
        (m.covariance() - double(sigma) * double(sigma) * Mat2<double>::Identity()).cast<S>();
    return sigma;
  }

  /// The σ of a dot's edge blurred by a Gaussian (blur, pixel area and optics together), from
  /// Σw(1 − w) over its coverage: across an edge Φ(x/σ), ∫Φ(1 − Φ)dx = σ/√π, so the sum is
  /// σ/√π times the perimeter (of the ellipse with semi-axes a, b; Ramanujan's approximation).
  /// A sharp edge, a one-pixel linear ramp, gives 0.3.
  static S edge_sigma(S sum_w_one_minus_w, S a, S b) {
    const S perimeter =
        S(3.14159265358979) * (S(3) * (a + b) - std::sqrt((S(3) * a + b) * (a + S(3) * b)));
    return perimeter > S(0) ? S(1.7724538509055159) * sum_w_one_minus_w / perimeter : S(0);
  }

 private:
  std::vector<std::uint8_t> masks_;  ///< interior_sums(): foreground masks of three rows
  /// refine(): Σw, Σw·y, Σw·y², Σw·y³ and Σw² per column of the grown box, and a row's w,
  /// gray levels and column numbers.
  static constexpr int kColumnSums = 8;
  /// n rounded up to whole 16-byte packets of S.
  static int padded(int n) {
    constexpr int lanes = int(16 / sizeof(S));
    return (n + lanes - 1) / lanes * lanes;
  }
  std::vector<S, Eigen::aligned_allocator<S>> columns_;
};

}  // namespace ibvs::vision
