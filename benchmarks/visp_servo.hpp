// A thin wrapper around ViSP 3.5's vpServo for the comparison benchmarks. ViSP 3.5's headers
// do not compile as C++20 (vpArray2D names its constructors with a template-id), so ViSP is
// compiled on its own as C++17 behind this ViSP-free interface of plain arrays; ibvs's side
// stays C++20. One call per step costs one non-inlined call, nothing next to ViSP's step.
#pragma once

#include <memory>

namespace ibvs::bench::visp {

enum class Model { desired, current, mean };  ///< vpServo::DESIRED / CURRENT / MEAN

/// vpServo with EYEINHAND_L_cVe_eJe, PSEUDO_INVERSE and a constant λ on `points` vpFeaturePoint.
class ServoTask {
 public:
  /// camera_rotation (row-major 3×3) and camera_position: the camera's pose in the robot frame
  /// (eMc); ViSP gets cMe = eMc⁻¹ and builds cVe itself. eJe: row-major 6×2. s*, Z*: desired
  /// normalized coordinates (x1, y1, ...) and depths.
  ServoTask(Model model, int points, const double* camera_rotation, const double* camera_position,
            const double* eJe, const double* desired_s, const double* desired_Z, double lambda);
  ~ServoTask();
  ServoTask(const ServoTask&) = delete;
  ServoTask& operator=(const ServoTask&) = delete;

  /// What a ViSP servo loop does each iteration outside the law: rebuild the current
  /// vpFeaturePoint from (x, y, Z) and set eJe again (vpServo expects a fresh eJe every step).
  void set_inputs(const double* s, const double* Z);

  /// set_inputs() then computeControlLaw(); the command's two entries go to `wheels`.
  /// Returns the command's size (2 for this task).
  unsigned step(const double* s, const double* Z, double* wheels);

  /// The cVe that ViSP built from the camera pose, row-major 6×6.
  void robot_to_camera_twist(double* cVe) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ibvs::bench::visp
