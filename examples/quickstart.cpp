// The first program to run: configure the law for a four-dot target and turn one image into
// wheel speeds.
#include <cstdio>

#include <ibvs/ibvs.hpp>

int main() {
  using S = double;
  // The robot: 3 cm wheels, 20 cm apart. The camera: 10 cm ahead of the axle, 20 cm up, looking
  // straight ahead.
  const ibvs::DiffDrive<S> robot{0.03, 0.20};
  const auto mount = ibvs::CameraMount<S>::forward_looking({0.10, 0.0, 0.20});
  const ibvs::Intrinsics<S> camera{600.0, 600.0, 320.0, 240.0};  // px, py, u0, v0 [pixel]

  // Where the four dots should be seen, in pixels (a 0.2 m square seen from 1 m), and how far.
  ibvs::Features<S, 4> desired_pixels;
  desired_pixels << 260, 180, 380, 180, 380, 300, 260, 300;
  const S desired_depth = 1.0;  // [m]

  ibvs::LawOptions<S> options;
  options.gain = ibvs::Gain<S>::constant(0.5);
  options.limits.max_speed = 10.0;  // rad/s per wheel
  auto law = ibvs::law_from_pixels(robot, mount, camera, desired_pixels, desired_depth, options);
  if (law.configuration_problem() != ibvs::Status::ok) {
    std::fprintf(stderr, "law not usable: %s\n", ibvs::to_string(law.configuration_problem()));
    return 1;
  }

  // One image: the dots are smaller and to the left, so the target is farther and to the left.
  ibvs::Features<S, 4> seen_pixels;
  seen_pixels << 250, 195, 340, 195, 340, 285, 250, 285;
  const ibvs::Command<S> command = law.step(camera.normalized_features(seen_pixels));

  std::printf("status      %s\n", ibvs::to_string(command.status));
  std::printf("right wheel %+.3f rad/s\n", command.right());
  std::printf("left wheel  %+.3f rad/s\n", command.left());
  const ibvs::Vec2<S> u = robot.unicycle_from_wheels(command.wheels);
  std::printf("robot       v = %+.3f m/s, omega = %+.3f rad/s (positive: turn left)\n", u(0), u(1));
  return command.ok() ? 0 : 1;
}
