// Rendered scenes for the vision tests: one disc seen from a random pose, and a four-dot target
// on a wall seen by a camera that moves along a path.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <vector>

#include <Eigen/Geometry>

#include <ibvs/sim/dot_renderer.hpp>
#include <ibvs/sim/dot_scene.hpp>
#include <ibvs/vision/gray_image.hpp>

#include "test_support.hpp"

namespace ibvs::test {

/// What a random single-dot scene is made of; drawn by rapidcheck.
struct DotSceneParams {
  double radius_px;  ///< image radius for a fronto-parallel view
  double tilt;       ///< [rad] optical axis to plane normal
  double azimuth, roll;
  double du, dv;      ///< sub-pixel principal point offset [pixel]
  double background;  ///< gray level
  double contrast;    ///< dot darker than the background by this
  std::uint32_t seed;
};

inline rc::Gen<DotSceneParams> dot_scene_params(double rmin, double rmax, double max_tilt_deg) {
  return rc::gen::apply(
      [](double r, double tilt, double az, double roll, double du, double dv, double bg, double c,
         std::uint32_t seed) { return DotSceneParams{r, tilt, az, roll, du, dv, bg, c, seed}; },
      real(rmin, rmax), real(0, max_tilt_deg * M_PI / 180), real(0, 2 * M_PI), real(0, 2 * M_PI),
      real(-0.5, 0.5), real(-0.5, 0.5), real(150, 230), real(80, 140),
      rc::gen::arbitrary<std::uint32_t>());
}

/// How rapidcheck prints a failing case: the scene's parameters, with angles in degrees.
inline void showValue(const DotSceneParams& p, std::ostream& os) {
  os << "{radius " << p.radius_px << " px, tilt " << p.tilt * 180 / M_PI << "°, azimuth "
     << p.azimuth * 180 / M_PI << "°, roll " << p.roll * 180 / M_PI << "°, offset (" << p.du << ", "
     << p.dv << ") px, background " << p.background << ", contrast " << p.contrast
     << ", noise seed " << p.seed << "}";
}

/// `n` scenes for a batch property. Not shrunk: each step of shrinking renders and detects the
/// whole batch again, which took longer than the test's timeout; a failing batch is printed as
/// drawn, and its seed reproduces it.
inline rc::Gen<std::vector<DotSceneParams>> dot_scene_batch(std::size_t n, double rmin, double rmax,
                                                            double max_tilt_deg) {
  return rc::gen::noShrink(rc::gen::container<std::vector<DotSceneParams>>(
      n, dot_scene_params(rmin, rmax, max_tilt_deg)));
}

using sim::DotScene;

/// The scene of `p` rendered by sim::render_dot_scene.
inline DotScene render_dot_scene(const DotSceneParams& p, double noise_sigma, double blur_sigma = 0,
                                 double gradient = 0) {
  sim::DotSceneParams q;
  q.radius_px = p.radius_px;
  q.tilt = p.tilt;
  q.azimuth = p.azimuth;
  q.roll = p.roll;
  q.du = p.du;
  q.dv = p.dv;
  q.background = p.background;
  q.dot = p.background - p.contrast;
  q.noise_sigma = noise_sigma;
  q.blur_sigma = blur_sigma;
  q.gradient = gradient;
  q.seed = p.seed;
  return sim::render_dot_scene(q);
}

/// Four discs (radius 2.5 cm) at the corners of a 0.3 m square on the wall x = 2 m of a world
/// frame (x forward, y left, z up), centred at height 0.3 m.
inline std::array<sim::Disc<double>, 4> wall_target() {
  const double h = 0.15, X = 2.0, Zc = 0.3, r = 0.025;
  return {{{{X, h, Zc + h}, r}, {{X, -h, Zc + h}, r}, {{X, -h, Zc - h}, r}, {{X, h, Zc - h}, r}}};
}

/// The camera on a robot at (x, y, θ) looking forward at height 0.3 m, rolled by `roll` about
/// its optical axis: rotation columns are the camera's x right, y down, z forward in the world.
inline sim::CameraPose<double> robot_camera(double x, double y, double theta, double roll = 0) {
  const Eigen::Vector3d forward(std::cos(theta), std::sin(theta), 0),
      left(-std::sin(theta), std::cos(theta), 0);
  Eigen::Matrix3d R;
  R << -left, -Eigen::Vector3d::UnitZ(), forward;
  R = R * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return {R, Eigen::Vector3d(x, y, 0.3)};
}

inline const Intrinsics<double>& vga_intrinsics() {
  static const Intrinsics<double> K{600, 600, 319.5, 239.5};
  return K;
}

}  // namespace ibvs::test
