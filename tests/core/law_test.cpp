// The pseudo-inverse and the free law: Penrose conditions, least-squares normal equations, the
// factored form built step by step from independent references, and J⁺L⁺ ≠ (LJ)⁺.
#include <Eigen/LU>

#include <ibvs/law.hpp>
#include <ibvs/pseudo_inverse.hpp>

#include "wall_scene.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using support::WallScene;

template <class S, int R, int C>
void expect_penrose(const Eigen::Matrix<S, R, C>& a, const Eigen::Matrix<S, C, R>& p, double tol) {
  EXPECT_TRUE(near(a * p * a, a, tol));                // A A⁺ A = A
  EXPECT_TRUE(near(p * a * p, p, tol));                // A⁺ A A⁺ = A⁺
  EXPECT_TRUE(near((a * p).transpose(), a * p, tol));  // (A A⁺)ᵀ = A A⁺
  EXPECT_TRUE(near((p * a).transpose(), p * a, tol));  // (A⁺ A)ᵀ = A⁺ A
}

/// A⁺ = (AᵀA)⁻¹Aᵀ of a full-column-rank A: a reference that shares no code with the SVD and the
/// two-column QR of pseudo_inverse(), and is exact enough for well-conditioned matrices (the
/// tests below compute it in double).
template <class S, int R, int C>
Eigen::Matrix<S, C, R> normal_equations_inverse(const Eigen::Matrix<S, R, C>& a) {
  return (a.transpose() * a).inverse() * a.transpose();
}

template <class S> class Law : public ::testing::Test {};
TYPED_TEST_SUITE(Law, Scalars);

TYPED_TEST(Law, PseudoInverseMeetsPenroseConditions) {
  using S = TypeParam;
  const double tol = sizeof(S) == 4 ? 1e-4 : 1e-11;
  std::srand(7);
  const Eigen::Matrix<S, 8, 6> a = Eigen::Matrix<S, 8, 6>::Random();
  const auto p86 = pseudo_inverse<S, 8, 6>(a);
  EXPECT_EQ(p86.rank, 6);
  expect_penrose<S, 8, 6>(a, p86.matrix, tol);
  const Eigen::Matrix<S, 8, 2> b = Eigen::Matrix<S, 8, 2>::Random();
  const auto p82 = pseudo_inverse<S, 8, 2>(b);
  expect_penrose<S, 8, 2>(b, p82.matrix, tol);
  // Full column rank: A⁺ = (AᵀA)⁻¹Aᵀ.
  EXPECT_TRUE(near(p82.matrix, normal_equations_inverse<S, 8, 2>(b), 10 * tol));
  const Eigen::Matrix<S, 2, 6> c = Eigen::Matrix<S, 2, 6>::Random();  // wide
  expect_penrose<S, 2, 6>(c, pseudo_inverse<S, 2, 6>(c).matrix, tol);
}

TYPED_TEST(Law, PseudoInverseDropsSingularValuesUnderTheThreshold) {
  using S = TypeParam;
  Eigen::Matrix<S, 8, 2> a;
  a.col(0) = Eigen::Matrix<S, 8, 1>::LinSpaced(S(1), S(2));
  a.col(1) = S(3) * a.col(0);  // rank 1
  const auto p = pseudo_inverse<S, 8, 2>(a);
  EXPECT_EQ(p.rank, 1);
  // σ_min/σ_max of a rank-1 matrix is rounding noise: ~1e-7 in float on x86, 1.1e-6 on ARM.
  EXPECT_LT(p.conditioning, std::max(S(1e-6), S(16 * 8) * Eigen::NumTraits<S>::epsilon()));
  EXPECT_TRUE(p.matrix.allFinite());
  expect_penrose<S, 8, 2>(a, p.matrix, sizeof(S) == 4 ? 1e-4 : 1e-11);
  const auto zero = pseudo_inverse<S, 8, 2>(Eigen::Matrix<S, 8, 2>::Zero());
  EXPECT_EQ(zero.rank, 0);
  EXPECT_TRUE(zero.matrix.isZero());
}

