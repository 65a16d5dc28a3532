// Compiled as C++17 (see visp_servo.hpp): only ViSP here, no ibvs header.
#include "visp_servo.hpp"

#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>

namespace ibvs::bench::visp {

struct ServoTask::Impl {
  vpServo task;
  // vpServo keeps pointers to the features: they live as long as the task, never reallocated.
  std::vector<vpFeaturePoint> current;
  std::vector<vpFeaturePoint> desired;
  vpMatrix eJe;
  vpVelocityTwistMatrix cVe;
};

namespace {
vpServo::vpServoIteractionMatrixType to_visp(Model m) {
  switch (m) {
    case Model::desired: return vpServo::DESIRED;
    case Model::current: return vpServo::CURRENT;
    case Model::mean: return vpServo::MEAN;
  }
  return vpServo::DESIRED;
}
}  // namespace

ServoTask::ServoTask(Model model, int points, const double* camera_rotation,
                     const double* camera_position, const double* eJe, const double* desired_s,
                     const double* desired_Z, double lambda)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  vpHomogeneousMatrix eMc;
  for (unsigned i = 0; i < 3; ++i) {
    for (unsigned j = 0; j < 3; ++j) eMc[i][j] = camera_rotation[3 * i + j];
    eMc[i][3] = camera_position[i];
  }
  const vpHomogeneousMatrix cMe = eMc.inverse();
  m.cVe.buildFrom(cMe);
  m.eJe.resize(6, 2);
  for (unsigned i = 0; i < 6; ++i)
    for (unsigned j = 0; j < 2; ++j) m.eJe[i][j] = eJe[2 * i + j];

  m.task.setServo(vpServo::EYEINHAND_L_cVe_eJe);
  m.task.setInteractionMatrixType(to_visp(model), vpServo::PSEUDO_INVERSE);
  m.task.setLambda(lambda);
  m.task.set_cVe(cMe);
  m.task.set_eJe(m.eJe);
  m.current.resize(static_cast<std::size_t>(points));
  m.desired.resize(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    m.desired[i].buildFrom(desired_s[2 * i], desired_s[2 * i + 1], desired_Z[i]);
    m.current[i].buildFrom(desired_s[2 * i], desired_s[2 * i + 1], desired_Z[i]);
    m.task.addFeature(m.current[i], m.desired[i]);
  }
}

ServoTask::~ServoTask() = default;

void ServoTask::set_inputs(const double* s, const double* Z) {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < m.current.size(); ++i)
    m.current[i].buildFrom(s[2 * i], s[2 * i + 1], Z[i]);
  m.task.set_eJe(m.eJe);
}

unsigned ServoTask::step(const double* s, const double* Z, double* wheels) {
  set_inputs(s, Z);
  const vpColVector v = impl_->task.computeControlLaw();
  for (unsigned i = 0; i < v.size() && i < 2; ++i) wheels[i] = v[i];
  return v.size();
}

void ServoTask::robot_to_camera_twist(double* cVe) const {
  for (unsigned i = 0; i < 6; ++i)
    for (unsigned j = 0; j < 6; ++j) cVe[6 * i + j] = impl_->cVe[i][j];
}

}  // namespace ibvs::bench::visp
