// A UART through termios: raw 8N1, no flow control, at a chosen baud rate. On the BeagleBone
// Black: /dev/ttyS1 (UART1, P9.24 TX / P9.26 RX) or a USB adapter /dev/ttyUSB0.
#pragma once

#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include "ibvs/hal/io_status.hpp"
#include "ibvs/linux/fd.hpp"
#include "ibvs/linux/fd_port.hpp"

namespace ibvs::linux_hal {

/// The termios speed constant for `baud`, or B0 when there is none.
inline speed_t baud_constant(unsigned baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1152000: return B1152000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    default: return B0;
  }
}

/// Raw 8N1 without flow control: no echo, no line editing, no CR/LF translation, no signals;
/// a read returns as soon as one byte is there (VMIN 1, VTIME 0; the port is non-blocking and
/// waits with ppoll instead).
inline void make_raw_8n1(termios& t, speed_t speed) {
  ::cfmakeraw(&t);
  t.c_cflag &= ~tcflag_t(CSIZE | PARENB | CSTOPB | CRTSCTS);
  t.c_cflag |= CS8 | CREAD | CLOCAL;
  t.c_iflag &= ~tcflag_t(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
}

/// Satisfies hal::SerialPort.
/// open() errors: no_such_device (missing path), permission_denied (not in group dialout),
/// busy (another process has it: TIOCEXCL or an flock), not_a_device (regular file, directory),
/// not_a_tty (a character device without termios, e.g. /dev/null), unsupported_baud_rate.
/// read()/write() errors as FdPort: disconnected when the port goes away, timeout.
class UartPort {
 public:
  IoStatus open(const char* path, unsigned baud = 115200) {
    close();
    const speed_t speed = baud_constant(baud);
    if (speed == B0) return IoStatus::unsupported_baud_rate;
    UniqueFd fd(::open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
    if (!fd.valid()) return status_from_open_errno(errno);
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0) return IoStatus::io_error;
    if (!S_ISCHR(st.st_mode)) return IoStatus::not_a_device;
    termios t{};
    if (::tcgetattr(fd.get(), &t) != 0)
      return errno == ENOTTY ? IoStatus::not_a_tty : status_from_io_errno(errno);
    // Advisory lock (honoured by other users of this class and by most serial tools), then
    // exclusive mode: further open()s fail with EBUSY (except for root).
    if (::flock(fd.get(), LOCK_EX | LOCK_NB) != 0)
      return errno == EWOULDBLOCK ? IoStatus::busy : IoStatus::io_error;
    ::ioctl(fd.get(), TIOCEXCL);
    make_raw_8n1(t, speed);
    if (::tcsetattr(fd.get(), TCSANOW, &t) != 0) return status_from_io_errno(errno);
    ::tcflush(fd.get(), TCIOFLUSH);  // drop what was waiting before we came
    port_ = FdPort(std::move(fd));
    baud_ = baud;
    return IoStatus::ok;
  }

  void close() {
    if (port_.is_open()) ::ioctl(port_.native_handle(), TIOCNXCL);
    port_.close();
  }

  bool is_open() const { return port_.is_open(); }
  unsigned baud() const { return baud_; }
  int native_handle() const { return port_.native_handle(); }

  IoResult write(std::span<const std::uint8_t> bytes, std::chrono::nanoseconds timeout) {
    return port_.write(bytes, timeout);
  }
  IoResult read(std::span<std::uint8_t> buffer, std::chrono::nanoseconds timeout) {
    return port_.read(buffer, timeout);
  }

  /// Bytes written but not yet sent (TIOCOUTQ); 0 when closed or unknown. A pseudo-terminal's
  /// slave has no queue of its own (its bytes go straight to the master) and always says 0.
  std::size_t pending_output() const {
    int queued = 0;
    return output_queue(queued) && queued > 0 ? std::size_t(queued) : 0;
  }
  /// Throws away what was written but not yet sent (tcflush, TCOFLUSH).
  void discard_output() {
    if (port_.is_open()) ::tcflush(port_.native_handle(), TCOFLUSH);
  }
  /// Waits (at most `timeout`) until every written byte has left the UART. tcdrain() has no
  /// timeout, so this polls TIOCOUTQ.
  IoStatus drain(std::chrono::nanoseconds timeout) {
    if (!port_.is_open()) return IoStatus::not_open;
    const Deadline deadline = deadline_after(timeout);
    for (;;) {
      int queued = 0;
      if (!output_queue(queued)) return status_from_io_errno(errno);
      if (queued == 0) return IoStatus::ok;
      if (std::chrono::steady_clock::now() >= deadline) return IoStatus::timeout;
      ::usleep(500);
    }
  }

 private:
  /// TIOCOUTQ into `queued`; false (errno set) when it fails or the port is closed.
  bool output_queue(int& queued) const {
    if (!port_.is_open()) {
      errno = EBADF;
      return false;
    }
    return ::ioctl(port_.native_handle(), TIOCOUTQ, &queued) == 0;
  }

  FdPort port_;
  unsigned baud_ = 0;
};

}  // namespace ibvs::linux_hal
