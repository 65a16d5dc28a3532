// --teach's file replacement (replace_file.hpp) against what broke the old one: a full disk left
// a 0-byte config, a symlinked config became a regular file, the mode went from 0600 to 0644,
// and a planted `robot.ini.tmp` symlink redirected the write.
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "replace_file.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

namespace fs = std::filesystem;

std::string contents(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

/// A fresh directory for one test.
fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("ibvs_replace_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::size_t entries(const fs::path& dir) {
  return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(ReplaceFile, KeepsTheModeAndUpdatesASymlinksTarget) {
  const fs::path d = scratch("mode");
  write(d / "robot.ini", "old\n");
  ::chmod((d / "robot.ini").c_str(), 0600);
  fs::create_symlink("robot.ini", d / "link.ini");
  const servo::ReplaceResult r = servo::replace_file((d / "link.ini").string(), "new\n");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.replaced);
  EXPECT_TRUE(fs::is_symlink(d / "link.ini")) << "the link stays a link";
  EXPECT_EQ(contents(d / "robot.ini"), "new\n");
  struct stat st {};
  ASSERT_EQ(::stat((d / "robot.ini").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  EXPECT_EQ(entries(d), 2u) << "no temporary file left";
}

TEST(ReplaceFile, RefusesToSplitHardLinks) {
  const fs::path d = scratch("hard");
  write(d / "robot.ini", "old\n");
  fs::create_hard_link(d / "robot.ini", d / "copy.ini");
  const servo::ReplaceResult r = servo::replace_file((d / "robot.ini").string(), "new\n");
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.replaced);
  EXPECT_NE(r.error.find("hard links"), std::string::npos) << r.error;
  EXPECT_EQ(contents(d / "copy.ini"), "old\n");
}

TEST(ReplaceFile, APlantedTemporaryNameRedirectsNothing) {
  const fs::path d = scratch("planted");
  write(d / "robot.ini", "old\n");
  write(d / "victim", "precious\n");
  fs::create_symlink(d / "victim", d / "robot.ini.tmp");  // the old code's fixed name
  ASSERT_TRUE(servo::replace_file((d / "robot.ini").string(), "new\n").ok());
  EXPECT_EQ(contents(d / "victim"), "precious\n");
  EXPECT_EQ(contents(d / "robot.ini"), "new\n");
}

// A write that fails part way (here the file-size limit, as a full disk would): the original is
// untouched, nothing is left behind, and the error says so.
TEST(ReplaceFile, AFailedWriteLeavesTheOriginalAndNoTemporaryFile) {
  const fs::path d = scratch("full");
  write(d / "robot.ini", "old contents\n");
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const servo::ReplaceResult r =
      servo::replace_file((d / "robot.ini").string(), std::string(100000, 'x'));
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.replaced);
  EXPECT_NE(r.error.find("cannot write"), std::string::npos) << r.error;
  EXPECT_EQ(contents(d / "robot.ini"), "old contents\n");
  EXPECT_EQ(entries(d), 1u) << "no temporary file left";
}

}  // namespace
}  // namespace ibvs::test
