// The V4L2 camera without a camera: every error path a real file can reach, and the decisions
// the device path depends on (capabilities, format, YUYV → gray) on hand-made V4L2 structs.
#include <array>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <unistd.h>

#include <ibvs/hal/frame_source.hpp>
#include <ibvs/linux/v4l2_camera.hpp>

#include "allocation_counter.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using namespace std::chrono_literals;
using hal::IoStatus;
using linux_hal::V4l2Camera;

static_assert(hal::FrameSource<V4l2Camera>);

/// Any type with next_frame(timeout, CameraFrame&) → IoStatus is a frame source: here, one still
/// image, then silence.
struct StillImage {
  std::array<std::uint8_t, 12> pixels{};
  bool given = false;
  IoStatus next_frame(std::chrono::nanoseconds, hal::CameraFrame& frame) {
    if (given) return IoStatus::timeout;
    given = true;
    frame = {vision::GrayImageView(pixels.data(), 4, 3), std::chrono::nanoseconds(5), 1};
    return IoStatus::ok;
  }
};
struct NotASource {
  bool next_frame(hal::CameraFrame&) { return true; }
};
static_assert(hal::FrameSource<StillImage>);
static_assert(!hal::FrameSource<NotASource>);

template <hal::FrameSource Source> int frames_until_silence(Source& source) {
  int n = 0;
  hal::CameraFrame frame;
  while (source.next_frame(std::chrono::milliseconds(1), frame) == IoStatus::ok) ++n;
  return n;
}

TEST(FrameSource, AnyTypeWithTheCallPlugsIn) {
  StillImage still;
  still.pixels[5] = 77;
  hal::CameraFrame frame;
  ASSERT_EQ(still.next_frame(0ms, frame), IoStatus::ok);
  EXPECT_EQ(frame.image.at(1, 1), 77);
  EXPECT_TRUE(frame.image.valid());
  StillImage fresh;
  EXPECT_EQ(frames_until_silence(fresh), 1);
}

TEST(V4l2Camera, AMissingPathIsNoSuchDevice) {
  V4l2Camera camera;
  EXPECT_EQ(camera.open("/dev/video-ibvs-does-not-exist"), IoStatus::no_such_device);
  EXPECT_FALSE(camera.is_streaming());
}

TEST(V4l2Camera, ARegularFileIsNotADevice) {
  char name[] = "/tmp/ibvs_v4l2_testXXXXXX";
  const int fd = ::mkstemp(name);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::write(fd, "P5 1 1 255 x", 12), 12);
  ::close(fd);
  V4l2Camera camera;
  EXPECT_EQ(camera.open(name), IoStatus::not_a_device);
  ::unlink(name);
  EXPECT_EQ(camera.open("/tmp"), IoStatus::not_a_device);
}

TEST(V4l2Camera, DevNullIsNotACaptureDevice) {
  V4l2Camera camera;
  EXPECT_EQ(camera.open("/dev/null"), IoStatus::not_a_capture_device);
  EXPECT_FALSE(camera.is_streaming());
}

TEST(V4l2Camera, ASizeOfZeroIsRefusedBeforeTouchingTheDevice) {
  V4l2Camera camera;
  linux_hal::CaptureConfig config;
  config.width = 0;
  EXPECT_EQ(camera.open("/dev/null", config), IoStatus::invalid_argument);
  config.width = linux_hal::max_frame_side + 1;  // 4097: more than a webcam delivers
  EXPECT_EQ(camera.open("/dev/null", config), IoStatus::invalid_argument);
  config.width = 640;
  config.height = 100000;
  EXPECT_EQ(camera.open("/dev/null", config), IoStatus::invalid_argument);
}

TEST(V4l2Camera, AClosedCameraGivesNoFrame) {
  V4l2Camera camera;
  hal::CameraFrame frame;
  EXPECT_EQ(camera.next_frame(10ms, frame), IoStatus::not_open);
  EXPECT_FALSE(frame.image.valid());
  camera.stop();  // harmless when nothing is open
  camera.stop();
}

