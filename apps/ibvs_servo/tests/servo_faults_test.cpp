// The fault-injection suite (ctest label `faults`): ibvs_servo and ibvs_detect_dots run as a robot
// builder runs them, with each fault of issue #25 injected from outside, and judged on what the
// program cannot misreport: the bytes on the wire (the test holds the far end of the serial
// link, a pseudo-terminal, as a motor controller would), the files on disk and the exit status.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <ibvs/hal/protocol.hpp>
#include <ibvs/linux/pseudo_terminal.hpp>

#include "servo_config.hpp"

namespace {

namespace fs = std::filesystem;
namespace p = ibvs::hal::protocol;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

const std::string kServo = IBVS_SERVO_PROGRAM;
const std::string kDetectDots = IBVS_DETECT_DOTS_PROGRAM;
const std::string kExample = IBVS_SERVO_EXAMPLE_CONFIG;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// A fresh directory per test, removed afterwards.
fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("ibvs_faults_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct Outcome {
  int exit_code = -1;  ///< -1 when killed by a signal
  int killed_by = 0;   ///< the signal that ended it, if one did
  std::string out, err;
};

/// A program started with stdout and stderr in files under `dir`. `in_child` runs between fork
/// and exec (resource limits).
class Program {
 public:
  Program(const std::vector<std::string>& argv, const fs::path& dir,
          const std::function<void()>& in_child = {})
      : out_(dir / "stdout.txt"), err_(dir / "stderr.txt") {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      const int o = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(o, 1);
      ::dup2(e, 2);
      if (in_child) in_child();
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  ~Program() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  void signal(int number) const { ::kill(pid_, number); }

  /// Waits for the end; a program still running after `patience` is killed and reported so.
  Outcome finish(std::chrono::seconds patience = 60s) {
    Outcome r;
    int status = 0;
    const auto deadline = Clock::now() + patience;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (Clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        ADD_FAILURE() << "still running after " << patience.count() << " s: killed";
        break;
      }
      std::this_thread::sleep_for(10ms);
    }
    reaped_ = true;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.killed_by = WTERMSIG(status);
    r.out = read_text(out_);
    r.err = read_text(err_);
    return r;
  }

 private:
  fs::path out_, err_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

Outcome run(const std::vector<std::string>& argv, const fs::path& dir,
            const std::function<void()>& in_child = {}) {
  Program program(argv, dir, in_child);
  return program.finish();
}

/// The motor controller's end of the link: every frame that arrives, with its arrival time.
class Wire {
 public:
  struct Arrival {
    Clock::time_point at;
    p::Frame frame;
  };

  Wire() { EXPECT_EQ(pty_.open(), ibvs::hal::IoStatus::ok); }
  const std::string& path() const { return pty_.slave_path(); }

  /// Reads for `span`, or until the servo side closes the link.
  void read_for(Clock::duration span) {
    const auto until = Clock::now() + span;
    while (!closed_ && Clock::now() < until) read_once(until);
  }
  /// Reads until the servo side closes the link (the program ended), at most `patience`.
  void read_until_closed(Clock::duration patience = 20s) {
    read_for(patience);
    EXPECT_TRUE(closed_) << "the link was still open after the program should have ended";
  }

  const std::vector<Arrival>& commands() const { return commands_; }
  bool last_is_stop() const {
    return !commands_.empty() && (commands_.back().frame.flags & p::flag::stop) != 0;
  }

 private:
  void read_once(Clock::time_point until) {
    std::array<std::uint8_t, 256> chunk{};
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(until - Clock::now());
    const ibvs::hal::IoResult r = pty_.master().read(chunk, std::max(left, 0ns));
    if (r.status == ibvs::hal::IoStatus::disconnected) {
      if (opened_) closed_ = true;
      std::this_thread::sleep_for(5ms);  // not opened yet: the program is starting
      return;
    }
    for (std::size_t i = 0; i < r.bytes; ++i) {
      p::Frame f;
      if (decoder_.push(chunk[i], f) && f.type == p::FrameType::wheel_command)
        commands_.push_back({Clock::now(), f});
    }
    if (r.bytes > 0 && !opened_) {
      opened_ = true;
      pty_.release_slave();  // from now on the program closing the link is a hang-up
    }
  }

