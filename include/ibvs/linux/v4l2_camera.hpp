// A V4L2 webcam as a hal::FrameSource: GREY or YUYV, memory-mapped buffers, poll with a timeout.
//
// The decisions (is this a capture device with streaming, is the negotiated format acceptable,
// Y channel extraction) are free functions tested on their own; the ioctl sequence follows the
// V4L2 API's "streaming I/O (memory mapping)" recipe step by step, and is tested against a fake
// capture device (tests/hal/fake_v4l2.cpp), since no camera exists where the tests run.
#pragma once

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ibvs/hal/camera_frame.hpp"
#include "ibvs/hal/io_status.hpp"
#include "ibvs/linux/fd.hpp"

namespace ibvs::linux_hal {

/// [pixel] The largest frame side asked of a driver: UVC webcams top out at 4096 (4K).
inline constexpr int max_frame_side = 4096;

struct CaptureConfig {
  int width = 640;  ///< 1 … max_frame_side
  int height = 480;
  int frames_per_second = 30;  ///< asked of the driver when it supports setting it; 0: leave as is
  int buffer_count = 4;        ///< mmap buffers asked for (the driver may give 2 … 8)
};

/// ioctl that restarts after a signal.
inline int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do r = ::ioctl(fd, request, arg);
  while (r == -1 && errno == EINTR);
  return r;
}

/// The capabilities this driver needs: video capture, streaming I/O.
inline IoStatus check_capabilities(const v4l2_capability& cap) {
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) return IoStatus::not_a_capture_device;
  if (!(caps & V4L2_CAP_STREAMING)) return IoStatus::no_streaming;
  return IoStatus::ok;
}

/// Whether the format the driver answered to VIDIOC_S_FMT is what was asked: the same pixel
/// format (GREY or YUYV), exactly the asked size (the intrinsics were calibrated at a size), and
/// a row pitch that holds a row but is not absurd: at most twice the row, so that pitch × height
/// cannot overflow and stays what an mmap buffer can hold.
inline bool format_accepted(const v4l2_pix_format& got, std::uint32_t asked_format, int width,
                            int height) {
  if (got.pixelformat != asked_format) return false;
  if (asked_format != V4L2_PIX_FMT_GREY && asked_format != V4L2_PIX_FMT_YUYV) return false;
  if (width <= 0 || height <= 0 || width > max_frame_side || height > max_frame_side) return false;
  if (got.width != std::uint32_t(width) || got.height != std::uint32_t(height)) return false;
  const std::uint32_t row = got.width * (asked_format == V4L2_PIX_FMT_YUYV ? 2 : 1);
  return got.bytesperline == 0 || (got.bytesperline >= row && got.bytesperline <= 2 * row);
}

/// Y (luma) of a YUYV (Y0 U Y1 V) image into a packed gray image of width×height.
inline void yuyv_to_gray(const std::uint8_t* yuyv, std::ptrdiff_t stride, int width, int height,
                         std::uint8_t* gray) {
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = yuyv + y * stride;
    std::uint8_t* out = gray + std::ptrdiff_t(y) * width;
    for (int x = 0; x < width; ++x) out[x] = row[2 * x];
  }
}

/// Satisfies hal::FrameSource.
/// open() errors: no_such_device (missing path), permission_denied (not in group video), busy,
/// not_a_device (not a character device, e.g. a regular file), not_a_capture_device (a device
/// that does not answer VIDIOC_QUERYCAP as a capture device, e.g. /dev/null), no_streaming,
/// format_not_supported (neither GREY nor YUYV at the asked size), io_error.
/// next_frame() errors: timeout (no frame within the timeout), disconnected (unplugged: ENODEV),
/// not_open, io_error. GREY frames are handed out in place (no copy); YUYV frames as their Y
/// channel copied into a buffer allocated once in open().
class V4l2Camera {
 public:
  static constexpr int max_buffers = 8;

  V4l2Camera() = default;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;
  ~V4l2Camera() { stop(); }

