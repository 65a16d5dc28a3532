// A pseudo-terminal pair: the servo side opens the slave path like a real UART (UartPort), the
// simulated motor controller reads and writes the master (FdPort). The link in between is the
// kernel's tty layer, the same termios code path a real serial port goes through.
#pragma once

#include <cerrno>
#include <cstdlib>
#include <string>

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include "ibvs/hal/io_status.hpp"
#include "ibvs/linux/fd.hpp"
#include "ibvs/linux/fd_port.hpp"

namespace ibvs::linux_hal {

class PseudoTerminal {
 public:
  /// Creates the pair with both ends raw (no echo, no line editing). The object keeps a slave
  /// descriptor open so the master does not see a hang-up before the servo side opens the path;
  /// release_slave() drops it so that the servo side closing is seen as a disconnect.
  IoStatus open() {
    termios raw{};
    ::cfmakeraw(&raw);
    raw.c_cc[VMIN] = 1;
    raw.c_cc[VTIME] = 0;
    int master = -1, slave = -1;
    if (::openpty(&master, &slave, nullptr, &raw, nullptr) != 0) return IoStatus::io_error;
    UniqueFd m(master);
    slave_ = UniqueFd(slave);
    ::fcntl(master, F_SETFD, FD_CLOEXEC);
    ::fcntl(slave, F_SETFD, FD_CLOEXEC);
    termios mt{};
    if (::tcgetattr(master, &mt) == 0) {
      ::cfmakeraw(&mt);
      ::tcsetattr(master, TCSANOW, &mt);
    }
    char name[128] = {};
    if (::ttyname_r(slave, name, sizeof name) != 0) return IoStatus::io_error;
    slave_path_ = name;
    master_ = FdPort(std::move(m));
    return IoStatus::ok;
  }

  /// The path the servo side opens, e.g. /dev/pts/3.
  const std::string& slave_path() const { return slave_path_; }
  /// The motor controller's end.
  FdPort& master() { return master_; }
  void release_slave() { slave_.reset(); }
  /// Closing the master is what killing the motor controller looks like from the servo side.
  void close_master() { master_.close(); }

 private:
  FdPort master_;
  UniqueFd slave_;
  std::string slave_path_;
};

}  // namespace ibvs::linux_hal
