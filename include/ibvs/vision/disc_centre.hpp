// The image of a disc's centre. A detector measures the centre of the disc's image, an ellipse;
// under perspective the law wants the image of the disc's 3D centre (eq 20-21), which lies
// nearer the far edge. With the plane's normal n in the camera frame known (from the mount and
// a pose estimate), the image of the centre is the pole of the plane's vanishing line
// l = W⁻ᵀ·n with respect to the ellipse's conic. For the filled ellipse of centre c and
// covariance Σ, (x − c)ᵀ(4Σ)⁻¹(x − c) ≤ 1, the pole is
//   p = c − 4Σ·(n_x/p_x, n_y/p_y)ᵀ / (n · (x_c, y_c, 1)),
// with (x_c, y_c) the normalized coordinates of c (eq 20-21 with W of eq 45).
#pragma once

#include <cmath>

#include "ibvs/camera.hpp"
#include "ibvs/types.hpp"

namespace ibvs::vision {

/// The image [pixel] of the centre of a disc whose image ellipse has centre `centre` [pixel]
/// and covariance `covariance` [pixel²] (a filled ellipse of semi-axes a, b has a²/4, b²/4 on
/// its axes), on a plane of normal `normal` in the camera frame (any length, either sign).
/// Returns `centre` when the plane is seen edge-on through it (n · (x_c, y_c, 1) = 0) or an
/// input is not finite.
template <class S> Vec2<S> disc_centre_image(const Vec2<S>& centre, const Mat2<S>& covariance,
                                             const Intrinsics<S>& K, const Vec3<S>& normal) {
  const Vec2<S> xy = K.normalized(centre);
  const S n_dot_ray = normal.x() * xy.x() + normal.y() * xy.y() + normal.z();
  const Vec2<S> line(normal.x() / K.px, normal.y() / K.py);
  const Vec2<S> shift = S(4) * covariance * line / n_dot_ray;
  if (!(std::abs(n_dot_ray) > S(0)) || !shift.allFinite()) return centre;
  return centre - shift;
}

}  // namespace ibvs::vision
