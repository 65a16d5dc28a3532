// What the build target promises: NEON for float on the BeagleBone Black, and float results there
// that agree with double results computed on x86-64.
#include <type_traits>

#include <ibvs/ibvs.hpp>
#include <ibvs/loop/loop_scalar.hpp>

#include "wall_scene.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using support::WallScene;

#if defined(__arm__)
TEST(Target, EigenVectorizesFloatWithNeonOnArm) {
#if !defined(EIGEN_VECTORIZE_NEON)
  FAIL() << "EIGEN_VECTORIZE_NEON is not defined: build with -mfpu=neon -mfloat-abi=hard";
#endif
  EXPECT_EQ(Eigen::internal::packet_traits<float>::size, 4);
  EXPECT_TRUE((std::is_same_v<LoopScalar, float>));
}
#else
TEST(Target, HostRunsTheLoopInDouble) { EXPECT_TRUE((std::is_same_v<LoopScalar, double>)); }
#endif

TEST(Target, LoopScalarAgreesWithReferenceComputedOnX86InDouble) {
  // Wheel speeds of the wall scene from the start (−0.4, 0.12, 0.08), λ = 0.5, each inversion and
  // interaction model, printed with %.17g by this test's double build on x86-64 (g++ 12, -O0).
  const WallScene<LoopScalar> scene;
  const Pose2<LoopScalar> start{LoopScalar(-0.4), LoopScalar(0.12), LoopScalar(0.08)};
  struct Case {
    Inversion inversion;
    InteractionModel model;
    double right, left;
  };
  const Case cases[] = {
#include "target_reference.inc"
  };
  for (const Case& c : cases) {
    LawOptions<LoopScalar> o;
    o.inversion = c.inversion;
    o.interaction = c.model;
    IbvsLaw<LoopScalar, 4> law(scene.robot, scene.mount, scene.features({}), scene.depths({}), o);
    const Command<LoopScalar> cmd = law.step(scene.features(start), scene.depths(start));
    ASSERT_TRUE(cmd.ok());
    const double tol = std::is_same_v<LoopScalar, float> ? 2e-4 : 1e-12;
    EXPECT_NEAR(cmd.wheels(0), c.right, tol * std::max(1.0, std::abs(c.right)))
        << to_string(c.inversion) << " " << to_string(c.model);
    EXPECT_NEAR(cmd.wheels(1), c.left, tol * std::max(1.0, std::abs(c.left)))
        << to_string(c.inversion) << " " << to_string(c.model);
  }
}

}  // namespace
}  // namespace ibvs::test
