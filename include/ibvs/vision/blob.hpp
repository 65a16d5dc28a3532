// A detected dot (Blob) and the ellipse of a component's second moments, which its shape filter
// and its description come from.
#pragma once

#include <algorithm>
#include <cmath>

#include "ibvs/types.hpp"
#include "ibvs/vision/gray_image.hpp"
#include "ibvs/vision/run_labelling.hpp"

namespace ibvs::vision {

/// One detected dot. Moments are of the thresholded pixels, taken as unit squares.
template <class S> struct Blob {
  Vec2<S> centre = Vec2<S>::Zero();         ///< sub-pixel, gray-level weighted [pixel]
  Vec2<S> binary_centre = Vec2<S>::Zero();  ///< centroid of the thresholded pixels [pixel]
  int area = 0;                             ///< thresholded pixels
  /// Σ of the pixels' coverage weights (subpixel_centre.hpp): the area of the dot's image to a
  /// fraction of a pixel, where `area` moves by whole pixels as the dot moves [pixel²]; 0 when
  /// the blob was not refined.
  S coverage = S(0);
  Rect box;       ///< the thresholded pixels' bounding box
  S mu20 = S(0);  ///< central second moments / area [pixel²]
  S mu11 = S(0);
  S mu02 = S(0);
  S semi_major = S(0);  ///< of the ellipse with those moments [pixel]
  S semi_minor = S(0);
  S ellipse_fit = S(0);  ///< in (0, 1], 1 for a filled ellipse
  S contrast = S(0);     ///< |dot level − background| [gray level]
  S background = S(0);   ///< the background plane at the box centre [gray level]
  S noise = S(0);        ///< RMS of the background around the dot off its plane [gray level]
  /// Of the gray-level weights (CoverageMoments::skewness): 0 for a whole dot under any view,
  /// larger when part of it is hidden or cut off, which biases its centre.
  S skewness = S(0);
  /// Of the dot's filled image ellipse, from the gray-level weights with the edge's blur taken
  /// out [pixel²]: a²/4 and b²/4 on the axes of an ellipse of semi-axes a, b (disc_centre.hpp).
  Mat2<S> ellipse_covariance = Mat2<S>::Zero();
};

/// The centroid, central second moments and moments' ellipse of a component, in double.
struct MomentEllipse {
  double mx = 0;  ///< centroid [pixel]
  double my = 0;
  double m20 = 0;  ///< central second moments / area [pixel²]
  double m11 = 0;
  double m02 = 0;
  double a = 0;  ///< semi-axes of the ellipse with those moments [pixel]
  double b = 0;
  double fit = 0;  ///< area / ellipse area or its inverse, in (0, 1]

  explicit MomentEllipse(const Component& c) {
    const double A = double(c.area);
    mx = double(c.sx) / A;
    my = double(c.sy) / A;
    // Central moments of unit squares: the discrete ones plus each square's own 1/12.
    m20 = double(c.sxx) / A - mx * mx + 1.0 / 12;
    m02 = double(c.syy) / A - my * my + 1.0 / 12;
    m11 = double(c.sxy) / A - mx * my;
    // Eigenvalues of the moment matrix; a filled ellipse of semi-axis a has μ20/A = a²/4.
    const double half_trace = 0.5 * (m20 + m02);
    const double disc = std::sqrt(std::max(0.0, 0.25 * (m20 - m02) * (m20 - m02) + m11 * m11));
    const double l1 = half_trace + disc;
    const double l2 = std::max(1e-12, half_trace - disc);
    a = 2 * std::sqrt(l1);
    b = 2 * std::sqrt(l2);
    const double ellipse_area = M_PI * a * b;
    fit = std::min(A, ellipse_area) / std::max(A, ellipse_area);
  }

  /// The blob of component c with this ellipse; its centre the binary one.
  template <class S> Blob<S> blob(const Component& c) const {
    Blob<S> blob;
    blob.area = int(c.area);
    blob.box = Rect{c.x0, c.y0, c.x1 - c.x0 + 1, c.y1 - c.y0 + 1};
    blob.binary_centre = Vec2<S>(S(mx), S(my));
    blob.centre = blob.binary_centre;
    blob.mu20 = S(m20);
    blob.mu11 = S(m11);
    blob.mu02 = S(m02);
    blob.semi_major = S(a);
    blob.semi_minor = S(b);
    blob.ellipse_fit = S(fit);
    return blob;
  }
};

using Blobf = Blob<float>;
using Blobd = Blob<double>;

}  // namespace ibvs::vision