  ibvs::linux_hal::PseudoTerminal pty_;
  p::Decoder decoder_{};
  std::vector<Arrival> commands_;
  bool opened_ = false, closed_ = false;
};

double largest_speed(const p::Frame& f) {
  return std::max(std::abs(p::from_counts<double>(f.right)),
                  std::abs(p::from_counts<double>(f.left)));
}

/// A CSV log is whole: it ends with a newline and every line has the header's number of fields.
void expect_complete_csv(const fs::path& path) {
  const std::string text = read_text(path);
  ASSERT_FALSE(text.empty()) << path;
  EXPECT_EQ(text.back(), '\n') << "the log ends inside a line";
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  const auto fields = std::count(line.begin(), line.end(), ',');
  int n = 1;
  while (std::getline(lines, line)) {
    ++n;
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), fields) << "line " << n << ": " << line;
  }
  EXPECT_GT(n, 10) << "the log has hardly any periods";
}

std::vector<std::string> bench_run(const Wire& wire, const fs::path& log) {
  return {kServo,  "--config", kExample,  "--serial",   wire.path(),
          "--log", log,        "--quiet", "--duration", "1000"};
}

// --- Every catchable terminating signal, at a random moment while driving -------------------

class EverySignal : public ::testing::TestWithParam<int> {};

TEST_P(EverySignal, EndsWithAStopFrameOnTheWireAndACompleteLog) {
  const int sig = GetParam();
  const fs::path dir = scratch(std::string("sig") + sigabbrev_np(sig));
  std::mt19937 rng(std::uint32_t(1000 + sig));
  const double after = std::uniform_real_distribution<double>(0.8, 2.5)(rng);
  Wire wire;
  Program servo(bench_run(wire, dir / "log.csv"), dir);
  wire.read_for(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(after)));
  servo.signal(sig);
  wire.read_until_closed();
  const Outcome r = servo.finish();
  EXPECT_EQ(r.exit_code, 0) << "after " << after << " s\n" << r.out << r.err;
  EXPECT_NE(r.out.find(std::string("stop requested by SIG") + sigabbrev_np(sig)), std::string::npos)
      << r.out;
  ASSERT_GE(wire.commands().size(), 10u) << "the loop hardly ran before the signal";
  EXPECT_TRUE(std::any_of(wire.commands().begin(), wire.commands().end(),
                          [](const Wire::Arrival& a) { return largest_speed(a.frame) > 1; }))
      << "the wheels never turned: the signal did not come while driving";
  EXPECT_TRUE(wire.last_is_stop()) << "the last frame on the wire commands the wheels to turn";
  expect_complete_csv(dir / "log.csv");
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Faults, EverySignal,
                         ::testing::Values(SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2,
                                           SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU, SIGXFSZ, SIGPWR),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string("SIG") + sigabbrev_np(i.param);
                         });

// --- SIGSTOP / SIGCONT: after the stall the wheels start from rest ---------------------------

TEST(StoppedProcess, StartsTheWheelsFromRestWithinTheAccelerationLimit) {
  const fs::path dir = scratch("stop_cont");
  const ibvs::servo::ConfigResult config = ibvs::servo::load_config(kExample);
  ASSERT_TRUE(config.ok());
  const double step = config.config.limits.max_acceleration / config.config.fps;  // per period
  Wire wire;
  Program servo(bench_run(wire, dir / "log.csv"), dir);
  wire.read_for(2s);
  servo.signal(SIGSTOP);
  std::this_thread::sleep_for(600ms);  // three watchdog times: the controller has stopped
  const auto resumed = Clock::now();
  servo.signal(SIGCONT);
  wire.read_for(1s);
  servo.signal(SIGTERM);
  wire.read_until_closed();
  const Outcome r = servo.finish();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("stalls [1-9]"))) << r.out;
  const auto& c = wire.commands();
  const auto first_after =
      std::find_if(c.begin(), c.end(), [&](const Wire::Arrival& a) { return a.at >= resumed; });
  ASSERT_GE(c.end() - first_after, 3) << "too few frames after SIGCONT";
  ASSERT_GT(first_after - c.begin(), 0);
  const double before = largest_speed((first_after - 1)->frame);
  EXPECT_GT(before, 3 * step) << "the wheels were not turning fast enough to see a jump";
  // The first frame may be the one the stopped process had computed before the stop; the one
  // after it is the restarted law's first, from rest.
  const double a = largest_speed(first_after->frame), b = largest_speed((first_after + 1)->frame);
  EXPECT_TRUE(a <= 1.01 * step || b <= 1.01 * step)
      << "after the stall: " << a << " then " << b << " rad/s, where one period from rest allows "
      << step << " (before the stall: " << before << ")";
  EXPECT_TRUE(wire.last_is_stop());
  expect_complete_csv(dir / "log.csv");
  fs::remove_all(dir);
}

