// A fake V4L2 capture device for the tests. Linked into a test, or preloaded (LD_PRELOAD) into a
// program, it answers open/close/ioctl/mmap/ppoll for one device path the way a webcam's driver
// does under the V4L2 streaming I/O (memory mapping) API: QUERYCAP, S_FMT, G_PARM/S_PARM,
// REQBUFS, QUERYBUF, mmap, QBUF/DQBUF, STREAMON/STREAMOFF, and ppoll with its timeout. Frames
// are drawn here, and faults come on cue. Every other file descriptor goes to the C library
// untouched. One process, one thread, one fake device open at a time.
//
// Environment, read when the device is opened:
//   IBVS_FAKE_V4L2_DEVICE  the path it answers for (nothing is faked without it)
//   IBVS_FAKE_V4L2_FORMAT  GREY (default) or YUYV: the one pixel format it offers
//   IBVS_FAKE_V4L2_SIZE    WxH, the one size it offers (default 640x480)
//   IBVS_FAKE_V4L2_FPS     frames per second (default 30)
//   IBVS_FAKE_V4L2_DOTS    u1 v1 u2 v2 ...: dark discs (radius 8 px, level 40) in every frame
//   IBVS_FAKE_V4L2_FAULTS  fault@k,...: at frame k, one of
//                            eagain  a wake-up without a frame (DQBUF says EAGAIN once)
//                            error   the frame comes flagged V4L2_BUF_FLAG_ERROR
//                            eio     DQBUF fails with EIO, and the frame is lost
//                            stall   no frame from then on (ppoll waits out its timeout)
//                            unplug  the camera is gone: ppoll says POLLERR, ioctls ENODEV
// Frame k has sequence k, background level 150 + k % 64, and the timestamp it was due at
// (CLOCK_MONOTONIC: STREAMON + k / fps).
#include <dlfcn.h>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

namespace {

template <class F> F real(const char* name) {
  return reinterpret_cast<F>(::dlsym(RTLD_NEXT, name));
}

enum class Fault { eagain, error, eio, stall, unplug };

struct Device {
  int fd = -1;
  std::uint32_t format = V4L2_PIX_FMT_GREY;
  int width = 640, height = 480, fps = 30;
  std::vector<std::array<double, 2>> dots;
  std::vector<std::pair<Fault, long>> faults;
  std::vector<std::uint8_t*> mapped;  ///< per buffer, where the program mapped it
  std::uint32_t buffer_length = 0;
  std::deque<std::uint32_t> queued;  ///< buffers given to the driver, in order
  bool streaming = false;
  long next = 0;            ///< the sequence of the next frame
  bool woke_empty = false;  ///< the eagain fault of frame `next` has fired
  timespec start{};

  std::uint32_t bytes_per_line() const {
    return std::uint32_t(width) * (format == V4L2_PIX_FMT_YUYV ? 2u : 1u);
  }
  std::uint32_t frame_bytes() const { return bytes_per_line() * std::uint32_t(height); }

  bool fault_at(Fault f, long k) const {
    for (const auto& [what, at] : faults)
      if (what == f && at == k) return true;
    return false;
  }
  /// From frame `at` of a lasting fault on.
  bool since(Fault f, long k) const {
    for (const auto& [what, at] : faults)
      if (what == f && k >= at) return true;
    return false;
  }
  bool unplugged() const { return since(Fault::unplug, next); }
};

Device g_device;

std::string env(const char* name, const char* fallback = "") {
  const char* v = std::getenv(name);
  return v ? v : fallback;
}

void configure(Device& d) {
  d = Device{};
  if (env("IBVS_FAKE_V4L2_FORMAT", "GREY") == "YUYV") d.format = V4L2_PIX_FMT_YUYV;
  std::sscanf(env("IBVS_FAKE_V4L2_SIZE", "640x480").c_str(), "%dx%d", &d.width, &d.height);
  d.fps = std::max(1, std::atoi(env("IBVS_FAKE_V4L2_FPS", "30").c_str()));
  const std::string dots = env("IBVS_FAKE_V4L2_DOTS");
  const char* p = dots.c_str();
  double u = 0, v = 0;
  int used = 0;
  while (std::sscanf(p, "%lf %lf%n", &u, &v, &used) == 2) {
    d.dots.push_back({u, v});
    p += used;
  }
  const std::string faults = env("IBVS_FAKE_V4L2_FAULTS");
  std::size_t at = 0;
  while (at < faults.size()) {
    const std::size_t end = std::min(faults.find(',', at), faults.size());
    const std::string item = faults.substr(at, end - at);
    const std::size_t sign = item.find('@');
    if (sign != std::string::npos) {
      const std::string name = item.substr(0, sign);
      const long k = std::atol(item.c_str() + sign + 1);
      const Fault names[] = {Fault::eagain, Fault::error, Fault::eio, Fault::stall, Fault::unplug};
      const char* words[] = {"eagain", "error", "eio", "stall", "unplug"};
      for (int i = 0; i < 5; ++i)
        if (name == words[i]) d.faults.push_back({names[i], k});
    }
    at = end + 1;
  }
}

double seconds(const timespec& t) { return double(t.tv_sec) + 1e-9 * double(t.tv_nsec); }

timespec now() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return t;
}

