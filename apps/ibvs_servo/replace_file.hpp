// Replacing a file atomically and durably, for `ibvs_servo --teach`: the new contents go into a
// fresh file next to the old one (mkstemp: a unique name, O_EXCL, so a planted name cannot
// redirect the write), which takes the old file's mode and owner, is written and fsync'ed with
// every error checked, and is renamed over the old one; then the directory is fsync'ed. A
// symlinked file updates its target. On any failure the original is untouched and no temporary
// file is left.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

namespace ibvs::servo {

struct [[nodiscard]] ReplaceResult {
  std::string error;      ///< empty when the new contents are on disk
  bool replaced = false;  ///< the old contents are gone (also when only the final sync failed)
  bool ok() const { return error.empty(); }
};

/// Replaces the contents of the file at `path` (following symlinks) with `text`.
inline ReplaceResult replace_file(const std::string& path, std::string_view text) {
  auto failed = [](const std::string& what) {
    return ReplaceResult{what + ": " + std::strerror(errno), false};
  };
  char resolved[PATH_MAX];
  if (::realpath(path.c_str(), resolved) == nullptr) return failed("cannot resolve " + path);
  const std::string target = resolved;
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) return failed("cannot stat " + target);
  if (!S_ISREG(st.st_mode)) return {target + " is not a regular file", false};
  if (st.st_nlink > 1)
    return {target + " has " + std::to_string(st.st_nlink) +
                " hard links, which a replacement would split: teach a copy",
            false};
  const std::string dir = target.substr(0, target.find_last_of('/') + 1);
  const std::string name = target.substr(dir.size());
  std::string tmp = dir + "." + name + ".XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) return failed("cannot create a file in " + dir);
  auto abandon = [&](const std::string& why) {
    const int saved = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    errno = saved;
    return failed(why);
  };
  if (::fchmod(fd, st.st_mode & 07777) != 0) return abandon("cannot set the mode of " + tmp);
  if ((st.st_uid != ::geteuid() || st.st_gid != ::getegid()) &&
      ::fchown(fd, st.st_uid, st.st_gid) != 0)
    return abandon("cannot keep the owner of " + target);
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return abandon("cannot write " + tmp);
    done += std::size_t(n);
  }
  if (::fsync(fd) != 0) return abandon("cannot write " + tmp + " to disk");
  if (::close(fd) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    return failed("cannot write " + tmp);
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    return failed("cannot replace " + target);
  }
  // The rename is durable once the directory is on disk too.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  const int synced = dfd < 0 ? -1 : ::fsync(dfd);
  if (dfd >= 0) ::close(dfd);
  if (synced != 0) {
    ReplaceResult r = failed("cannot sync the directory " + dir);
    r.replaced = true;
    return r;
  }
  return {{}, true};
}

}  // namespace ibvs::servo