// --- --teach: files on a full disk, behind links, and next to planted names ------------------

std::vector<std::string> teach(const fs::path& config) {
  return {kServo, "--config", config.string(), "--teach"};
}

/// Files in `dir`, by name.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

// The new contents cannot be written: the original stays byte for byte, no temporary file is
// left, and the exit status says so. Root gets a full tmpfs; anyone a file-size limit.
TEST(TeachOnAFullDisk, LeavesTheConfigurationAndNoTemporaryFile) {
  const fs::path dir = scratch("full");
  const std::string original = read_text(kExample);
  const fs::path disk = dir / "disk";
  fs::create_directories(disk);
  const bool tmpfs = ::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=16k") == 0;
  const fs::path config = disk / "robot.ini", work = dir / "work";
  fs::create_directories(work);
  write_text(config, original);
  if (tmpfs) {  // fill the disk up
    std::ofstream filler(disk / "filler", std::ios::binary);
    const std::string block(1024, 'x');
    for (int i = 0; i < 64 && filler; ++i)
      filler.write(block.data(), std::streamsize(block.size()));
  }
  const Outcome r = run(teach(config), work, [tmpfs] {
    if (tmpfs) return;
    const rlimit limit{1024, 1024};  // below the configuration's 4 KiB: the write fails part way
    ::setrlimit(RLIMIT_FSIZE, &limit);
  });
  EXPECT_EQ(r.exit_code, 1) << (tmpfs ? "tmpfs" : "RLIMIT_FSIZE") << "\n" << r.out << r.err;
  EXPECT_NE(r.err.find("is unchanged"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(config), original);
  const std::vector<std::string> expected = tmpfs ? std::vector<std::string>{"filler", "robot.ini"}
                                                  : std::vector<std::string>{"robot.ini"};
  EXPECT_EQ(listing(disk), expected);
  if (tmpfs) {
    EXPECT_EQ(::umount2(disk.c_str(), MNT_DETACH), 0);
  }
  fs::remove_all(dir);
}

TEST(TeachThroughASymlink, UpdatesTheTargetAndKeepsItsMode) {
  const fs::path dir = scratch("symlink");
  fs::create_directories(dir / "real");
  const fs::path target = dir / "real" / "robot.ini", link = dir / "robot.ini";
  write_text(target, read_text(kExample));
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write);
  fs::create_symlink(target, link);
  const Outcome r = run(teach(link), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(fs::read_symlink(link), target);
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_NE(read_text(target), read_text(kExample)) << "the taught dots were not written";
  EXPECT_EQ(run({kServo, "--config", link, "--print-config"}, dir).exit_code, 0);
  fs::remove_all(dir);
}

TEST(TeachAHardLinkedConfiguration, IsRefusedAndChangesNothing) {
  const fs::path dir = scratch("hardlink");
  const fs::path a = dir / "robot.ini", b = dir / "copy.ini";
  write_text(a, read_text(kExample));
  fs::create_hard_link(a, b);
  const Outcome r = run(teach(a), dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("hard links"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(a), read_text(kExample));
  EXPECT_EQ(fs::hard_link_count(a), 2u);
  fs::remove_all(dir);
}

TEST(TeachNextToPlantedTemporaryNames, WritesNothingThroughThem) {
  const fs::path dir = scratch("planted");
  const fs::path config = dir / "robot.ini", victim = dir / "victim";
  write_text(config, read_text(kExample));
  write_text(victim, "precious\n");
  for (const char* name : {"robot.ini.tmp", ".robot.ini.tmp", "robot.ini~", ".robot.ini.XXXXXX"})
    fs::create_symlink(victim, dir / name);
  const Outcome r = run(teach(config), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_text(victim), "precious\n");
  EXPECT_FALSE(fs::is_symlink(config));
  EXPECT_EQ(listing(dir).size(), 8u) << "a temporary file was left (or a planted name removed); "
                                        "expected the config, the victim, 4 links, stdout, stderr";
  fs::remove_all(dir);
}

std::string example_with_calibration_file(const std::string& file);

// A relative calibration file is read next to the configuration, also when --teach reads the
// updated file back, whatever the working directory.
TEST(TeachWithACalibrationFile, ReadsItNextToTheConfiguration) {
  const fs::path dir = scratch("calibrated");
  fs::create_directories(dir / "work");
  write_text(dir / "ost.yaml",
             "image_width: 640\nimage_height: 480\n"
             "camera_matrix: {rows: 3, cols: 3, data: [600, 0, 320, 0, 600, 240, 0, 0, 1]}\n"
             "distortion_model: plumb_bob\n"
             "distortion_coefficients: {rows: 1, cols: 5, data: [-0.2, 0.05, 0, 0, 0]}\n");
  write_text(dir / "robot.ini", example_with_calibration_file("ost.yaml"));
  const Outcome r = run(teach(dir / "robot.ini"), dir / "work");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(read_text(dir / "robot.ini").find("taught by ibvs_servo --teach"), std::string::npos);
  const Outcome print =
      run({kServo, "--config", dir / "robot.ini", "--print-config"}, dir / "work");
  EXPECT_EQ(print.exit_code, 0) << print.err;
  EXPECT_NE(print.out.find("distortion = -0.2 0.05 0 0 0"), std::string::npos) << print.out;
  fs::remove_all(dir);
}

// --- Hostile configurations and command lines: a named refusal, exit status 2 ----------------

/// The example configuration with the line `key = ...` replaced by `replacement`.
std::string example_with(const std::string& key, const std::string& replacement) {
  const std::string text = read_text(kExample);
  const std::regex line("(^|\n)" + key + " = [^\n]*");
  EXPECT_TRUE(std::regex_search(text, line)) << key;
  return std::regex_replace(text, line, "$1" + replacement,
                            std::regex_constants::format_first_only);
}

/// The example configuration with its camera from `file` instead of px ... distortion_model.
std::string example_with_calibration_file(const std::string& file) {
  std::string text = read_text(kExample);
  for (const char* key : {"px", "py", "u0", "v0", "distortion_model"})
    text = std::regex_replace(text, std::regex(std::string("\n") + key + " = [^\n]*"), "");
  return std::regex_replace(text, std::regex("\\[camera\\]\n"),
                            "[camera]\ncalibration_file = " + file + "\n");
}

struct HostileConfig {
  std::string name;
  std::function<fs::path(const fs::path& dir)> make;  ///< writes the input, gives its path
  std::string expected;                               ///< in stderr
};

fs::path written(const fs::path& dir, const std::string& text) {
  write_text(dir / "hostile.ini", text);
  return dir / "hostile.ini";
}

std::function<fs::path(const fs::path&)> replaced(const std::string& key, const std::string& by) {
  return [key, by](const fs::path& dir) { return written(dir, example_with(key, by)); };
}

std::vector<HostileConfig> hostile_configs() {
  return {
      {"DevZero", [](const fs::path&) { return fs::path("/dev/zero"); }, "not a regular file"},
      {"Directory", [](const fs::path& dir) { return dir; }, "not a regular file"},
      {"TwoMebibytes", [](const fs::path& dir) { return written(dir, std::string(2 << 20, '#')); },
       "larger than 1 MiB"},
      {"FortyThousandDuplicateKeys",
       [](const fs::path& dir) {
         std::string t = "[robot]\n";
         for (int i = 0; i < 40000; ++i) t += "wheel_radius = 0.03\n";
         return written(dir, t);
       },
       "given twice"},
      {"WheelRadiusBeyondFloat", replaced("wheel_radius", "wheel_radius = 1e39"), "wheel_radius"},
      {"BaudBeyond32Bits", replaced("baud", "baud = 4295082496"), "baud"},
      {"BaudTooSlowForTheFrames", replaced("baud", "baud = 1200"), "baud"},
      {"WheelSpeedBeyondTheProtocol", replaced("max_wheel_speed", "max_wheel_speed = 40"),
       "32.767"},
      {"InfiniteWheelSpeed", replaced("max_wheel_speed", "max_wheel_speed = inf"),
       "max_wheel_speed"},
      {"GainThatTurnsNegative", replaced("gain", "adaptive_gain = 0.1 1 1"), "gain"},
      {"HugeTimeout", replaced("camera_timeout", "camera_timeout = 1e300"), "camera_timeout"},
      {"HugeFrame", replaced("width", "width = 100000"), "4096"},
      {"HugeFrameRate", replaced("fps", "fps = 1000"), "fps"},
      {"NotANumber", replaced("wheel_separation", "wheel_separation = nan"), "wheel_separation"},
      {"CalibrationFileIsAFifo",
       [](const fs::path& dir) {
         EXPECT_EQ(::mkfifo((dir / "ost.yaml").c_str(), 0600), 0);
         return written(dir, example_with_calibration_file("ost.yaml"));
       },
       "not a regular file"},
      {"CalibrationFileNestedTooDeep",
       [](const fs::path& dir) {
         write_text(dir / "ost.yaml", std::string(100000, '[') + std::string(100000, ']'));
         return written(dir, example_with_calibration_file("ost.yaml"));
       },
       "not_yaml"},
  };
}

void PrintTo(const HostileConfig& c, std::ostream* os) { *os << c.name; }

class HostileConfiguration : public ::testing::TestWithParam<HostileConfig> {};

TEST_P(HostileConfiguration, IsRefusedWithItsName) {
  const fs::path dir = scratch("config_" + GetParam().name);
  const Outcome r = run({kServo, "--config", GetParam().make(dir), "--print-config"}, dir);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err.substr(0, 2000);
  EXPECT_NE(r.err.find(GetParam().expected), std::string::npos) << r.err.substr(0, 2000);
  EXPECT_LT(std::count(r.err.begin(), r.err.end(), '\n'), 30) << "a flood of errors";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Faults, HostileConfiguration, ::testing::ValuesIn(hostile_configs()),
                         [](const ::testing::TestParamInfo<HostileConfig>& i) {
                           return i.param.name;
                         });

TEST(HostileCommandLine, HugeNumbersAreRefused) {
  const fs::path dir = scratch("command_line");
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"--sim-hide-dot", "1@1e308"},
                                             {"--duration", "1e308"},
                                             {"--duration", "-1"},
                                             {"--goal-tolerance", "nan"},
                                             {"--realtime=1e9"},
                                             {"--sim-drop-frames", "1"},
                                             {"--sim-kill-controller", "inf"}}) {
    std::vector<std::string> argv{kServo};
    argv.insert(argv.end(), args.begin(), args.end());
    const Outcome r = run(argv, dir);
    EXPECT_EQ(r.exit_code, 2) << args.front() << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(args.front().substr(0, args.front().find('='))), std::string::npos)
        << r.err;
  }
  fs::remove_all(dir);
}

