// Where a world point is in the camera frame of a robot at a planar pose, and how that moves
// with the pose: the model the pose estimator fits and the simulator's camera renders with.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "ibvs/kinematics.hpp"
#include "ibvs/twist.hpp"
#include "ibvs/types.hpp"

namespace ibvs::pose {

/// The point P of the world frame F_w (z up) in the robot frame F_d of `pose`:
/// p_d = R(θ)ᵀ(P − (x, y, 0)).
template <class S> Vec3<S> world_to_robot(const Vec3<S>& P, const Pose2<S>& pose) {
  const S c = std::cos(pose.theta), s = std::sin(pose.theta);
  const S dx = P.x() - pose.x, dy = P.y() - pose.y;
  return {c * dx + s * dy, -s * dx + c * dy, P.z()};
}

/// The camera frame's view of a world point: p_c = (R_c^d)ᵀ(p_d − t_c^d), the mount of
/// twist.hpp applied to world_to_robot.
template <class S>
Vec3<S> world_to_camera(const Vec3<S>& P, const Pose2<S>& pose, const CameraMount<S>& mount) {
  return mount.rotation.transpose() * (world_to_robot<S>(P, pose) - mount.translation);
}

/// ∂p_c/∂(x, y, θ) of world_to_camera at `pose`: columns (R_c^d)ᵀ·∂p_d/∂x, ∂p_d/∂y, ∂p_d/∂θ with
/// ∂p_d/∂x = (−c, s, 0), ∂p_d/∂y = (−s, −c, 0) and ∂p_d/∂θ = (p_d,y, −p_d,x, 0).
template <class S> Mat3<S> world_to_camera_jacobian(const Vec3<S>& P, const Pose2<S>& pose,
                                                    const CameraMount<S>& mount) {
  const S c = std::cos(pose.theta), s = std::sin(pose.theta);
  const Vec3<S> p_d = world_to_robot<S>(P, pose);
  Mat3<S> d;
  d << -c, -s, p_d.y(),  //
      s, -c, -p_d.x(),   //
      S(0), S(0), S(0);
  return mount.rotation.transpose() * d;
}

}  // namespace ibvs::pose
