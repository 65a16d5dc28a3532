// The simulator: its sensing and actuation models, and the closed-loop behaviour the issue asks
// for (convergence from behind, the lateral-offset stall, calibration, reproducibility, lost
// target, the CSV log). Every test runs for float and double.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "ibvs/ibvs.hpp"
#include "ibvs/sim/sim.hpp"
#include "test_support.hpp"

namespace {

using namespace ibvs;
using namespace ibvs::sim;

template <class S> class Sim : public ::testing::Test {};
TYPED_TEST_SUITE(Sim, ibvs::test::Scalars);

template <class S> SimulationConfig<S, 4> scenario(Pose2<S> start, Inversion inv, S duration) {
  auto c = paper_scenario<S>();
  c.start = start;
  c.law.inversion = inv;
  c.duration = duration;
  return c;
}

TYPED_TEST(Sim, DefaultTargetSeenFromTheGoalIsTheCentredSquare) {
  using S = TypeParam;
  const auto c = paper_scenario<S>();
  CameraSensor<S, 4> camera({c.truth.intrinsics, c.image, S(0)}, 1);
  const Frame<S, 4> f = camera.ideal(c.target, c.goal, c.truth.mount);
  // The camera is 1 m from the wall at the dots' height: a 0.2 m square is 120 px wide at f = 600,
  // centred on (320, 240), dots in the order top-left, top-right, bottom-right, bottom-left.
  Features<S, 4> expected;
  expected << 260, 180, 380, 180, 380, 300, 260, 300;
  EXPECT_TRUE(ibvs::test::near(f.pixels, expected, 1e-4));
  EXPECT_TRUE(ibvs::test::near(f.depths, Depths<S, 4>::Constant(S(1)), 1e-6));
  EXPECT_TRUE(f.all_visible());
}

TYPED_TEST(Sim, PointsBehindOrOutsideTheImageAreLost) {
  using S = TypeParam;
  const auto c = paper_scenario<S>();
  CameraSensor<S, 4> camera({c.truth.intrinsics, c.image, S(0)}, 1);
  // Past the wall, facing it: every dot is behind the camera.
  EXPECT_EQ(camera.ideal(c.target, Pose2<S>{S(1.5), S(0), S(0)}, c.truth.mount).visible, 0);
  // Turned 0.7 rad left at the goal: the dots are beyond the right edge (28° half field of view).
  const Frame<S, 4> turned = camera.ideal(c.target, Pose2<S>{S(0), S(0), S(0.7)}, c.truth.mount);
  EXPECT_EQ(turned.visible, 0);
  EXPECT_EQ(turned.lost, 0xFu);
  // Slid left so that only the left dots (1 and 4) leave the image.
  const Frame<S, 4> slid = camera.ideal(c.target, Pose2<S>{S(0), S(-0.5), S(0)}, c.truth.mount);
  EXPECT_EQ(slid.visible, 2);
  EXPECT_EQ(slid.lost, (1u << 0) | (1u << 3));
}

TYPED_TEST(Sim, MotorsFollowAFirstOrderLagAndSaturate) {
  using S = TypeParam;
  WheelMotors<S> m({S(0.1), S(5)});
  const WheelSpeeds<S> cmd(S(2), S(-3));
  // Exact response after one time constant, whatever the number of steps it is cut into.
  for (int i = 0; i < 100; ++i) m.advance(cmd, S(0.001));
  const S k = S(1) - std::exp(S(-1));
  EXPECT_NEAR(m.speed()(0), S(2) * k, 1e-5);
  EXPECT_NEAR(m.speed()(1), S(-3) * k, 1e-5);
  // The mean over an interval is the distance rolled / time: compare with a fine Riemann sum.
  WheelMotors<S> a({S(0.1), S(5)}), b({S(0.1), S(5)});
  const WheelSpeeds<S> mean = a.advance(cmd, S(0.05));
  WheelSpeeds<S> sum = WheelSpeeds<S>::Zero();
  for (int i = 0; i < 500; ++i) sum += b.advance(cmd, S(0.0001));
  EXPECT_TRUE(ibvs::test::near(mean, sum / S(500), 1e-4));
  // Each motor clamps its own command.
  WheelMotors<S> sat({S(0), S(5)});
  sat.advance(WheelSpeeds<S>(S(9), S(-1)), S(0.01));
  EXPECT_EQ(sat.speed(), WheelSpeeds<S>(S(5), S(-1)));
}

TYPED_TEST(Sim, ApparentSizeDepthIsExactHeadOn) {
  using S = TypeParam;
  const auto c = paper_scenario<S>();
  CameraSensor<S, 4> camera({c.truth.intrinsics, c.image, S(0)}, 1);
  const auto goal = camera.ideal(c.target, c.goal, c.truth.mount);
  const auto back = camera.ideal(c.target, Pose2<S>{S(-1), S(0), S(0)}, c.truth.mount);
  const auto s_star = c.assumed.intrinsics.template normalized_features<4>(goal.pixels);
  const auto s = c.assumed.intrinsics.template normalized_features<4>(back.pixels);
  const Depths<S, 4> Z = apparent_size_depths<S, 4>(s, s_star, goal.depths);
  EXPECT_TRUE(ibvs::test::near(Z, Depths<S, 4>::Constant(S(2)), 1e-5));
  EXPECT_TRUE(ibvs::test::near(Z, back.depths, 1e-5));
}

// Issue 3: from straight behind the law converges, ‖e‖ decreases monotonically, and ln‖e‖ falls
// at the rate λ while no limit acts.
TYPED_TEST(Sim, StraightBehindConvergesExponentially) {
  using S = TypeParam;
  const auto c = scenario<S>({S(-1), S(0), S(0)}, Inversion::joint, S(20));
  const auto r = run<S, 4>(c);
  ASSERT_TRUE(r.summary.configured);
  EXPECT_TRUE(r.summary.converged);
  EXPECT_FALSE(r.summary.target_lost);
  for (std::size_t k = 1; k < r.log.size(); ++k)
    ASSERT_LE(r.log[k].error_norm, r.log[k - 1].error_norm * (S(1) + S(1e-6)) + S(1e-7))
        << "step " << k;
  // Least-squares slope of ln‖e‖ over the steps where ‖e‖ is between 5 % and 0.1 % of its
  // start and the limits are off (the tail, where L(s) ≈ L(s*)).
  const S e0 = r.summary.initial_error, lambda = S(0.5);
  double st = 0, sy = 0, stt = 0, sty = 0;
  int n = 0;
  for (const auto& rec : r.log) {
    if (rec.limited || rec.error_norm > S(0.05) * e0 || rec.error_norm < S(1e-3) * e0) continue;
    const double t = double(rec.t), y = std::log(double(rec.error_norm));
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
    ++n;
  }
  ASSERT_GT(n, 30);
  const double slope = (n * sty - st * sy) / (n * stt - st * st);
  EXPECT_NEAR(slope / -double(lambda), 1.0, 0.10) << "slope " << slope;
  // It ends at the goal.
  EXPECT_LT(r.summary.final_pose_error.distance(), S(1e-3));
  EXPECT_LT(std::abs(r.summary.final_pose_error.heading), S(1e-3));
}

// Issue 3: with a lateral offset the joint law reaches a local equilibrium (converged or stalled
// per the monitor) with the target in view all along; the factored law stalls far from s*.
TYPED_TEST(Sim, LateralOffsetJointSettlesFactoredStalls) {
  using S = TypeParam;
  const Pose2<S> start{S(-1), S(0.25), S(-0.2)};
  const auto joint = run<S, 4>(scenario<S>(start, Inversion::joint, S(30)));
  EXPECT_FALSE(joint.summary.target_lost);
  for (const auto& rec : joint.log) ASSERT_EQ(rec.visible, 4);
  EXPECT_TRUE(joint.summary.final_monitor == Convergence::converged ||
              joint.summary.final_monitor == Convergence::stalled);
  EXPECT_LT(joint.summary.final_error, S(0.01) * joint.summary.initial_error);

  const auto factored = run<S, 4>(scenario<S>(start, Inversion::factored, S(30)));
  EXPECT_FALSE(factored.summary.target_lost);
  EXPECT_EQ(factored.summary.final_monitor, Convergence::stalled);
  EXPECT_GT(factored.summary.final_error, S(0.5) * joint.summary.initial_error);
  // What is left is the lateral offset, with the heading straightened.
  EXPECT_GT(std::abs(factored.summary.final_pose_error.lateral), S(0.1));
  EXPECT_LT(std::abs(factored.summary.final_pose_error.heading), S(0.01));
  // The stall is an equilibrium: the law has stopped commanding anything.
  EXPECT_LT(factored.log.back().command.cwiseAbs().maxCoeff(), S(1e-3));
}

// Issue 3: calibration errors inside the band found by the focal/principal studies
// (docs/results.md) keep convergence.
TYPED_TEST(Sim, CalibrationErrorInsideTheBandKeepsConvergence) {
  using S = TypeParam;
  struct Case {
    S focal, du;
  };
  for (const Case k :
       {Case{S(-0.4), S(0)}, Case{S(0.8), S(0)}, Case{S(0), S(40)}, Case{S(0.3), S(20)}}) {
    auto c = scenario<S>({S(-1), S(0), S(0)}, Inversion::joint, S(25));
    c.assumed.intrinsics.px *= S(1) + k.focal;
    c.assumed.intrinsics.py *= S(1) + k.focal;
    c.assumed.intrinsics.u0 += k.du;
    c.assumed.intrinsics.v0 += k.du;
    const auto r = run<S, 4>(c);
    EXPECT_TRUE(r.summary.converged) << "focal " << k.focal << " du " << k.du;
    EXPECT_LT(r.summary.final_pose_error.distance(), S(0.01))
        << "focal " << k.focal << " du " << k.du;
  }
}

template <class S> bool same_bits(const StepRecord<S, 4>& a, const StepRecord<S, 4>& b) {
  auto eq = [](const auto& x, const auto& y) {
    return std::memcmp(x.data(), y.data(), sizeof(S) * x.size()) == 0;
  };
  const S pa[3] = {a.pose.x, a.pose.y, a.pose.theta}, pb[3] = {b.pose.x, b.pose.y, b.pose.theta};
  return std::memcmp(pa, pb, sizeof pa) == 0 && eq(a.pixels, b.pixels) &&
         eq(a.command, b.command) && eq(a.wheels, b.wheels) && eq(a.e, b.e) &&
         a.outcome == b.outcome && a.monitor == b.monitor;
}

TYPED_TEST(Sim, SameSeedSameRunBitForBit) {
  using S = TypeParam;
  auto c = scenario<S>({S(-1), S(0.1), S(-0.1)}, Inversion::joint, S(5));
  c.pixel_noise = S(0.5);
  c.seed = 7;
  const auto a = run<S, 4>(c), b = run<S, 4>(c);
  ASSERT_EQ(a.log.size(), b.log.size());
  for (std::size_t k = 0; k < a.log.size(); ++k)
    ASSERT_TRUE(same_bits<S>(a.log[k], b.log[k])) << "step " << k;
  c.seed = 8;
  const auto other = run<S, 4>(c);
  EXPECT_FALSE(same_bits<S>(a.log[10], other.log[10]));
}

// Issue 3: lost points stop the robot within one step.
TYPED_TEST(Sim, LostTargetStopsTheRobotWithinOneStep) {
  using S = TypeParam;
  for (const Pose2<S> away : {Pose2<S>{S(-0.5), S(0), S(0.8)}, Pose2<S>{S(1.5), S(0), S(0)}}) {
    Simulation<S, 4> sim(scenario<S>({S(-1), S(0), S(0)}, Inversion::joint, S(10)));
    ASSERT_EQ(sim.configuration_problem(), Status::ok);
    StepRecord<S, 4> r;
    for (int k = 0; k < 30; ++k) r = sim.step();
    ASSERT_GT(r.command.norm(), S(0.5));  // moving
    sim.place(away);
    const auto lost = sim.step();
    EXPECT_EQ(lost.outcome, StepOutcome::target_lost);
    EXPECT_EQ(lost.command, WheelSpeeds<S>::Zero());
    EXPECT_FALSE(std::isfinite(lost.error_norm));
    const auto next = sim.step();  // one frame later the motors are told to stop
    EXPECT_EQ(next.applied, WheelSpeeds<S>::Zero());
    EXPECT_EQ(next.command, WheelSpeeds<S>::Zero());
    // and they spin down: after 1 s (20 time constants) the robot stands still.
    StepRecord<S, 4> last = next;
    for (int k = 0; k < 30; ++k) last = sim.step();
    EXPECT_LT(last.wheels.cwiseAbs().maxCoeff(), S(1e-6));
  }
  // Zero delay: the stop reaches the motors in the same step.
  auto c = scenario<S>({S(-1), S(0), S(0)}, Inversion::joint, S(10));
  c.delay_frames = 0;
  Simulation<S, 4> sim(c);
  for (int k = 0; k < 10; ++k) sim.step();
  sim.place({S(0), S(0), S(1)});
  EXPECT_EQ(sim.step().applied, WheelSpeeds<S>::Zero());
}

TYPED_TEST(Sim, BadConfigurationIsNamedAndNeverMoves) {
  using S = TypeParam;
  auto c = paper_scenario<S>();
  c.delay_frames = 9;
  Simulation<S, 4> bad(c);
  EXPECT_EQ(bad.configuration_problem(), Status::invalid_configuration);
  const auto r = bad.step();
  EXPECT_EQ(r.command, WheelSpeeds<S>::Zero());
  EXPECT_EQ(r.outcome, StepOutcome::law_stopped);
  // A goal that does not see the target.
  c = paper_scenario<S>();
  c.goal = {S(0), S(0), S(3)};
  EXPECT_EQ((Simulation<S, 4>(c).configuration_problem()), Status::feature_out_of_range);
  // A law option the core refuses.
  c = paper_scenario<S>();
  c.law.gain = Gain<S>::constant(S(-1));
  EXPECT_EQ((Simulation<S, 4>(c).configuration_problem()), Status::invalid_gain);
}

TYPED_TEST(Sim, StepAllocatesNothing) {
  using S = TypeParam;
  for (auto im : {InteractionModel::desired, InteractionModel::current, InteractionModel::mean}) {
    auto c = scenario<S>({S(-1), S(0.1), S(-0.1)}, Inversion::joint, S(2));
    c.law.interaction = im;
    c.pixel_noise = S(0.3);
    Simulation<S, 4> sim(c);
    ibvs::test::AllocationCounter counter;
    S sum = S(0);
    while (!sim.finished()) sum += sim.step().command(0);
    EXPECT_EQ(counter.count(), 0u) << to_string(im);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

TYPED_TEST(Sim, CsvHasTheDocumentedHeaderAndOneRowPerStep) {
  using S = TypeParam;
  const auto r = run<S, 4>(scenario<S>({S(-1), S(0), S(0)}, Inversion::joint, S(1)));
  const std::string path = ::testing::TempDir() + "ibvs_sim_log.csv";
  ASSERT_TRUE((write_csv<S, 4>(path, r.log)));
  std::ifstream f(path);
  std::string header;
  std::getline(f, header);
  const std::string documented =
      "step,t,x,y,theta,v,omega,wr,wl,wr_cmd,wl_cmd,wr_applied,wl_applied,u1,v1,u2,v2,u3,v3,u4,v4,"
      "s1,s2,s3,s4,s5,s6,s7,s8,e1,e2,e3,e4,e5,e6,e7,e8,e_norm,V,V_rate,visible,limited,outcome,law_"
      "status,monitor,border,park_mode,park_outcome,est_along,est_lateral,est_heading,focal_scale";
  EXPECT_EQ(header, documented);
  const auto fields = [](const std::string& line) {
    return std::count(line.begin(), line.end(), ',') + 1;
  };
  std::string line;
  std::size_t rows = 0;
  while (std::getline(f, line)) {
    ASSERT_EQ(fields(line), fields(header)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, r.log.size());
  EXPECT_EQ(rows, 30u);
  std::remove(path.c_str());
}

}  // namespace