// --- Hostile PGM headers: refused before anything big is allocated -------------------------

TEST(HostilePgm, IsRefusedWithinA256MiBAddressSpace) {
  const fs::path dir = scratch("pgm");
  const std::string pixels(100, '\x80');
  const std::vector<std::pair<std::string, std::string>> files{
      {"huge_header.pgm", "P5\n65535 65535\n255\n" + pixels},  // 4.3 GB promised, 100 B given
      {"overflowing.pgm", "P5\n99999999999999999999 2\n255\n" + pixels},
      {"negative.pgm", "P5\n-640 480\n255\n" + pixels},
      {"zero_maxval.pgm", "P5\n10 10\n0\n" + pixels},
      {"wide_maxval.pgm", "P5\n10 10\n65535\n" + pixels},
      {"not_a_pgm.pgm", "P6\n10 10\n255\n" + pixels},
      {"empty.pgm", ""},
  };
  for (const auto& [name, text] : files) {
    write_text(dir / name, text);
    const Outcome r = run({kDetectDots, "--out", dir.string(), (dir / name).string()}, dir, [] {
      const rlimit limit{256ull << 20, 256ull << 20};
      ::setrlimit(RLIMIT_AS, &limit);
    });
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.out << r.err;
    EXPECT_EQ(r.killed_by, 0) << name;
    EXPECT_NE(r.err.find(name), std::string::npos)
        << name << ": the error names no file: " << r.err;
  }
  fs::remove_all(dir);
}

