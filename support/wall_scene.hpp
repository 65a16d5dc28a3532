// The servo scene the law's tests and benchmarks share: the quickstart robot and camera mount, N
// dots on a wall ahead, what a robot at a pose sees of them, and the views along a servo path.
#pragma once

#include <array>
#include <cmath>

#include <ibvs/ibvs.hpp>
#include <ibvs/pose/world_to_camera.hpp>
#include <ibvs/sim/target.hpp>

namespace ibvs::support {

/// N dots on the wall x = 1.5 m (world frame: x towards the wall, y left, z up), centred at the
/// camera's height (0.2 m), and their image for a robot at a pose. N = 4: the corners of a 0.2 m
/// square, top-left, top-right, bottom-right, bottom-left as seen from the robot. Other N: an
/// irregular ring of radius 0.10-0.15 m, so that no three are collinear and none coincide.
template <class S, int N = 4> struct WallScene {
  DiffDrive<S> robot{S(0.03), S(0.2)};
  CameraMount<S> mount = CameraMount<S>::forward_looking(Vec3<S>(S(0.1), S(0), S(0.2)));
  sim::Target<S, N> target = default_target();

  static sim::Target<S, N> default_target() {
    const S wall_x = S(1.5), height = S(0.2);
    if constexpr (N == 4) {
      return sim::Target<S, N>::four_dot_square(wall_x, height, S(0.2));
    } else {
      sim::Target<S, N> t;
      for (int i = 0; i < N; ++i) {
        const double a = 2.0 * 3.14159265358979323846 * (i + 0.5) / N;
        const double r = 0.10 + 0.05 * ((i * 7) % N) / N;
        t.points.col(i) = Vec3<S>(wall_x, S(r * std::cos(a)), height + S(r * std::sin(a)));
      }
      return t;
    }
  }

  /// Dot i in the camera frame of a robot at `pose`.
  Vec3<S> in_camera(const Pose2<S>& pose, int i) const {
    return pose::world_to_camera<S>(target.point(i), pose, mount);
  }

  /// The normalized image coordinates s (eq 20) seen from `pose`.
  Features<S, N> features(const Pose2<S>& pose) const {
    Features<S, N> s;
    for (int i = 0; i < N; ++i) {
      const Vec3<S> p = in_camera(pose, i);
      s.template segment<2>(2 * i) = Vec2<S>(p.x() / p.z(), p.y() / p.z());
    }
    return s;
  }

  /// The true depths Z seen from `pose`.
  Depths<S, N> depths(const Pose2<S>& pose) const {
    Depths<S, N> z;
    for (int i = 0; i < N; ++i) z(i) = in_camera(pose, i).z();
    return z;
  }
};

/// How many views a benchmark cycles through: enough that nothing is a loop invariant.
inline constexpr int kViews = 64;

/// A servo task from the wall scene: s* and Z* at the goal (0, 0, 0), and the views from poses a
/// robot passes while it servos (distance, lateral offset and heading all shrinking, the heading
/// swinging from side to side), with their true depths.
template <class S, int N = 4> struct ServoViews {
  WallScene<S, N> scene;
  Features<S, N> desired_features = scene.features({});
  Depths<S, N> desired_depths = scene.depths({});
  std::array<Features<S, N>, kViews> views;
  std::array<Depths<S, N>, kViews> depths;

  ServoViews() {
    for (int k = 0; k < kViews; ++k) {
      const double t = 1.0 - double(k) / kViews;
      const Pose2<S> pose{S(-0.25 * t), S(0.05 * t), S(0.15 * t * std::cos(0.3 * k))};
      views[std::size_t(k)] = scene.features(pose);
      depths[std::size_t(k)] = scene.depths(pose);
    }
  }
};

}  // namespace ibvs::support