TEST(V4l2Capabilities, NeedVideoCaptureAndStreaming) {
  v4l2_capability cap{};
  cap.capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  EXPECT_EQ(linux_hal::check_capabilities(cap), IoStatus::ok);
  cap.capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE;
  EXPECT_EQ(linux_hal::check_capabilities(cap), IoStatus::no_streaming);
  cap.capabilities = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
  EXPECT_EQ(linux_hal::check_capabilities(cap), IoStatus::not_a_capture_device);
  // With DEVICE_CAPS the node's own capabilities count, not the whole driver's: a metadata
  // node of a UVC webcam (/dev/video1) is not a capture device though the driver is.
  cap.capabilities =
      V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING | V4L2_CAP_DEVICE_CAPS;
  cap.device_caps = V4L2_CAP_META_CAPTURE | V4L2_CAP_STREAMING;
  EXPECT_EQ(linux_hal::check_capabilities(cap), IoStatus::not_a_capture_device);
  cap.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  EXPECT_EQ(linux_hal::check_capabilities(cap), IoStatus::ok);
}

TEST(V4l2Format, AcceptsOnlyTheAskedFormatAndSize) {
  v4l2_pix_format got{};
  got.width = 640;
  got.height = 480;
  got.pixelformat = V4L2_PIX_FMT_YUYV;
  got.bytesperline = 1280;
  EXPECT_TRUE(linux_hal::format_accepted(got, V4L2_PIX_FMT_YUYV, 640, 480));
  EXPECT_FALSE(linux_hal::format_accepted(got, V4L2_PIX_FMT_GREY, 640, 480))
      << "the driver substituted a format";
  EXPECT_FALSE(linux_hal::format_accepted(got, V4L2_PIX_FMT_YUYV, 320, 240))
      << "the driver changed the size";
  got.bytesperline = 640;  // too short for 2 bytes a pixel
  EXPECT_FALSE(linux_hal::format_accepted(got, V4L2_PIX_FMT_YUYV, 640, 480));
  got.pixelformat = V4L2_PIX_FMT_GREY;
  EXPECT_TRUE(linux_hal::format_accepted(got, V4L2_PIX_FMT_GREY, 640, 480));
  got.pixelformat = V4L2_PIX_FMT_MJPEG;
  EXPECT_FALSE(linux_hal::format_accepted(got, V4L2_PIX_FMT_MJPEG, 640, 480))
      << "compressed formats are not decoded here";
}

// A driver's answer is input too: a row pitch beyond twice the row (here 2^31, whose product
// with the height wraps a 32-bit size) or a size beyond what was asked is refused.
TEST(V4l2Format, RefusesAnAbsurdPitchOrSize) {
  v4l2_pix_format got{};
  got.width = 640;
  got.height = 480;
  got.pixelformat = V4L2_PIX_FMT_GREY;
  got.bytesperline = 1280;  // padded rows, as some drivers give
  EXPECT_TRUE(linux_hal::format_accepted(got, V4L2_PIX_FMT_GREY, 640, 480));
  got.bytesperline = 1281;
  EXPECT_FALSE(linux_hal::format_accepted(got, V4L2_PIX_FMT_GREY, 640, 480));
  got.bytesperline = 0x8000'0000u;
  EXPECT_FALSE(linux_hal::format_accepted(got, V4L2_PIX_FMT_GREY, 640, 480));
  got.bytesperline = 0;
  got.width = got.height = 65535;
  EXPECT_FALSE(linux_hal::format_accepted(got, V4L2_PIX_FMT_GREY, 65535, 65535))
      << "beyond max_frame_side even when the driver agrees";
}

TEST(YuyvToGray, KeepsTheLumaOfEveryPixelAndSkipsRowPadding) {
  const int w = 6, h = 3;
  const std::ptrdiff_t stride = 2 * w + 4;  // padded rows
  std::vector<std::uint8_t> yuyv(std::size_t(stride * h), 0xEE);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      yuyv[std::size_t(y * stride + 2 * x)] = std::uint8_t(10 * y + x);       // Y
      yuyv[std::size_t(y * stride + 2 * x + 1)] = std::uint8_t(200 + x % 2);  // U or V
    }
  std::vector<std::uint8_t> gray(std::size_t(w * h), 0);
  std::size_t allocations = 0;
  {
    AllocationCounter counter;
    linux_hal::yuyv_to_gray(yuyv.data(), stride, w, h, gray.data());
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      EXPECT_EQ(gray[std::size_t(y * w + x)], 10 * y + x) << x << "," << y;
}

}  // namespace
}  // namespace ibvs::test