// --- The log ----------------------------------------------------------------------------------

TEST(LogOnAFullDevice, EndsTheRunWithAStopAndStatusOne) {
  const fs::path dir = scratch("log_full");
  Wire wire;
  Program servo({kServo, "--config", kExample, "--serial", wire.path(), "--log", "/dev/full",
                 "--quiet", "--duration", "1000"},
                dir);
  wire.read_until_closed();
  const Outcome r = servo.finish();
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot write the log /dev/full"), std::string::npos) << r.err;
  EXPECT_TRUE(wire.last_is_stop());
  fs::remove_all(dir);
}

// --- A V4L2 camera: the fake capture device of tests/hal/fake_v4l2.cpp, preloaded ------------

#ifdef IBVS_FAKE_V4L2_LIBRARY
/// ibvs_servo on the fake camera, 20 px to the right of the example's target, with `faults`
/// (fake_v4l2.cpp's list), on `wire`, for at most `duration` seconds.
Outcome run_on_fake_camera(const std::string& faults, Wire& wire, const fs::path& dir,
                           const std::string& duration) {
  Program servo({kServo, "--config", kExample, "--camera", "/ibvs-fake/video0", "--serial",
                 wire.path(), "--log", dir / "log.csv", "--quiet", "--duration", duration},
                dir, [&faults] {
                  ::setenv("LD_PRELOAD", IBVS_FAKE_V4L2_LIBRARY, 1);
                  ::setenv("IBVS_FAKE_V4L2_DEVICE", "/ibvs-fake/video0", 1);
                  ::setenv("IBVS_FAKE_V4L2_DOTS", "280 180 400 180 400 300 280 300", 1);
                  ::setenv("IBVS_FAKE_V4L2_FAULTS", faults.c_str(), 1);
                });
  wire.read_until_closed();
  return servo.finish();
}