  IoStatus open(const char* path, const CaptureConfig& config = {}) {
    stop();
    if (config.width <= 0 || config.height <= 0 || config.width > max_frame_side ||
        config.height > max_frame_side || config.frames_per_second < 0)
      return IoStatus::invalid_argument;
    UniqueFd fd(::open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC));
    if (!fd.valid()) return status_from_open_errno(errno);
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0) return IoStatus::io_error;
    if (!S_ISCHR(st.st_mode)) return IoStatus::not_a_device;

    v4l2_capability cap{};
    if (xioctl(fd.get(), VIDIOC_QUERYCAP, &cap) != 0)
      return errno == ENODEV ? IoStatus::disconnected : IoStatus::not_a_capture_device;
    if (const IoStatus s = check_capabilities(cap); s != IoStatus::ok) return s;

    // Format: GREY first (handed out without a copy), then YUYV (nearly every UVC webcam).
    bool negotiated = false;
    for (const std::uint32_t pixel_format :
         {std::uint32_t(V4L2_PIX_FMT_GREY), std::uint32_t(V4L2_PIX_FMT_YUYV)}) {
      v4l2_format fmt{};
      fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      fmt.fmt.pix.width = std::uint32_t(config.width);
      fmt.fmt.pix.height = std::uint32_t(config.height);
      fmt.fmt.pix.pixelformat = pixel_format;
      fmt.fmt.pix.field = V4L2_FIELD_NONE;
      if (xioctl(fd.get(), VIDIOC_S_FMT, &fmt) != 0) {
        if (errno == EBUSY) return IoStatus::busy;
        continue;
      }
      if (!format_accepted(fmt.fmt.pix, pixel_format, config.width, config.height)) continue;
      pixel_format_ = pixel_format;
      const std::uint32_t bpp = pixel_format == V4L2_PIX_FMT_YUYV ? 2 : 1;
      stride_ = fmt.fmt.pix.bytesperline ? fmt.fmt.pix.bytesperline : fmt.fmt.pix.width * bpp;
      negotiated = true;
      break;
    }
    if (!negotiated) return IoStatus::format_not_supported;
    width_ = config.width;
    height_ = config.height;

    if (config.frames_per_second > 0) {  // best effort: many drivers fix the rate themselves
      v4l2_streamparm parm{};
      parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      if (xioctl(fd.get(), VIDIOC_G_PARM, &parm) == 0 &&
          (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
        parm.parm.capture.timeperframe.numerator = 1;
        parm.parm.capture.timeperframe.denominator = std::uint32_t(config.frames_per_second);
        xioctl(fd.get(), VIDIOC_S_PARM, &parm);
      }
    }

    v4l2_requestbuffers req{};
    req.count = std::uint32_t(std::clamp(config.buffer_count, 2, max_buffers));
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd.get(), VIDIOC_REQBUFS, &req) != 0)
      return errno == EINVAL ? IoStatus::no_streaming : status_from_io_errno(errno);
    if (req.count < 2) return IoStatus::no_streaming;
    fd_ = std::move(fd);  // from here on stop() undoes what is done
    const int count = std::min(int(req.count), max_buffers);
    for (int i = 0; i < count; ++i) {
      v4l2_buffer buf{};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      buf.index = std::uint32_t(i);
      if (xioctl(fd_.get(), VIDIOC_QUERYBUF, &buf) != 0) return fail(status_from_io_errno(errno));
      if (buf.length < frame_bytes()) return fail(IoStatus::format_not_supported);
      void* p =
          ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(), buf.m.offset);
      if (p == MAP_FAILED) return fail(IoStatus::io_error);
      buffers_[std::size_t(i)] = {static_cast<std::uint8_t*>(p), buf.length};
      buffer_count_ = i + 1;
      if (xioctl(fd_.get(), VIDIOC_QBUF, &buf) != 0) return fail(status_from_io_errno(errno));
    }
    if (pixel_format_ == V4L2_PIX_FMT_YUYV)
      gray_.assign(std::size_t(width_) * std::size_t(height_), 0);
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_.get(), VIDIOC_STREAMON, &type) != 0) return fail(status_from_io_errno(errno));
    streaming_ = true;
    return IoStatus::ok;
  }

  /// Gives the buffer of the previous frame back to the driver, then waits at most `timeout`
  /// for the next one. Allocates nothing.
  IoStatus next_frame(std::chrono::nanoseconds timeout, hal::CameraFrame& frame) {
    if (!streaming_) return IoStatus::not_open;
    if (held_ >= 0) {
      v4l2_buffer buf{};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      buf.index = std::uint32_t(held_);
      held_ = -1;
      if (xioctl(fd_.get(), VIDIOC_QBUF, &buf) != 0) return status_from_io_errno(errno);
    }
    const Deadline deadline = deadline_after(timeout);
    for (;;) {
      const int ev = wait_until(fd_.get(), POLLIN, deadline);
      if (ev < 0) return status_from_io_errno(errno);
      if (ev == 0) return IoStatus::timeout;
      v4l2_buffer buf{};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      if (xioctl(fd_.get(), VIDIOC_DQBUF, &buf) != 0) {
        if (errno == EAGAIN && !(ev & POLLERR))
          continue;  // woken without a frame: wait for the time left
        if (errno == EAGAIN)
          return IoStatus::io_error;         // an error condition and no frame: do not spin
        return status_from_io_errno(errno);  // ENODEV: unplugged → disconnected
      }
      // A damaged or short frame (bytesused under pitch × height; 0 means "all" to some drivers):
      // give it back and wait for the next.
      if ((buf.flags & V4L2_BUF_FLAG_ERROR) || buf.index >= std::uint32_t(buffer_count_) ||
          (buf.bytesused != 0 && buf.bytesused < frame_bytes())) {
        xioctl(fd_.get(), VIDIOC_QBUF, &buf);
        continue;
      }
      held_ = int(buf.index);
      const std::uint8_t* pixels = buffers_[buf.index].data;
      if (pixel_format_ == V4L2_PIX_FMT_YUYV) {
        yuyv_to_gray(pixels, std::ptrdiff_t(stride_), width_, height_, gray_.data());
        frame.image = vision::GrayImageView(gray_.data(), width_, height_);
      } else {
        frame.image = vision::GrayImageView(pixels, width_, height_, std::ptrdiff_t(stride_));
      }
      frame.timestamp = std::chrono::seconds(buf.timestamp.tv_sec) +
                        std::chrono::microseconds(buf.timestamp.tv_usec);
      frame.sequence = buf.sequence;
      return IoStatus::ok;
    }
  }

  /// Stream off, unmap, close. Safe to call twice, and after the camera was unplugged.
  void stop() {
    if (fd_.valid()) {
      if (streaming_) {
        v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        xioctl(fd_.get(), VIDIOC_STREAMOFF, &type);
      }
      for (int i = 0; i < buffer_count_; ++i)
        ::munmap(buffers_[std::size_t(i)].data, buffers_[std::size_t(i)].length);
      v4l2_requestbuffers req{};
      req.count = 0;
      req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      req.memory = V4L2_MEMORY_MMAP;
      xioctl(fd_.get(), VIDIOC_REQBUFS, &req);
    }
    fd_.reset();
    streaming_ = false;
    buffer_count_ = 0;
    held_ = -1;
  }

  bool is_streaming() const { return streaming_; }
  std::uint32_t pixel_format() const { return pixel_format_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Mapping {
    std::uint8_t* data = nullptr;
    std::size_t length = 0;
  };

  /// Bytes of one frame: format_accepted() keeps this under 2 · 2 · 4096² (64 MiB).
  std::uint32_t frame_bytes() const { return stride_ * std::uint32_t(height_); }

  IoStatus fail(IoStatus s) {
    stop();
    return s;
  }

  UniqueFd fd_;
  std::array<Mapping, max_buffers> buffers_{};
  int buffer_count_ = 0;
  int held_ = -1;
  bool streaming_ = false;
  std::uint32_t pixel_format_ = 0;
  std::uint32_t stride_ = 0;
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> gray_;
};

}  // namespace ibvs::linux_hal