/// When frame k is due [s, CLOCK_MONOTONIC].
double due(const Device& d, long k) { return seconds(d.start) + double(k) / d.fps; }

/// Frame k into buffer `b`: the background, the dots, and in YUYV neutral chroma.
void draw(const Device& d, long k, std::uint8_t* b) {
  const int background = 150 + int(k % 64);
  const bool yuyv = d.format == V4L2_PIX_FMT_YUYV;
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x) {
      int level = background;
      for (const auto& c : d.dots)
        if ((x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]) <= 64.0) level = 40;
      std::uint8_t* row = b + std::size_t(y) * d.bytes_per_line();
      if (yuyv) {
        row[2 * x] = std::uint8_t(level);
        row[2 * x + 1] = 128;
      } else {
        row[x] = std::uint8_t(level);
      }
    }
}

/// Sleeps until `until` [s, CLOCK_MONOTONIC]; false when a signal came first.
bool sleep_until(double until) {
  timespec t{};
  t.tv_sec = time_t(until);
  t.tv_nsec = long((until - double(t.tv_sec)) * 1e9);
  return ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == 0;
}

int fail(int error) {
  errno = error;
  return -1;
}

int dequeue(Device& d, v4l2_buffer& buf) {
  for (;;) {
    if (d.unplugged()) return fail(ENODEV);
    if (!d.streaming || d.queued.empty() || d.since(Fault::stall, d.next) ||
        seconds(now()) < due(d, d.next))
      return fail(EAGAIN);
    if (d.fault_at(Fault::eagain, d.next) && !d.woke_empty) {
      d.woke_empty = true;
      return fail(EAGAIN);
    }
    const long k = d.next++;
    d.woke_empty = false;
    if (d.fault_at(Fault::eio, k)) return fail(EIO);
    const std::uint32_t index = d.queued.front();
    d.queued.pop_front();
    draw(d, k, d.mapped[index]);
    buf.index = index;
    buf.bytesused = d.frame_bytes();
    buf.flags = V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    if (d.fault_at(Fault::error, k)) buf.flags |= V4L2_BUF_FLAG_ERROR;
    buf.field = V4L2_FIELD_NONE;
    buf.sequence = std::uint32_t(k);
    const double t = due(d, k);
    buf.timestamp.tv_sec = long(t);
    buf.timestamp.tv_usec = long((t - double(long(t))) * 1e6);
    buf.length = d.buffer_length;
    buf.m.offset = index * d.buffer_length;
    return 0;
  }
}

int fake_ioctl(Device& d, unsigned long request, void* arg) {
  if (d.unplugged() && request != VIDIOC_QUERYCAP) return fail(ENODEV);
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto& cap = *static_cast<v4l2_capability*>(arg);
      cap = {};
      std::snprintf(reinterpret_cast<char*>(cap.driver), sizeof cap.driver, "ibvs_fake");
      std::snprintf(reinterpret_cast<char*>(cap.card), sizeof cap.card, "fake camera");
      cap.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      cap.capabilities = cap.device_caps | V4L2_CAP_DEVICE_CAPS;
      return d.unplugged() ? fail(ENODEV) : 0;
    }
    case VIDIOC_S_FMT: {  // like a driver: answers with the format it can give
      auto& f = *static_cast<v4l2_format*>(arg);
      if (f.type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail(EINVAL);
      if (!d.mapped.empty()) return fail(EBUSY);
      f.fmt.pix.pixelformat = d.format;
      f.fmt.pix.width = std::uint32_t(d.width);
      f.fmt.pix.height = std::uint32_t(d.height);
      f.fmt.pix.bytesperline = d.bytes_per_line();
      f.fmt.pix.sizeimage = d.frame_bytes();
      f.fmt.pix.field = V4L2_FIELD_NONE;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto& p = *static_cast<v4l2_streamparm*>(arg);
      p.parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p.parm.capture.timeperframe = {1, std::uint32_t(d.fps)};
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto& r = *static_cast<v4l2_requestbuffers*>(arg);
      if (r.memory != V4L2_MEMORY_MMAP) return fail(EINVAL);
      if (d.streaming) return fail(EBUSY);
      d.queued.clear();
      d.mapped.assign(r.count == 0 ? 0 : std::clamp<std::uint32_t>(r.count, 2, 8), nullptr);
      r.count = std::uint32_t(d.mapped.size());
      const std::uint32_t page = std::uint32_t(::sysconf(_SC_PAGESIZE));
      d.buffer_length = (d.frame_bytes() + page - 1) / page * page;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto& b = *static_cast<v4l2_buffer*>(arg);
      if (b.index >= d.mapped.size()) return fail(EINVAL);
      b.length = d.buffer_length;
      b.m.offset = b.index * d.buffer_length;
      return 0;
    }
    case VIDIOC_QBUF: {
      const auto& b = *static_cast<v4l2_buffer*>(arg);
      if (b.index >= d.mapped.size() || !d.mapped[b.index]) return fail(EINVAL);
      if (std::find(d.queued.begin(), d.queued.end(), b.index) != d.queued.end())
        return fail(EINVAL);
      d.queued.push_back(b.index);
      return 0;
    }
    case VIDIOC_DQBUF: return dequeue(d, *static_cast<v4l2_buffer*>(arg));
    case VIDIOC_STREAMON:
      d.streaming = true;
      d.start = now();
      d.next = 0;
      return 0;
    case VIDIOC_STREAMOFF:
      d.streaming = false;
      d.queued.clear();
      return 0;
    default: return fail(ENOTTY);
  }
}