TEST(LawProperty, PenroseOverRandomMatrices) {
  EXPECT_TRUE(rc::check("8×6 and 8×2 random matrices, double and float", [] {
    const auto a = *vector_in<48>(-3, 3);
    const Eigen::Matrix<double, 8, 6> A = Eigen::Map<const Eigen::Matrix<double, 8, 6>>(a.data());
    const auto p = pseudo_inverse<double, 8, 6>(A);
    RC_ASSERT(near(A * p.matrix * A, A, 1e-9));
    RC_ASSERT(near(p.matrix * A * p.matrix, p.matrix, 1e-9));
    RC_ASSERT(near((A * p.matrix).transpose(), A * p.matrix, 1e-9));
    RC_ASSERT(near((p.matrix * A).transpose(), p.matrix * A, 1e-9));
    const Eigen::Matrix<float, 8, 2> B = A.leftCols<2>().cast<float>();
    const auto q = pseudo_inverse<float, 8, 2>(B);
    RC_ASSERT(near(B * q.matrix * B, B, 1e-4));
    RC_ASSERT(near(q.matrix * B * q.matrix, q.matrix, 1e-4));
  }));
}

/// A generic 4-dot task seen from a pose off the goal.
template <class S> struct Task {
  WallScene<S> scene;
  Pose2<S> goal{S(0), S(0), S(0)};
  Pose2<S> start{S(-0.4), S(0.15), S(0.1)};
  Features<S, 4> s = scene.features(start);
  Features<S, 4> s_star = scene.features(goal);
  Interaction<S, 4> L = stacked_interaction<S, 4>(s_star, scene.depths(goal));
  Mat6<S> cVe = scene.mount.robot_to_camera_twist();
  RobotJacobian<S> J = scene.robot.body_jacobian();
  Features<S, 4> e = s - s_star;
};

TYPED_TEST(Law, JointSolvesTheLeastSquaresNormalEquations) {
  using S = TypeParam;
  const Task<S> t;
  const S lambda = S(0.7);
  const WheelSpeeds<S> w = wheel_speeds<S, 4>(t.L, t.cVe, t.J, t.e, lambda, Inversion::joint);
  // ω minimizes ‖A ω + λ e‖ with A = L V J: Aᵀ(A ω + λ e) = 0.
  const Eigen::Matrix<S, 8, 2> A = t.L * t.cVe * t.J;
  const Vec2<S> residual = A.transpose() * (A * w + lambda * t.e);
  EXPECT_LT(residual.norm(), (sizeof(S) == 4 ? 1e-4 : 1e-12) * (A.norm() * lambda * t.e.norm()));
  // And equals −λ(AᵀA)⁻¹Aᵀe, solved in double.
  const Eigen::Matrix<double, 2, 8> reference =
      normal_equations_inverse<double, 8, 2>(A.template cast<double>());
  EXPECT_TRUE(near(w, (-double(lambda) * reference * t.e.template cast<double>()).eval(),
                   sizeof(S) == 4 ? 1e-4 : 1e-11));
}

TYPED_TEST(Law, FactoredIsEquation37BuiltStepByStep) {
  using S = TypeParam;
  const Task<S> t;
  const S lambda = S(0.7);
  const WheelSpeeds<S> w = wheel_speeds<S, 4>(t.L, t.cVe, t.J, t.e, lambda, Inversion::factored);
  // Each factor from its own reference, in double.
  const Eigen::Matrix<double, 6, 8> L_pinv =
      normal_equations_inverse<double, 8, 6>(t.L.template cast<double>());
  const Eigen::Matrix<double, 2, 6> J_pinv =
      normal_equations_inverse<double, 6, 2>(t.J.template cast<double>());
  const Mat6<double> V_inv = t.cVe.template cast<double>().inverse();
  const Twist<double> camera_twist =
      -double(lambda) * L_pinv * t.e.template cast<double>();  // L⁺ e
  const Twist<double> robot_twist = V_inv * camera_twist;      // [V_d^c]⁻¹: in the robot frame
  const WheelSpeeds<double> expected = J_pinv * robot_twist;   // Ĵ⁺: wheels
  EXPECT_TRUE(near(w, expected, sizeof(S) == 4 ? 1e-4 : 1e-10));
}

