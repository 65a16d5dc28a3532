// One servo period over the concepts, with the real law, the real protocol driver and the
// simulated motor controller on the far end: dots lost, a silent camera or a refusing law stop
// the wheels in the same period; a dead link is reported.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include <ibvs/camera.hpp>
#include <ibvs/hal/protocol_wheel_driver.hpp>
#include <ibvs/loop/servo_step.hpp>
#include <ibvs/sim/simulated_motor_controller.hpp>

#include "allocation_counter.hpp"
#include "memory_port.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using namespace std::chrono_literals;
using hal::IoStatus;
using loop::StepOutcome;

/// Gives frames or fails as scripted; frame.sequence is the step number.
struct ScriptedCamera {
  std::vector<IoStatus> script;
  std::array<std::uint8_t, 16> pixels{};
  std::uint32_t step = 0;
  IoStatus next_frame(std::chrono::nanoseconds, hal::CameraFrame& frame) {
    const IoStatus s = step < script.size() ? script[step] : IoStatus::timeout;
    frame = {vision::GrayImageView(pixels.data(), 4, 4), std::chrono::milliseconds(33) * step,
             step};
    ++step;
    return s;
  }
};

/// Stands in for the tracker: the features scripted for the frame's step, or "a dot is hidden".
template <class S> struct ScriptedDots {
  std::vector<Features<S, 4>> features;
  std::vector<bool> visible;
  bool operator()(const hal::CameraFrame& frame, Features<S, 4>& s) {
    if (frame.sequence >= visible.size() || !visible[frame.sequence]) return false;
    s = features[frame.sequence];
    return true;
  }
};

static_assert(hal::FrameSource<ScriptedCamera>);
static_assert(loop::FeatureExtractor<ScriptedDots<float>, float, 4>);
static_assert(!loop::FeatureExtractor<ScriptedDots<float>, double, 4>);
static_assert(loop::ServoLaw<IbvsLaw<double, 4>>);
static_assert(hal::WheelDriver<loop::NoWheelsf>);
static_assert(std::is_same_v<hal::ProtocolWheelDriverd<MemoryPort>,
                             hal::ProtocolWheelDriver<double, MemoryPort>>);
static_assert(std::is_same_v<sim::SimulatedMotorControllerf<MemoryPort>::Config,
                             sim::MotorControllerConfigf>);

template <class S> struct Setup {
  Intrinsics<S> camera{S(600), S(600), S(320), S(240)};
  Features<S, 4> desired_pixels, seen_pixels;
  IbvsLaw<S, 4> law;
  explicit Setup(S max_acceleration = std::numeric_limits<S>::infinity())
      : desired_pixels(pixels(260, 180, 380, 300)),
        seen_pixels(pixels(250, 195, 340, 285)),
        law(DiffDrive<S>{S(0.03), S(0.2)},
            CameraMount<S>::forward_looking(Vec3<S>(S(0.1), S(0), S(0.2))),
            camera.template normalized_features<4>(desired_pixels), Depths<S, 4>::Constant(S(1)),
            options(max_acceleration)) {}
  static Features<S, 4> pixels(S u0, S v0, S u1, S v1) {
    Features<S, 4> f;
    f << u0, v0, u1, v0, u1, v1, u0, v1;
    return f;
  }
  static LawOptions<S> options(S max_acceleration) {
    LawOptions<S> o;
    o.limits.max_speed = S(10);
    o.limits.max_acceleration = max_acceleration;
    return o;
  }
  Features<S, 4> seen() const { return camera.template normalized_features<4>(seen_pixels); }
};

template <class S> class ServoStep : public ::testing::Test {};
TYPED_TEST_SUITE(ServoStep, Scalars);

