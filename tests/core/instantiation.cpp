// Every public template of the core, instantiated for float and double: a template that does not
// compile for one of them fails this file, not a user's build.
#include <ibvs/ibvs.hpp>

#include "test_support.hpp"

#define IBVS_INSTANTIATE_SCALAR(S)                                                            \
  template struct ibvs::DiffDrive<S>;                                                         \
  template struct ibvs::Pose2<S>;                                                             \
  template struct ibvs::Intrinsics<S>;                                                        \
  template struct ibvs::LensDistortion<S>;                                                    \
  template struct ibvs::CameraMount<S>;                                                       \
  template struct ibvs::Gain<S>;                                                              \
  template struct ibvs::WheelLimits<S>;                                                       \
  template struct ibvs::MonitorOptions<S>;                                                    \
  template class ibvs::LyapunovMonitor<S>;                                                    \
  template struct ibvs::LawOptions<S>;                                                        \
  template struct ibvs::Command<S>;                                                           \
  template struct ibvs::FeatureCheckOptions<S>;                                               \
  template S ibvs::sinc<S>(S);                                                                \
  template ibvs::Pose2<S> ibvs::odometry_step<S>(const ibvs::Pose2<S>&, S, S, S);             \
  template std::optional<ibvs::Vec2<S>> ibvs::project<S>(const ibvs::Vec3<S>&);               \
  template ibvs::Mat3<S> ibvs::skew<S>(const ibvs::Vec3<S>&);                                 \
  template ibvs::Mat6<S> ibvs::velocity_twist<S>(const ibvs::Mat3<S>&, const ibvs::Vec3<S>&); \
  template ibvs::Mat6<S> ibvs::inverse_velocity_twist<S>(const ibvs::Mat3<S>&,                \
                                                         const ibvs::Vec3<S>&);               \
  template ibvs::Mat6<S> ibvs::inverse_velocity_twist<S>(const ibvs::Mat6<S>&);               \
  template Eigen::Matrix<S, 2, 6> ibvs::point_interaction<S>(S, S, S);

#define IBVS_INSTANTIATE_POINTS(S, N)                                                              \
  template class ibvs::IbvsLaw<S, N>;                                                              \
  template struct ibvs::TaskInverse<S, N>;                                                         \
  template Eigen::Matrix<S, 2 * N, 6> ibvs::stacked_interaction<S, N>(                             \
      const Eigen::Matrix<S, 2 * N, 1>&, const Eigen::Matrix<S, N, 1>&);                           \
  template ibvs::PseudoInverse<S, 2 * N, 6> ibvs::pseudo_inverse<S, 2 * N, 6>(                     \
      const Eigen::Matrix<S, 2 * N, 6>&, S);                                                       \
  template ibvs::TaskInverse<S, N> ibvs::task_inverse<S, N>(                                       \
      const ibvs::Interaction<S, N>&, const ibvs::Mat6<S>&, const ibvs::RobotJacobian<S>&,         \
      ibvs::Inversion, S);                                                                         \
  template Eigen::Matrix<S, 2, 1> ibvs::wheel_speeds<S, N>(                                        \
      const Eigen::Matrix<S, 2 * N, 6>&, const Eigen::Matrix<S, 6, 6>&,                            \
      const Eigen::Matrix<S, 6, 2>&, const Eigen::Matrix<S, 2 * N, 1>&, S, ibvs::Inversion);       \
  template ibvs::Status ibvs::check_features<S, N>(const ibvs::Features<S, N>&,                    \
                                                   const ibvs::FeatureCheckOptions<S>&);           \
  template ibvs::Status ibvs::check_depths<S, N>(const ibvs::Depths<S, N>&);                       \
  template ibvs::UndistortStatus ibvs::undistorted_features<S, N>(                                 \
      const ibvs::Features<S, N>&, const ibvs::Intrinsics<S>&, const ibvs::LensDistortion<S>&,     \
      ibvs::Features<S, N>&);                                                                      \
  template struct ibvs::PointCoordinates<S, N>;                                                    \
  template bool ibvs::any_pair_closer<S, N>(const ibvs::PointCoordinates<S, N>&, S) noexcept;      \
  template bool ibvs::points_are_collinear<S, N>(const ibvs::PointCoordinates<S, N>&, S) noexcept; \
  template ibvs::Features<S, N> ibvs::Intrinsics<S>::normalized_features<N, ibvs::Features<S, N>>( \
      const Eigen::MatrixBase<ibvs::Features<S, N>>&) const;                                       \
  template ibvs::Features<S, N> ibvs::Intrinsics<S>::normalized_features<0, ibvs::Features<S, N>>( \
      const Eigen::MatrixBase<ibvs::Features<S, N>>&) const;                                       \
  template ibvs::Features<S, N> ibvs::Intrinsics<S>::pixel_features<0, ibvs::Features<S, N>>(      \
      const Eigen::MatrixBase<ibvs::Features<S, N>>&) const;                                       \
  template ibvs::IbvsLaw<S, N> ibvs::law_from_pixels<S, ibvs::Features<S, N>>(                     \
      const ibvs::DiffDrive<S>&, const ibvs::CameraMount<S>&, const ibvs::Intrinsics<S>&,          \
      const Eigen::MatrixBase<ibvs::Features<S, N>>&, S, const ibvs::LawOptions<S>&);              \
  template ibvs::IbvsLaw<S, N> ibvs::law_from_pixels<S, ibvs::Features<S, N>>(                     \
      const ibvs::DiffDrive<S>&, const ibvs::CameraMount<S>&, const ibvs::Intrinsics<S>&,          \
      const Eigen::MatrixBase<ibvs::Features<S, N>>&, const ibvs::Depths<S, N>&,                   \
      const ibvs::LawOptions<S>&);

IBVS_INSTANTIATE_SCALAR(float)
IBVS_INSTANTIATE_SCALAR(double)
IBVS_INSTANTIATE_POINTS(float, 4)
IBVS_INSTANTIATE_POINTS(double, 4)
IBVS_INSTANTIATE_POINTS(float, 8)
IBVS_INSTANTIATE_POINTS(double, 8)

namespace ibvs::test {
namespace {

TEST(Instantiation, AliasesNameTheRightScalars) {
  static_assert(std::is_same_v<DiffDrivef, DiffDrive<float>>);
  static_assert(std::is_same_v<DiffDrived, DiffDrive<double>>);
  static_assert(std::is_same_v<IbvsLawf<4>, IbvsLaw<float, 4>>);
  static_assert(std::is_same_v<IbvsLawd<4>, IbvsLaw<double, 4>>);
  EXPECT_STREQ(to_string(Status::collinear_points), "collinear_points");
  EXPECT_STREQ(to_string(Convergence::stalled), "stalled");
  EXPECT_STREQ(to_string(Inversion::factored), "factored");
  EXPECT_STREQ(to_string(InteractionModel::mean), "mean");
}

}  // namespace
}  // namespace ibvs::test
