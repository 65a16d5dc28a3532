// V4l2Camera's streaming sequence (REQBUFS, mmap, QBUF/DQBUF, STREAMON/STREAMOFF, ppoll with a
// timeout) run against the fake capture device of fake_v4l2.cpp, which this binary links: frames
// in order with their timestamps, GREY in place and YUYV as its Y channel, and the errors a real
// camera gives.
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>

#include <ibvs/linux/v4l2_camera.hpp>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using namespace std::chrono_literals;
using hal::IoStatus;
using linux_hal::V4l2Camera;
using Clock = std::chrono::steady_clock;

constexpr const char* kDevice = "/ibvs-fake/video0";

/// The fake device's settings for the next open(): `faults` as fake_v4l2.cpp lists them.
void fake_device(const std::string& faults = "", const std::string& format = "GREY",
                 const std::string& size = "640x480", int fps = 30) {
  ::setenv("IBVS_FAKE_V4L2_DEVICE", kDevice, 1);
  ::setenv("IBVS_FAKE_V4L2_FAULTS", faults.c_str(), 1);
  ::setenv("IBVS_FAKE_V4L2_FORMAT", format.c_str(), 1);
  ::setenv("IBVS_FAKE_V4L2_SIZE", size.c_str(), 1);
  ::setenv("IBVS_FAKE_V4L2_FPS", std::to_string(fps).c_str(), 1);
}

/// The background level the fake draws in frame k.
int level_of(std::uint32_t k) { return 150 + int(k % 64); }

/// Opens the fake device with `faults` and takes its first `frames` frames, in order.
void open_and_take(V4l2Camera& camera, const std::string& faults, int frames) {
  fake_device(faults);
  ASSERT_EQ(camera.open(kDevice), IoStatus::ok);
  hal::CameraFrame frame;
  for (int k = 0; k < frames; ++k) {
    ASSERT_EQ(camera.next_frame(200ms, frame), IoStatus::ok) << k;
    EXPECT_EQ(frame.sequence, std::uint32_t(k));
  }
}

TEST(V4l2Stream, FramesArriveInOrderWithTheirTimestampsAndInPlace) {
  fake_device();
  V4l2Camera camera;
  ASSERT_EQ(camera.open(kDevice, {.width = 640, .height = 480, .buffer_count = 4}), IoStatus::ok);
  EXPECT_TRUE(camera.is_streaming());
  EXPECT_EQ(camera.pixel_format(), std::uint32_t(V4L2_PIX_FMT_GREY));
  std::array<const std::uint8_t*, 12> rows{};
  std::chrono::nanoseconds first{};
  AllocationCounter heap;
  for (std::uint32_t k = 0; k < 12; ++k) {
    hal::CameraFrame frame;
    ASSERT_EQ(camera.next_frame(200ms, frame), IoStatus::ok) << k;
    EXPECT_EQ(frame.sequence, k);
    EXPECT_EQ(frame.image.width(), 640);
    EXPECT_EQ(frame.image.height(), 480);
    EXPECT_EQ(int(frame.image.row(479)[639]), level_of(k));
    if (k == 0) first = frame.timestamp;
    // Due at STREAMON + k/30 s, to the microsecond the timestamp holds.
    EXPECT_NEAR(double((frame.timestamp - first).count()), k * 1e9 / 30, 1e3) << k;
    rows[k] = frame.image.row(0);
  }
  EXPECT_EQ(heap.count(), 0u) << "next_frame allocated";
  const std::set<const std::uint8_t*> buffers(rows.begin(), rows.end());
  EXPECT_EQ(buffers.size(), 4u) << "GREY frames are handed out in the driver's 4 buffers";
  camera.stop();
  EXPECT_FALSE(camera.is_streaming());
  hal::CameraFrame frame;
  EXPECT_EQ(camera.next_frame(10ms, frame), IoStatus::not_open);
}