TYPED_TEST(ServoStep, StopsInTheSamePeriodWhenDotsCameraOrLawFail) {
  using S = TypeParam;
  Setup<S> setup;
  ASSERT_EQ(setup.law.configuration_problem(), Status::ok);
  MemoryLink link;
  hal::ProtocolWheelDriver<S, MemoryPort> driver(link.a);
  sim::MotorControllerConfig<S> mcu_config;
  sim::SimulatedMotorController<S, MemoryPort> mcu(link.b, mcu_config);

  Features<S, 4> nan = setup.seen();
  nan(3) = std::numeric_limits<S>::quiet_NaN();
  ScriptedCamera camera{{IoStatus::ok, IoStatus::ok, IoStatus::timeout, IoStatus::ok, IoStatus::ok,
                         IoStatus::disconnected}};
  ScriptedDots<S> dots{{setup.seen(), setup.seen(), setup.seen(), setup.seen(), nan, setup.seen()},
                       {true, false, true, true, true, true}};
  auto period = [&](int k) {
    const auto r = loop::servo_step(camera, dots, setup.law, driver, 100ms);
    EXPECT_EQ(mcu.step(k * 33ms), IoStatus::ok);
    return r;
  };

  auto r = period(0);
  ASSERT_EQ(r.outcome, StepOutcome::driving) << loop::to_string(r.outcome);
  EXPECT_TRUE(r.command.ok());
  EXPECT_GT(r.command.wheels.norm(), S(0));
  EXPECT_FALSE(mcu.stopped());
  EXPECT_LE((mcu.target() - r.command.wheels).cwiseAbs().maxCoeff(), S(0.0005) + S(1e-6))
      << "the law's command reached the wheels";

  r = period(1);  // a dot hidden
  EXPECT_EQ(r.outcome, StepOutcome::dots_lost);
  EXPECT_TRUE(mcu.stopped()) << "stopped within the frame that lost the dot";
  EXPECT_EQ(mcu.target(), WheelSpeeds<S>::Zero());

  r = period(2);  // the camera is silent
  EXPECT_EQ(r.outcome, StepOutcome::camera_stopped);
  EXPECT_EQ(r.camera, IoStatus::timeout);
  EXPECT_TRUE(mcu.stopped());

  r = period(3);  // back: drives again
  EXPECT_EQ(r.outcome, StepOutcome::driving);
  EXPECT_FALSE(mcu.stopped());

  r = period(4);  // the law refuses a NaN feature
  EXPECT_EQ(r.outcome, StepOutcome::law_stopped);
  EXPECT_EQ(r.law_status, Status::non_finite_input);
  EXPECT_TRUE(mcu.stopped());

  r = period(5);  // camera unplugged
  EXPECT_EQ(r.outcome, StepOutcome::camera_stopped);
  EXPECT_EQ(r.camera, IoStatus::disconnected);

  link.a.close();  // the link dies
  r = period(6);
  EXPECT_EQ(r.outcome, StepOutcome::link_failed);
  EXPECT_EQ(r.link, IoStatus::disconnected);
  EXPECT_EQ(mcu.sequence_gaps(), 0u);
  EXPECT_EQ(mcu.decoder_stats().frames, 6u);
}

// A stall reported by the caller restarts the law before it steps: the command is the one a
// fresh law gives, not one limited from the speed before the stall.
TYPED_TEST(ServoStep, AfterAStallTheLawStartsFromRest) {
  using S = TypeParam;
  Setup<S> driven(S(20)), fresh(S(20));  // 20 rad/s²: 0.67 rad/s per period
  loop::NoWheels<S> wheels;
  ScriptedCamera camera{{IoStatus::ok, IoStatus::ok, IoStatus::ok, IoStatus::ok}};
  ScriptedDots<S> dots{{driven.seen(), driven.seen(), driven.seen(), driven.seen()},
                       {true, true, true, true}};
  for (int k = 0; k < 3; ++k) {
    const auto r = loop::servo_step(camera, dots, driven.law, wheels, 100ms);
    ASSERT_EQ(r.outcome, StepOutcome::driving);
    EXPECT_FALSE(r.restarted);
  }
  const Command<S> before = driven.law.step(driven.seen());
  const auto r = loop::servo_step(camera, dots, driven.law, wheels, 100ms, [] { return true; });
  EXPECT_TRUE(r.restarted);
  const Command<S> first = fresh.law.step(fresh.seen());
  EXPECT_EQ(r.command.wheels, first.wheels) << "the same as a law that never ran";
  EXPECT_NE(r.command.wheels, before.wheels) << "smooth start and limits count from rest";
}

TYPED_TEST(ServoStep, ADryRunDrivesNothingAndAllocatesNothing) {
  using S = TypeParam;
  Setup<S> setup;
  ScriptedCamera camera;
  ScriptedDots<S> dots;
  for (int k = 0; k < 100; ++k) {
    camera.script.push_back(k % 10 == 9 ? IoStatus::timeout : IoStatus::ok);
    dots.features.push_back(setup.seen());
    dots.visible.push_back(k % 7 != 6);
  }
  loop::NoWheels<S> wheels;
  std::size_t allocations = 0;
  int driving = 0;
  {
    AllocationCounter counter;
    for (int k = 0; k < 100; ++k)
      driving +=
          loop::servo_step(camera, dots, setup.law, wheels, 10ms).outcome == StepOutcome::driving
              ? 1
              : 0;
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  // Steps 9, 19, ... time out (10); steps 6, 13, ... lose a dot (14, of which 69 also times out).
  EXPECT_EQ(wheels.stops, 10 + 14 - 1);
  EXPECT_EQ(wheels.sends, driving);
  EXPECT_EQ(driving, 100 - 23);
}

}  // namespace
}  // namespace ibvs::test
