// A SerialPort over an open, non-blocking file descriptor: the I/O half of UartPort, and the
// master side of a pseudo-terminal (where the simulated motor controller listens).
#pragma once

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <span>

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include "ibvs/hal/io_status.hpp"
#include "ibvs/linux/fd.hpp"

namespace ibvs::linux_hal {

/// Satisfies hal::SerialPort. Owns the descriptor and makes it non-blocking; every call waits
/// with ppoll until its deadline, so none blocks longer than its timeout.
/// Errors: IoStatus::disconnected when the far end went away (EIO/ENODEV, hang-up, end of file),
/// IoStatus::timeout at the deadline, IoStatus::not_open without a descriptor.
class FdPort {
 public:
  FdPort() = default;
  explicit FdPort(UniqueFd fd) : fd_(std::move(fd)) {
    if (fd_.valid()) ::fcntl(fd_.get(), F_SETFL, ::fcntl(fd_.get(), F_GETFL) | O_NONBLOCK);
  }

  bool is_open() const { return fd_.valid(); }
  int native_handle() const { return fd_.get(); }
  void close() { fd_.reset(); }

  IoResult write(std::span<const std::uint8_t> bytes, std::chrono::nanoseconds timeout) {
    if (!fd_.valid()) return {IoStatus::not_open, 0};
    const Deadline deadline = deadline_after(timeout);
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_.get(), bytes.data() + done, bytes.size() - done);
      if (n > 0) {
        done += std::size_t(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno != EAGAIN) return {status_from_io_errno(errno), done};
      const int ev = wait_until(fd_.get(), POLLOUT, deadline);
      if (ev < 0) return {status_from_io_errno(errno), done};
      if (ev == 0) return {IoStatus::timeout, done};
      if ((ev & (POLLHUP | POLLERR)) && !(ev & POLLOUT)) return {IoStatus::disconnected, done};
    }
    return {IoStatus::ok, done};
  }

  IoResult read(std::span<std::uint8_t> buffer, std::chrono::nanoseconds timeout) {
    if (!fd_.valid()) return {IoStatus::not_open, 0};
    if (buffer.empty()) return {IoStatus::invalid_argument, 0};
    const Deadline deadline = deadline_after(timeout);
    for (;;) {
      const ssize_t n = ::read(fd_.get(), buffer.data(), buffer.size());
      if (n > 0) return {IoStatus::ok, std::size_t(n)};
      if (n == 0) return {IoStatus::disconnected, 0};  // end of file: a hung-up terminal
      if (errno == EINTR) continue;
      if (errno != EAGAIN) return {status_from_io_errno(errno), 0};
      const int ev = wait_until(fd_.get(), POLLIN, deadline);
      if (ev < 0) return {status_from_io_errno(errno), 0};
      if (ev == 0) return {IoStatus::timeout, 0};
      if ((ev & (POLLHUP | POLLERR | POLLNVAL)) && !(ev & POLLIN)) {
        // One more read tells EAGAIN (still there) from the error that caused the hang-up.
        const ssize_t m = ::read(fd_.get(), buffer.data(), buffer.size());
        if (m > 0) return {IoStatus::ok, std::size_t(m)};
        return {IoStatus::disconnected, 0};
      }
    }
  }

 private:
  UniqueFd fd_;
};

}  // namespace ibvs::linux_hal
