// Random single-dot scenes for the accuracy tools: a disc on the plane z = 0 of the target frame,
// seen from a camera at a chosen tilt, at a depth that gives the asked image radius, with a random
// sub-pixel principal point. Shared by ibvs_vision_accuracy and the ViSP comparison.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Geometry>

#include <ibvs/sim/dot_renderer.hpp>
#include <ibvs/vision/gray_image.hpp>

namespace ibvs::tools {

struct DotScene {
  ibvs::vision::GrayImage image;
  ibvs::sim::DotTruth<double> truth;
  double contrast = 0;
};

/// radius_px: image radius of the disc for a fronto-parallel view; tilt_deg: angle between the
/// optical axis and the plane normal (drawn uniformly in [0, tilt_deg]).
inline DotScene random_dot_scene(std::mt19937& rng, double radius_px, double tilt_deg, double noise_sigma,
                                 double blur_sigma = 0) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double f = 600, R = 0.02, Z = f * R / radius_px;
  const double tilt = tilt_deg * M_PI / 180 * unit(rng), azimuth = 2 * M_PI * unit(rng), roll = 2 * M_PI * unit(rng);
  const int size = int(2 * std::ceil(radius_px * 1.6)) + 24;
  const ibvs::Intrinsics<double> K{f, f, size / 2.0 + unit(rng) - 0.5, size / 2.0 + unit(rng) - 0.5};
  const Eigen::Vector3d centre(0, 0, 0);
  const Eigen::Vector3d P = centre + Z * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth),
                                                        std::sin(tilt) * std::sin(azimuth), std::cos(tilt));
  const Eigen::Vector3d z = (centre - P).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitX().cross(z).norm() > 0.1 ? Eigen::Vector3d::UnitX()
                                                                              : Eigen::Vector3d::UnitY());
  x = Eigen::AngleAxisd(roll, z) * x.normalized();
  Eigen::Matrix3d Rm;
  Rm.col(0) = x;
  Rm.col(1) = z.cross(x);
  Rm.col(2) = z;
  // A small random look-away so the dot is not always at the principal point.
  const Eigen::Matrix3d jitter = (Eigen::AngleAxisd((unit(rng) - 0.5) * 6 / f, Rm.col(0)) *
                                  Eigen::AngleAxisd((unit(rng) - 0.5) * 6 / f, Rm.col(1)))
                                     .toRotationMatrix();
  ibvs::sim::DotRenderOptions<double> options;
  options.background = 150 + 80 * unit(rng);
  options.dot = options.background - (80 + 120 * unit(rng));
  if (options.dot < 0) options.dot = 0;
  options.noise_sigma = noise_sigma;
  options.blur_sigma = blur_sigma;
  ibvs::sim::DotRenderer<double> renderer(options, static_cast<std::uint32_t>(rng()));
  DotScene scene;
  scene.contrast = options.background - options.dot;
  scene.image.resize(size, size);
  const ibvs::sim::Disc<double> disc{centre, R};
  renderer.render(scene.image.mutable_view(), K, {jitter * Rm, P}, Eigen::Vector3d::UnitZ(), {&disc, 1},
                  {&scene.truth, 1});
  return scene;
}

}  // namespace ibvs::tools
