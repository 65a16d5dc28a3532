// What the parking benchmarks and the board estimate's park-step stage run on: the paper's
// target (four dots, 0.2 m square on the wall x = 1.1 m) seen exactly from 64 poses of a drive
// from the paper's start (−1, 0.25, −0.2) to the goal, and the taught image at the goal.
#pragma once

#include <array>
#include <cstddef>

#include "ibvs/park/parking.hpp"
#include "ibvs/sim/camera_sensor.hpp"
#include "ibvs/sim/target.hpp"

namespace ibvs::bench {

template <class S> struct ParkViews {
  park::ParkingConfig<S, 4> config;  ///< the defaults, with the paper's target as the layout
  std::array<Pose2<S>, 64> poses;
  std::array<Features<S, 4>, 64> pixels;
  Features<S, 4> desired;  ///< the image at the goal (0, 0, 0)

  ParkViews() {
    config.layout.points = sim::Target<S, 4>::four_dot_square(S(1.1), S(0.2), S(0.2)).points;
    const sim::CameraSensor<S, 4> sensor({config.camera, {}, S(0)}, 1);
    const sim::Target<S, 4> target{config.layout.points};
    desired = sensor.ideal(target, {}, config.mount).pixels;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const S a = S(k) / S(poses.size() - 1);
      poses[k] = {S(-1) + a, S(0.25) * (S(1) - a), S(-0.2) * (S(1) - a)};
      pixels[k] = sensor.ideal(target, poses[k], config.mount).pixels;
    }
  }
};

/// The views, built once per scalar.
template <class S> const ParkViews<S>& park_views() {
  static const ParkViews<S> v;
  return v;
}

/// A seed 1 cm and 0.01 rad off `p`: what the filter's prediction gives the fit each frame.
template <class S> Pose2<S> seed_near(const Pose2<S>& p) {
  return {p.x + S(0.01), p.y - S(0.01), p.theta + S(0.01)};
}

}  // namespace ibvs::bench