/// The log's rows as (t, frame, outcome, camera).
struct LogRow {
  double t;
  long frame;
  std::string outcome, camera;
};
std::vector<LogRow> log_rows(const fs::path& path) {
  std::istringstream lines(read_text(path));
  std::string line;
  std::getline(lines, line);  // the header: t,frame,outcome,camera,...
  std::vector<LogRow> rows;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string t, frame, outcome, camera;
    std::getline(fields, t, ',');
    std::getline(fields, frame, ',');
    std::getline(fields, outcome, ',');
    std::getline(fields, camera, ',');
    rows.push_back({std::stod(t), std::stol(frame), outcome, camera});
  }
  return rows;
}

TEST(FakeCamera, FramesInOrderThenAStallGivesTheTimeoutStop) {
  const fs::path dir = scratch("fake_stall");
  Wire wire;
  const Outcome r = run_on_fake_camera("stall@45", wire, dir, "3");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<LogRow> rows = log_rows(dir / "log.csv");
  ASSERT_GE(rows.size(), 60u);
  for (std::size_t i = 0; i < 45; ++i) {  // one period per frame, in order
    EXPECT_EQ(rows[i].frame, long(i));
    EXPECT_EQ(rows[i].outcome, "driving") << i;
  }
  EXPECT_NEAR((rows[44].t - rows[4].t) / 40, 1.0 / 30, 2e-3) << "at the camera's 30 frames/s";
  int stopped = 0;
  for (std::size_t i = 45; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].camera, "timeout") << i;
    if (i > 45) {
      EXPECT_NEAR(rows[i].t - rows[i - 1].t, 0.1, 0.05) << "robot.ini: camera_timeout";
    }
    stopped += rows[i].outcome == "camera_stopped";
  }
  EXPECT_EQ(stopped, int(rows.size()) - 45);
  ASSERT_GE(wire.commands().size(), 60u);
  EXPECT_GT(largest_speed(wire.commands()[40].frame), 1) << "the wheels turned before the stall";
  for (std::size_t i = 46; i < wire.commands().size(); ++i)
    EXPECT_EQ(largest_speed(wire.commands()[i].frame), 0) << "command " << i << " after the stall";
  EXPECT_TRUE(wire.last_is_stop());
  fs::remove_all(dir);
}

TEST(FakeCamera, AnUnpluggedCameraEndsTheRunWithTheWheelsStopped) {
  const fs::path dir = scratch("fake_unplug");
  Wire wire;
  const Outcome r = run_on_fake_camera("unplug@40", wire, dir, "30");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("camera lost: disconnected (wheels stopped)"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("ended: camera_lost after 1."), std::string::npos) << r.out;
  ASSERT_GE(wire.commands().size(), 40u);
  EXPECT_GT(largest_speed(wire.commands()[35].frame), 1);
  EXPECT_TRUE(wire.last_is_stop());
  EXPECT_EQ(largest_speed(wire.commands().back().frame), 0);
  expect_complete_csv(dir / "log.csv");
  fs::remove_all(dir);
}
#endif

}  // namespace