TYPED_TEST(Law, FactoredAndJointDifferWithEightFeaturesAndTwoWheels) {
  // The paper's J⁺L⁺ (eq 29) is not (LJ)⁺: with a lateral offset the two laws disagree, and only
  // the joint one reduces the error as fast as possible along the directions the robot can move.
  using S = TypeParam;
  const Task<S> t;
  const WheelSpeeds<S> joint = wheel_speeds<S, 4>(t.L, t.cVe, t.J, t.e, S(1), Inversion::joint);
  const WheelSpeeds<S> factored =
      wheel_speeds<S, 4>(t.L, t.cVe, t.J, t.e, S(1), Inversion::factored);
  // About 4 % apart at this first step; over a run the difference decides where the robot ends
  // (docs/results.md).
  EXPECT_GT((joint - factored).norm(), S(0.02) * joint.norm());
  const Eigen::Matrix<S, 8, 2> A = t.L * t.cVe * t.J;
  EXPECT_LT((A * joint + t.e).norm(), (A * factored + t.e).norm());
}

TYPED_TEST(Law, TaskInverseReportsRank) {
  using S = TypeParam;
  const Task<S> t;
  EXPECT_TRUE((task_inverse<S, 4>(t.L, t.cVe, t.J, Inversion::joint).full_rank));
  EXPECT_TRUE((task_inverse<S, 4>(t.L, t.cVe, t.J, Inversion::factored).full_rank));
  // A robot with no wheels (r = 0) cannot move: rank 0 for both.
  const RobotJacobian<S> none = RobotJacobian<S>::Zero();
  EXPECT_FALSE((task_inverse<S, 4>(t.L, t.cVe, none, Inversion::joint).full_rank));
  EXPECT_FALSE((task_inverse<S, 4>(t.L, t.cVe, none, Inversion::factored).full_rank));
  // Four points at the same place: L has rank 2.
  Features<S, 4> same;
  same << S(0.1), S(0.1), S(0.1), S(0.1), S(0.1), S(0.1), S(0.1), S(0.1);
  const Interaction<S, 4> L_same = stacked_interaction<S, 4>(same, Depths<S, 4>::Ones());
  EXPECT_FALSE((task_inverse<S, 4>(L_same, t.cVe, t.J, Inversion::factored).full_rank));
}

TYPED_TEST(Law, DrivesTowardsTheTarget) {
  // Physical sense of the signs: a target farther than desired means forward; a target to the
  // left means turning left (ω_r > ω_l).
  using S = TypeParam;
  const WallScene<S> scene;
  const Pose2<S> goal{};
  const Interaction<S, 4> L = stacked_interaction<S, 4>(scene.features(goal), scene.depths(goal));
  const Mat6<S> cVe = scene.mount.robot_to_camera_twist();
  const RobotJacobian<S> J = scene.robot.body_jacobian();
  for (Inversion inv : {Inversion::joint, Inversion::factored}) {
    const Features<S, 4> behind = scene.features({S(-0.5), S(0), S(0)}) - scene.features(goal);
    const WheelSpeeds<S> w = wheel_speeds<S, 4>(L, cVe, J, behind, S(0.5), inv);
    EXPECT_GT(w(0), S(0)) << to_string(inv);
    EXPECT_NEAR(w(0), w(1), S(1e-4) * std::abs(w(0))) << to_string(inv);
    const Features<S, 4> turned_right =
        scene.features({S(0), S(0), S(-0.1)}) - scene.features(goal);
    const WheelSpeeds<S> t = wheel_speeds<S, 4>(L, cVe, J, turned_right, S(0.5), inv);
    EXPECT_GT(t(0), t(1)) << to_string(inv);
  }
}

}  // namespace
}  // namespace ibvs::test
