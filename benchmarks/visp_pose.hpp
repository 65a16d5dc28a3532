// ViSP 3.5's vpPose behind a ViSP-free interface of plain arrays, for the pose benchmarks.
// Compiled as C++17 on its own, like visp_servo.hpp (ViSP 3.5's headers are not valid C++20).
#pragma once

#include <memory>

namespace ibvs::bench::visp {

/// How vpPose::computePose is asked for the pose. ViSP 3.5 has no DEMENTHON_LAGRANGE_VIRTUAL_VS
/// (added in 3.6); `best_of_both_vvs` composes it from 3.5's API: DEMENTHON and LAGRANGE, the
/// one with the smaller vpPose::computeResidual, then VIRTUAL_VS from it.
enum class PoseMethod {
  lagrange_vvs,   ///< vpPose::LAGRANGE_VIRTUAL_VS
  dementhon_vvs,  ///< vpPose::DEMENTHON_VIRTUAL_VS
  best_of_both_vvs
};

const char* to_string(PoseMethod m);

/// One vpPose and its N vpPoint, set up once with the object's points; each solve() sets the
/// points' image coordinates, adds them to the vpPose again and calls computePose, as a ViSP
/// loop does per frame.
class PoseSolver {
 public:
  /// object_points: N points (X, Y, Z) in the object frame [m], 3·N values. vvs_epsilon > 0
  /// replaces ViSP's stopping threshold of the virtual visual servoing (vpPose::setVvsEpsilon,
  /// 1e-8 by default: a change of the sum of squared normalized errors below it stops).
  PoseSolver(PoseMethod method, int points, const double* object_points, double vvs_epsilon = 0);
  ~PoseSolver();
  PoseSolver(const PoseSolver&) = delete;
  PoseSolver& operator=(const PoseSolver&) = delete;

  /// normalized: the N image points (x, y) = ((u − u0)/px, (v − v0)/py), 2·N values.
  /// cMo: the object frame in the camera frame, p_c = R·p_o + t, row-major 4×4. False if
  /// computePose returned false or threw (cMo is then left as it was).
  bool solve(const double* normalized, double* cMo);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ibvs::bench::visp