int fake_ppoll(Device& d, pollfd& p, const timespec* timeout) {
  const double start = seconds(now());
  const double until = timeout ? start + seconds(*timeout) : start + 3600.0;
  p.revents = 0;
  if (d.unplugged() || !d.streaming || d.queued.empty()) {
    p.revents = POLLERR | (d.unplugged() ? POLLHUP : 0);
    return 1;
  }
  const bool never = d.since(Fault::stall, d.next);
  const double ready = due(d, d.next);
  if (!never && ready <= start) {
    p.revents = short(POLLIN | POLLRDNORM);
    return 1;
  }
  const bool in_time = !never && ready <= until;
  if (!sleep_until(in_time ? ready : until)) return fail(EINTR);
  if (!in_time) return 0;
  p.revents = short(POLLIN | POLLRDNORM);
  return 1;
}

}  // namespace

extern "C" {

int open(const char* path, int flags, ...) {
  mode_t mode = 0;
  if ((flags & O_CREAT) || (flags & O_TMPFILE) == O_TMPFILE) {
    va_list ap;
    va_start(ap, flags);
    mode = mode_t(va_arg(ap, int));
    va_end(ap);
  }
  static const auto next = real<int (*)(const char*, int, ...)>("open");
  const std::string device = env("IBVS_FAKE_V4L2_DEVICE");
  if (!device.empty() && device == path) {
    // A character device to stand for the camera: fstat says S_IFCHR, close works.
    const int fd = next("/dev/null", flags & (O_RDWR | O_NONBLOCK | O_CLOEXEC));
    if (fd >= 0) {
      configure(g_device);
      g_device.fd = fd;
    }
    return fd;
  }
  return next(path, flags, mode);
}

int close(int fd) {
  static const auto next = real<int (*)(int)>("close");
  if (fd >= 0 && fd == g_device.fd) g_device = Device{};
  return next(fd);
}

int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  static const auto next = real<int (*)(int, unsigned long, ...)>("ioctl");
  if (fd >= 0 && fd == g_device.fd) return fake_ioctl(g_device, request, arg);
  return next(fd, request, arg);
}

void* mmap(void* address, size_t length, int protection, int flags, int fd, off_t offset) noexcept {
  static const auto next = real<void* (*)(void*, size_t, int, int, int, off_t)>("mmap");
  if (fd < 0 || fd != g_device.fd) return next(address, length, protection, flags, fd, offset);
  Device& d = g_device;
  const std::size_t index = d.buffer_length ? std::size_t(offset) / d.buffer_length : 0;
  if (d.unplugged() || index >= d.mapped.size() || length > d.buffer_length ||
      std::size_t(offset) % d.buffer_length != 0) {
    errno = d.unplugged() ? ENODEV : EINVAL;
    return MAP_FAILED;
  }
  // The buffer is ordinary memory the program unmaps with munmap, as it would the driver's.
  void* p = next(address, length, protection, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p != MAP_FAILED) d.mapped[index] = static_cast<std::uint8_t*>(p);
  return p;
}

int ppoll(pollfd* fds, nfds_t count, const timespec* timeout, const sigset_t* mask) {
  static const auto next =
      real<int (*)(pollfd*, nfds_t, const timespec*, const sigset_t*)>("ppoll");
  if (count == 1 && fds[0].fd >= 0 && fds[0].fd == g_device.fd)
    return fake_ppoll(g_device, fds[0], timeout);
  return next(fds, count, timeout, mask);
}

}  // extern "C"
