// File descriptors for the Linux backends: an owning handle, errno → IoStatus, and waiting on a
// descriptor until a deadline. Linux headers live only under include/ibvs/linux/.
#pragma once

#include <cerrno>
#include <chrono>
#include <utility>

#include <poll.h>
#include <time.h>
#include <unistd.h>

#include "ibvs/hal/io_status.hpp"

// `linux` is a predefined macro in GNU C++ modes, so the namespace is called linux_hal.
namespace ibvs::linux_hal {

using hal::IoResult;
using hal::IoStatus;

/// Owns one file descriptor; closes it on destruction. Move-only.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& o) noexcept {
    if (this != &o) reset(std::exchange(o.fd_, -1));
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release() { return std::exchange(fd_, -1); }
  void reset(int fd = -1) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
  }

 private:
  int fd_ = -1;
};

/// errno of a failed open() → status.
inline IoStatus status_from_open_errno(int e) {
  switch (e) {
    case ENOENT:
    case ENODEV:
    case ENXIO: return IoStatus::no_such_device;
    case EACCES:
    case EPERM: return IoStatus::permission_denied;
    case EBUSY: return IoStatus::busy;
    case EISDIR:
    case ENOTDIR: return IoStatus::not_a_device;
    default: return IoStatus::io_error;
  }
}

/// errno of a failed read/write/ioctl on an open device → status. A device that went away
/// gives ENODEV (USB unplugged), EIO (a pty whose master closed, a hung-up tty), ENXIO or EPIPE.
inline IoStatus status_from_io_errno(int e) {
  switch (e) {
    case ENODEV:
    case EIO:
    case ENXIO:
    case EPIPE: return IoStatus::disconnected;
    case EAGAIN: return IoStatus::timeout;
    case EBUSY: return IoStatus::busy;
    case EINVAL: return IoStatus::invalid_argument;
    default: return IoStatus::io_error;
  }
}

using Deadline = std::chrono::steady_clock::time_point;

inline Deadline deadline_after(std::chrono::nanoseconds timeout) {
  return std::chrono::steady_clock::now() +
         (timeout.count() > 0 ? timeout : std::chrono::nanoseconds(0));
}

/// Waits until `fd` has one of `events` or the deadline passes. Returns the revents (0 on
/// timeout) or −1 with errno set. EINTR restarts with the time left.
inline int wait_until(int fd, short events, Deadline deadline) {
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
        deadline - std::chrono::steady_clock::now());
    const long long n = left.count() > 0 ? left.count() : 0;
    timespec ts{static_cast<time_t>(n / 1000000000LL), static_cast<long>(n % 1000000000LL)};
    pollfd p{fd, events, 0};
    const int r = ::ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return p.revents;
    if (r == 0) return 0;
    if (errno != EINTR) return -1;
  }
}

}  // namespace ibvs::linux_hal