TEST(V4l2Stream, YuyvFramesAreTheirLumaChannel) {
  fake_device("", "YUYV", "320x240");
  V4l2Camera camera;
  ASSERT_EQ(camera.open(kDevice, {.width = 320, .height = 240}), IoStatus::ok);
  EXPECT_EQ(camera.pixel_format(), std::uint32_t(V4L2_PIX_FMT_YUYV));
  for (std::uint32_t k = 0; k < 3; ++k) {
    hal::CameraFrame frame;
    ASSERT_EQ(camera.next_frame(200ms, frame), IoStatus::ok);
    EXPECT_EQ(frame.sequence, k);
    EXPECT_EQ(frame.image.stride(), 320);
    EXPECT_EQ(int(frame.image.row(100)[7]), level_of(k));
  }
}

TEST(V4l2Stream, ASizeTheCameraDoesNotGiveIsRefused) {
  fake_device("", "GREY", "320x240");
  V4l2Camera camera;
  EXPECT_EQ(camera.open(kDevice, {.width = 640, .height = 480}), IoStatus::format_not_supported);
  EXPECT_FALSE(camera.is_streaming());
}

TEST(V4l2Stream, AWakeUpWithoutAFrameWaitsForIt) {
  V4l2Camera camera;
  open_and_take(camera, "eagain@2", 4);
}

TEST(V4l2Stream, AFrameFlaggedAsDamagedIsSkipped) {
  fake_device("error@3");
  V4l2Camera camera;
  ASSERT_EQ(camera.open(kDevice), IoStatus::ok);
  std::uint32_t seen[5] = {};
  for (std::uint32_t& s : seen) {
    hal::CameraFrame frame;
    ASSERT_EQ(camera.next_frame(200ms, frame), IoStatus::ok);
    s = frame.sequence;
  }
  EXPECT_EQ(seen[2], 2u);
  EXPECT_EQ(seen[3], 4u) << "frame 3 came flagged V4L2_BUF_FLAG_ERROR";
  EXPECT_EQ(seen[4], 5u);
}

TEST(V4l2Stream, AStalledCameraTimesOutAfterTheTimeout) {
  V4l2Camera camera;
  open_and_take(camera, "stall@2", 2);
  hal::CameraFrame frame;
  const auto t0 = Clock::now();
  EXPECT_EQ(camera.next_frame(150ms, frame), IoStatus::timeout);
  const auto waited = Clock::now() - t0;
  EXPECT_GE(waited, 150ms);
  EXPECT_LT(waited, 2s);
  EXPECT_EQ(camera.next_frame(50ms, frame), IoStatus::timeout);
}

TEST(V4l2Stream, AnUnpluggedCameraIsDisconnectedAndStopsCleanly) {
  V4l2Camera camera;
  open_and_take(camera, "unplug@3", 3);
  hal::CameraFrame frame;
  EXPECT_EQ(camera.next_frame(200ms, frame), IoStatus::disconnected);
  EXPECT_EQ(camera.next_frame(200ms, frame), IoStatus::disconnected);
  camera.stop();  // STREAMOFF and REQBUFS fail with ENODEV: the buffers are still unmapped
  camera.stop();
  EXPECT_FALSE(camera.is_streaming());
  // Plugged in again, it opens anew.
  fake_device();
  EXPECT_EQ(camera.open(kDevice), IoStatus::ok);
  EXPECT_EQ(camera.next_frame(200ms, frame), IoStatus::ok);
  EXPECT_EQ(frame.sequence, 0u);
}

TEST(V4l2Stream, AnIoErrorEndsTheStreamAsTheApiWarnsItMay) {
  // VIDIOC_DQBUF's EIO: "the driver might dequeue an (empty) buffer despite returning an error,
  // or even stop capturing". The camera reports it as disconnected, and the robot stops.
  V4l2Camera camera;
  open_and_take(camera, "eio@1", 1);
  hal::CameraFrame frame;
  EXPECT_EQ(camera.next_frame(200ms, frame), IoStatus::disconnected);
}

}  // namespace
}  // namespace ibvs::test
