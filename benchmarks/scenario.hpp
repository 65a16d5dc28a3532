// The servo task every benchmark here runs: the quickstart robot and camera mount, N dots on a
// wall 1 m ahead, and a sequence of views of those dots from poses the robot passes through
// while it servos (lateral offset, yaw and distance all shrinking). Shared by the core and the
// ViSP benchmarks so both time exactly the same inputs.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "ibvs/ibvs.hpp"

namespace ibvs::bench {

/// How many views a benchmark cycles through: enough that nothing is a loop invariant.
inline constexpr int kViews = 64;

template <class S, int N> struct Scenario {
  DiffDrive<S> robot{S(0.03), S(0.20)};
  CameraMount<S> mount = CameraMount<S>::forward_looking(Vec3<S>(S(0.10), S(0), S(0.20)));
  Features<S, N> desired_features;
  Depths<S, N> desired_depths;
  std::array<Features<S, N>, kViews> views;  ///< s seen along the way
  std::array<Depths<S, N>, kViews> depths;   ///< the true Z of each view

  Scenario() {
    // The dots in the desired camera frame: an irregular ring around the optical axis on the
    // plane Z = 1 m (radius 0.10-0.15 m, so no three are collinear and none coincide).
    std::array<Vec3<S>, N> dots;
    for (int i = 0; i < N; ++i) {
      const double a = 2.0 * 3.14159265358979323846 * (i + 0.5) / N;
      const double r = 0.10 + 0.05 * ((i * 7) % N) / N;
      dots[i] = Vec3<S>(S(r * std::cos(a)), S(r * std::sin(a)), S(1));
    }
    view_from(dots, 0.0, 0.0, 0.0, desired_features, desired_depths);
    for (int k = 0; k < kViews; ++k) {
      // Camera displaced by (lateral, along the axis) in its own x/z and turned by yaw about
      // its y axis: the motions a differential drive with a forward camera makes (plus the
      // lateral offset it cannot make directly).
      const double t = 1.0 - double(k) / kViews;
      view_from(dots, 0.05 * t, -0.25 * t, 0.15 * t * std::cos(0.3 * k), views[k], depths[k]);
    }
  }

 private:
  static void view_from(const std::array<Vec3<S>, N>& dots, double lateral, double forward,
                        double yaw, Features<S, N>& s, Depths<S, N>& Z) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d c(lateral, 0.0, forward);  // camera centre in the desired camera frame
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d p = R.transpose() * (dots[i].template cast<double>() - c);
      s(2 * i) = S(p.x() / p.z());
      s(2 * i + 1) = S(p.y() / p.z());
      Z(i) = S(p.z());
    }
  }
};

}  // namespace ibvs::bench
