// Compiled as C++17 (see visp_pose.hpp): only ViSP here, no ibvs header.
#include "visp_pose.hpp"

#include <vector>

#include <visp3/core/vpException.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpPoint.h>
#include <visp3/vision/vpPose.h>

namespace ibvs::bench::visp {

const char* to_string(PoseMethod m) {
  switch (m) {
    case PoseMethod::lagrange_vvs: return "lagrange_vvs";
    case PoseMethod::dementhon_vvs: return "dementhon_vvs";
    case PoseMethod::best_of_both_vvs: return "best_of_both_vvs";
  }
  return "?";
}

struct PoseSolver::Impl {
  PoseMethod method = PoseMethod::lagrange_vvs;
  std::vector<vpPoint> points;
  vpPose pose;

  /// One computePose into `cMo`; false if ViSP refused or threw.
  bool compute(vpPose::vpPoseMethodType m, vpHomogeneousMatrix& cMo) {
    try {
      return pose.computePose(m, cMo);
    } catch (const vpException&) {
      return false;
    }
  }

  bool run(vpHomogeneousMatrix& cMo) {
    switch (method) {
      case PoseMethod::lagrange_vvs: return compute(vpPose::LAGRANGE_VIRTUAL_VS, cMo);
      case PoseMethod::dementhon_vvs: return compute(vpPose::DEMENTHON_VIRTUAL_VS, cMo);
      case PoseMethod::best_of_both_vvs: {
        vpHomogeneousMatrix d, l;
        const bool has_d = compute(vpPose::DEMENTHON, d);
        const bool has_l = compute(vpPose::LAGRANGE, l);
        if (!has_d && !has_l) return false;
        if (has_d && has_l)
          cMo = pose.computeResidual(d) < pose.computeResidual(l) ? d : l;
        else
          cMo = has_d ? d : l;
        return compute(vpPose::VIRTUAL_VS, cMo);
      }
    }
    return false;
  }
};

PoseSolver::PoseSolver(PoseMethod method, int points, const double* object_points,
                       double vvs_epsilon)
    : impl_(std::make_unique<Impl>()) {
  impl_->method = method;
  if (vvs_epsilon > 0) impl_->pose.setVvsEpsilon(vvs_epsilon);
  impl_->points.resize(static_cast<std::size_t>(points));
  for (std::size_t i = 0; i < impl_->points.size(); ++i)
    impl_->points[i].setWorldCoordinates(object_points[3 * i], object_points[3 * i + 1],
                                         object_points[3 * i + 2]);
}

PoseSolver::~PoseSolver() = default;

bool PoseSolver::solve(const double* normalized, double* cMo_out) {
  Impl& m = *impl_;
  m.pose.clearPoint();
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    m.points[i].set_x(normalized[2 * i]);
    m.points[i].set_y(normalized[2 * i + 1]);
    m.pose.addPoint(m.points[i]);
  }
  vpHomogeneousMatrix cMo;
  if (!m.run(cMo)) return false;
  for (unsigned i = 0; i < 4; ++i)
    for (unsigned j = 0; j < 4; ++j) cMo_out[4 * i + j] = cMo[i][j];
  return true;
}

}  // namespace ibvs::bench::visp
