// One dot seen alone, for accuracy studies: a disc of 2 cm on the plane z = 0 of its own frame,
// a camera (f = 600 px) at the depth that gives the asked image radius, tilted away from the
// plane's normal and rolled about its axis, with a sub-pixel principal point.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

#include <Eigen/Geometry>

#include "ibvs/camera.hpp"
#include "ibvs/sim/dot_renderer.hpp"
#include "ibvs/vision/gray_image.hpp"

namespace ibvs::sim {

struct DotSceneParams {
  double radius_px = 8;  ///< image radius of the disc in a fronto-parallel view [pixel]
  double tilt = 0;       ///< angle between the optical axis and the plane's normal [rad]
  double azimuth = 0;    ///< direction of the tilt about the normal [rad]
  double roll = 0;       ///< rotation of the camera about its optical axis [rad]
  double du = 0;         ///< principal point offset from the image centre [pixel]
  double dv = 0;
  double look_x = 0;        ///< small turn of the camera about its x axis, off the dot [rad]
  double look_y = 0;        ///< the same about its y axis [rad]
  double background = 200;  ///< gray levels
  double dot = 100;
  double noise_sigma = 0;  ///< rendering options (DotRenderOptions)
  double blur_sigma = 0;
  double gradient = 0;     ///< illumination gradient along u; half of it, negated, along v
  std::uint32_t seed = 1;  ///< the renderer's noise
  /// A bar at the background's level hides the part of the dot beyond the line at this many
  /// radii (radius_px) from the dot's centre, in direction occluder_angle: 0 hides half the dot,
  /// 0.4 a quarter, 1 or more nothing.
  double occluder_edge = 2;
  double occluder_angle = 0;  ///< [rad] from the image's u axis
};

struct DotScene {
  vision::GrayImage image;
  DotTruth<double> truth;
  Intrinsics<double> camera{600, 600, 0, 0};
  Eigen::Vector3d normal_in_camera = Eigen::Vector3d::UnitZ();  ///< of the dot's plane
  RenderStatus status = RenderStatus::ok;  ///< not ok: the parameters give no picture
};

/// Renders the scene into a square image just large enough for the dot and a margin.
inline DotScene render_dot_scene(const DotSceneParams& p) {
  const double f = 600;
  const double R = 0.02;
  const double Z = f * R / p.radius_px;
  const int size = int(2 * std::ceil(p.radius_px * 1.6)) + 24;
  const Intrinsics<double> K{f, f, size / 2.0 + p.du, size / 2.0 + p.dv};
  const Eigen::Vector3d P =
      Z * Eigen::Vector3d(std::sin(p.tilt) * std::cos(p.azimuth),
                          std::sin(p.tilt) * std::sin(p.azimuth), std::cos(p.tilt));
  const Eigen::Vector3d z = (-P).normalized();  // the optical axis, towards the dot
  const bool x_is_off_axis = Eigen::Vector3d::UnitX().cross(z).norm() > 0.1;
  const Eigen::Vector3d helper =
      x_is_off_axis ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = Eigen::AngleAxisd(p.roll, z) * z.cross(helper).normalized();
  Eigen::Matrix3d Rm;
  Rm << x, z.cross(x), z;
  const Eigen::Matrix3d look =
      (Eigen::AngleAxisd(p.look_x, Rm.col(0)) * Eigen::AngleAxisd(p.look_y, Rm.col(1)))
          .toRotationMatrix();
  DotRenderOptions<double> o;
  o.background = p.background;
  o.dot = p.dot;
  o.noise_sigma = p.noise_sigma;
  o.blur_sigma = p.blur_sigma;
  o.gradient_u = p.gradient;
  o.gradient_v = -0.5 * p.gradient;
  DotRenderer<double> renderer(o, p.seed);
  DotScene scene;
  scene.image.resize(size, size);
  scene.camera = K;
  scene.normal_in_camera = (look * Rm).transpose() * Eigen::Vector3d::UnitZ();
  const Disc<double> disc{Eigen::Vector3d::Zero(), R};
  // The bar's edge is placed from the image of the dot's centre.
  const Eigen::Vector3d centre_in_camera = (look * Rm).transpose() * (-P);
  const Eigen::Vector2d centre =
      K.pixel(Eigen::Vector2d(centre_in_camera.x(), centre_in_camera.y()) / centre_in_camera.z());
  const Eigen::Vector2d along(std::cos(p.occluder_angle), std::sin(p.occluder_angle));
  const double bar_half_width = 2 * p.radius_px;
  const ImageBar<double> bar{centre + (p.occluder_edge * p.radius_px + bar_half_width) * along,
                             Eigen::Vector2d(-along.y(), along.x()), bar_half_width, p.background};
  const std::span<const ImageBar<double>> occluders(&bar, p.occluder_edge < 1 ? 1 : 0);
  scene.status =
      renderer.render(scene.image.mutable_view(), K, {look * Rm, P}, Eigen::Vector3d::UnitZ(),
                      {&disc, 1}, {&scene.truth, 1}, {}, occluders);
  return scene;
}

}  // namespace ibvs::sim
