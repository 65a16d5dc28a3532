// A small scene shared by the law tests: four dots on a wall seen by the default forward camera.
#pragma once

#include <Eigen/Geometry>

#include <ibvs/ibvs.hpp>

namespace ibvs::test {

/// Four dots at the corners of a 0.2 m square on the wall x = wall_x (world frame: x towards the
/// wall, y left, z up), centred at the camera's height, and what a robot at `pose` sees of them.
template <class S> struct WallScene {
  DiffDrive<S> robot{S(0.03), S(0.2)};
  CameraMount<S> mount = CameraMount<S>::forward_looking(Vec3<S>(S(0.1), S(0), S(0.2)));
  S wall_x = S(1.5);

  Vec3<S> dot(int i) const {
    const S h = S(0.1);
    const S ys[4] = {h, -h, -h,
                     h};  // seen from the robot: top-left, top-right, bottom-right, bottom-left
    const S zs[4] = {S(0.2) + h, S(0.2) + h, S(0.2) - h, S(0.2) - h};
    return {wall_x, ys[i], zs[i]};
  }

  /// The dots in the camera frame for a robot at `pose`.
  Vec3<S> in_camera(const Pose2<S>& pose, int i) const {
    const Mat3<S> wRd = Eigen::AngleAxis<S>(pose.theta, Vec3<S>::UnitZ()).toRotationMatrix();
    const Vec3<S> in_robot = wRd.transpose() * (dot(i) - Vec3<S>(pose.x, pose.y, S(0)));
    return mount.rotation.transpose() * (in_robot - mount.translation);
  }

  Features<S, 4> features(const Pose2<S>& pose) const {
    Features<S, 4> s;
    for (int i = 0; i < 4; ++i) {
      const Vec3<S> p = in_camera(pose, i);
      s.template segment<2>(2 * i) = Vec2<S>(p.x() / p.z(), p.y() / p.z());
    }
    return s;
  }

  Depths<S, 4> depths(const Pose2<S>& pose) const {
    Depths<S, 4> z;
    for (int i = 0; i < 4; ++i) z(i) = in_camera(pose, i).z();
    return z;
  }
};

}  // namespace ibvs::test
