// ibvs_servo's configuration file: robot, camera intrinsics and lens, camera mount, law, target
// and link, in a small INI dialect (documented in apps/ibvs_servo/robot.ini); the camera may come
// from an OpenCV or ROS calibration file instead (calibration_file.hpp). Parsing happens once at
// start-up, so it may allocate; it never throws for bad input: every problem is an error with
// its line number, and an unknown section or key is an error (a typo must not silently fall
// back to a default).
#pragma once

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <ibvs/calibration/calibration_file.hpp>
#include <ibvs/camera.hpp>
#include <ibvs/gain.hpp>
#include <ibvs/hal/protocol.hpp>
#include <ibvs/ibvs_law.hpp>
#include <ibvs/kinematics.hpp>
#include <ibvs/law_type.hpp>
#include <ibvs/lens_distortion.hpp>
#include <ibvs/limits.hpp>
#include <ibvs/linux/v4l2_camera.hpp>
#include <ibvs/loop/tracked_features.hpp>
#include <ibvs/number_text.hpp>
#include <ibvs/park/parking.hpp>
#include <ibvs/pose/target_layout.hpp>
#include <ibvs/text_file.hpp>
#include <ibvs/twist.hpp>

namespace ibvs::servo {

inline constexpr int kDots = 4;
inline constexpr double kProtocolMaxWheelSpeed =
    double(hal::protocol::max_raw_speed) / hal::protocol::counts_per_rad_s;  ///< [rad/s] 32.767
inline constexpr int kMaxFrameSide = linux_hal::max_frame_side;              ///< [pixel] 4096
inline constexpr int kMaxFps = 240;
inline constexpr unsigned kFrameBits = 120;  ///< a 12-byte frame, 10 bits a byte on the wire
inline constexpr double kMaxTimeout = 3600;  ///< [s]
inline constexpr double kMaxSeconds = 1e9;   ///< [s] the longest time the loop's clock takes

/// A time the configuration gives in seconds, as the loop's clock counts it: clamped to
/// 0 ... 1e9 s (NaN gives 0), so that the conversion never overflows.
inline std::chrono::nanoseconds nanoseconds_from_seconds(double seconds) {
  const double s = seconds > 0 ? std::min(seconds, kMaxSeconds) : 0.0;
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

struct ServoConfig {
  // [robot]
  DiffDrive<double> robot{0.03, 0.20};
  WheelLimits<double> limits{10.0, std::numeric_limits<double>::infinity()};
  // [camera]
  int width = 640;
  int height = 480;
  int fps = 30;
  Intrinsics<double> intrinsics{600.0, 600.0, 320.0, 240.0};
  LensDistortion<double> lens{};
  std::string calibration_file;  ///< where intrinsics and lens came from, if from a file
  // [mount]
  Vec3<double> mount_position{0.10, 0.0, 0.20};  ///< camera centre in the robot frame [m]
  double mount_tilt = 0.0;                       ///< optical axis below the horizontal [rad]
  // [law]
  LawType law_type = LawType::park;
  // ... type = ibvs
  InteractionModel interaction = InteractionModel::desired;
  Inversion inversion = Inversion::joint;
  Gain<double> gain = Gain<double>::constant(0.5);
  double smooth_start = 0.0;
  // ... type = park
  double position_tolerance = 0.005;  ///< [m] parked within this of the goal, along and across
  double heading_tolerance = 0.0087;  ///< [rad] ... and this of its heading (0.5°)
  double max_speed = 0.2;             ///< [m/s] forward or backward
  double pixel_sigma = 0.1;           ///< σ of a dot centre [pixel]: the pose's noise model
  double focal_sigma =
      0.2;  ///< σ of the focal lengths' relative error, re-estimated from views; 0 trusts them
  int command_delay = 1;  ///< frames between a command and the wheels following it
  // [target]
  bool has_target = false;  ///< false until dots are given (or taught)
  Features<double, kDots> target_pixels = Features<double, kDots>::Zero();
  Depths<double, kDots> target_depths = Depths<double, kDots>::Constant(1.0);
  /// The dots on the target [m], in the order of `dots`: right of and above any origin on the
  /// target's plane, the height measured from the wheel axle like mount.z (law.type = park).
  bool has_layout = false;
  Eigen::Matrix<double, 2, kDots> layout = Eigen::Matrix<double, 2, kDots>::Zero();
  // [link]
  unsigned baud = 115200;
  double camera_timeout = 0.1;  ///< [s] without a frame: stop
  double write_timeout = 0.02;  ///< [s] per wheel command
  // [sim]: the simulated world of --camera sim / --serial sim. The dots are where [target] says
  // the camera sees them from the goal pose (0, 0, 0), at their depths.
  Pose2<double> sim_start{-1.0, 0.25, -0.2};  ///< the robot's pose at t = 0 (x, y [m], θ [rad])
  double sim_dot_radius = 0.02;               ///< [m]
  double sim_noise = 2.0;                     ///< σ of the pixel noise [gray level]
  double sim_blur = 0.4;                      ///< σ of the optical blur [pixel]
  double sim_wheel_lag = 0.05;                ///< τ of the wheels' first-order lag [s]
  unsigned sim_seed = 1;                      ///< of the noise and of dropped frames

  /// s* (eq 47): the [target] dots, as the camera sees them, with the lens undone. parse_config
  /// refuses a target the lens model cannot undo.
  template <class T> Features<T, kDots> desired_features() const {
    Features<double, kDots> s;
    if (undistorted_features<double, kDots>(target_pixels, intrinsics, lens, s) !=
        UndistortStatus::ok)
      s.setZero();
    return s.cast<T>();
  }

  /// The [target] dots where an ideal pinhole would see them: what the pose estimator fits.
  template <class T> Features<T, kDots> pinhole_target_pixels() const {
    return intrinsics.pixel_features(desired_features<double>()).template cast<T>();
  }

  /// The tracker's frame size and the lens the loop's features are undistorted with.
  template <class T> loop::TrackedFeaturesOptions<T> tracking_options() const {
    loop::TrackedFeaturesOptions<T> o;
    o.capacity = {width, height};
    o.lens = lens.cast<T>();
    return o;
  }

  /// The mount as the law wants it: looking forward, tilted down by mount_tilt about the robot's
  /// y axis. Columns are the camera axes in the robot frame: x_c = −y_d, z_c = (cos t, 0, −sin t).
  CameraMount<double> mount() const {
    const double c = std::cos(mount_tilt), s = std::sin(mount_tilt);
    Mat3<double> r;
    r << 0.0, -s, c,     //
        -1.0, 0.0, 0.0,  //
        0.0, -c, -s;
    return {r, mount_position};
  }

  LawOptions<double> law_options() const {
    LawOptions<double> o;
    o.interaction = interaction;
    o.inversion = inversion;
    o.gain = gain;
    o.limits = limits;
    o.period = 1.0 / double(fps);
    o.smooth_start = smooth_start;
    return o;
  }

  /// Parking's configuration (law.type = park): the layout on a wall, the model above, and the
  /// goal left to Parking::goal_from_pixels on the [target] dots (teach by showing).
  template <class T> park::ParkingConfig<T, kDots> parking_config() const {
    park::ParkingConfig<T, kDots> p;
    p.layout = pose::TargetLayout<T, kDots>::on_wall(layout.cast<T>());
    p.robot = robot.cast<T>();
    p.mount = mount().cast<T>();
    p.camera = intrinsics.cast<T>();
    p.pose.pixel_sigma = T(pixel_sigma);
    p.focal_sigma = T(focal_sigma);
    p.law.period = T(1) / T(fps);
    p.law.limits = limits.cast<T>();
    p.law.image_width = width;
    p.law.image_height = height;
    p.law.position_tolerance = T(position_tolerance);
    p.law.heading_tolerance = T(heading_tolerance);
    p.law.max_speed = T(max_speed);
    p.law.creep_speed = std::min(p.law.creep_speed, p.law.max_speed);
    p.command_delay_frames = command_delay;
    return p;
  }

  bool operator==(const ServoConfig& o) const {
    return robot.wheel_radius == o.robot.wheel_radius &&
           robot.wheel_separation == o.robot.wheel_separation &&
           limits.max_speed == o.limits.max_speed &&
           limits.max_acceleration == o.limits.max_acceleration && width == o.width &&
           height == o.height && fps == o.fps && intrinsics.px == o.intrinsics.px &&
           intrinsics.py == o.intrinsics.py && intrinsics.u0 == o.intrinsics.u0 &&
           intrinsics.v0 == o.intrinsics.v0 && lens.model == o.lens.model && lens.k == o.lens.k &&
           mount_position == o.mount_position && mount_tilt == o.mount_tilt &&
           law_type == o.law_type && interaction == o.interaction && inversion == o.inversion &&
           position_tolerance == o.position_tolerance && heading_tolerance == o.heading_tolerance &&
           max_speed == o.max_speed && pixel_sigma == o.pixel_sigma &&
           focal_sigma == o.focal_sigma && command_delay == o.command_delay &&
           gain.at_zero == o.gain.at_zero && gain.at_infinity == o.gain.at_infinity &&
           gain.slope_at_zero == o.gain.slope_at_zero && smooth_start == o.smooth_start &&
           has_target == o.has_target &&
           (!has_target ||
            (target_pixels == o.target_pixels && target_depths == o.target_depths)) &&
           has_layout == o.has_layout && (!has_layout || layout == o.layout) && baud == o.baud &&
           camera_timeout == o.camera_timeout && write_timeout == o.write_timeout &&
           sim_start.x == o.sim_start.x && sim_start.y == o.sim_start.y &&
           sim_start.theta == o.sim_start.theta && sim_dot_radius == o.sim_dot_radius &&
           sim_noise == o.sim_noise && sim_blur == o.sim_blur && sim_wheel_lag == o.sim_wheel_lag &&
           sim_seed == o.sim_seed;
  }
};

struct ConfigError {
  int line = 0;  ///< 1-based; 0 for the file as a whole
  std::string message;
};

struct [[nodiscard]] ConfigResult {
  ServoConfig config;
  std::vector<ConfigError> errors;
  bool ok() const { return errors.empty(); }
};

namespace detail {

inline std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// The whitespace-separated words of `s`.
inline std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

/// Whether a finite value survives the board's float (ibvs::LoopScalar on the BBB): not beyond
/// ±3.4e38, and not so small that it becomes 0 or loses its precision (below 1.2e-38).
inline bool fits_float(double v) {
  const double a = std::abs(v);
  return a == 0 || (a <= double(std::numeric_limits<float>::max()) &&
                    a >= double(std::numeric_limits<float>::min()));
}

/// A real number, all of the word, that fits a float; "inf" only if allowed; never NaN.
[[nodiscard]] inline bool parse_real(std::string_view w, double& out, bool allow_infinity = false) {
  double v = 0;
  if (!ibvs::parse_real(w == "off" ? std::string_view("inf") : w, v, allow_infinity) ||
      (std::isfinite(v) && !fits_float(v)))
    return false;
  out = v;
  return true;
}

[[nodiscard]] inline bool parse_integer(std::string_view w, long& out) {
  long long v = 0;
  if (!ibvs::parse_integer(w, std::numeric_limits<long>::min(), std::numeric_limits<long>::max(),
                           v))
    return false;
  out = long(v);
  return true;
}

}  // namespace detail

/// Parses `text` on top of `defaults`: keys not given keep their default. A relative
/// camera.calibration_file is read from `directory` (the configuration file's).
inline ConfigResult parse_config(std::string_view text, const ServoConfig& defaults = {},
                                 const std::filesystem::path& directory = {}) {
  using detail::parse_real;
  ConfigResult result{defaults, {}};
  ServoConfig& c = result.config;
  auto error = [&](int line, std::string message) {
    result.errors.push_back({line, std::move(message)});
  };

  std::string section;
  std::set<std::string> seen;  // "section.key" already given
  bool dots_given = false;
  int calibration_line = 0, distortion_line = 0;
  std::vector<std::string_view> distortion_words;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (const auto hash = line.find_first_of("#;"); hash != std::string_view::npos)
      line = line.substr(0, hash);
    line = detail::trim(line);
    if (line.empty()) continue;
    if (line.front() == '[') {
      if (line.back() != ']') {
        error(line_no, "a section header must end with ']'");
        continue;
      }
      section = std::string(detail::trim(line.substr(1, line.size() - 2)));
      if (section != "robot" && section != "camera" && section != "mount" && section != "law" &&
          section != "target" && section != "link" && section != "sim") {
        error(line_no, "unknown section [" + section +
                           "] (known: robot, camera, mount, law, target, link, sim)");
      }
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string_view::npos) {
      error(line_no, "expected 'key = value'");
      continue;
    }
    const std::string key(detail::trim(line.substr(0, eq)));
    const std::string_view value = detail::trim(line.substr(eq + 1));
    if (section.empty()) {
      error(line_no, "'" + key + "' is outside any section");
      continue;
    }
    const std::string where = section + "." + key;
    if (!seen.insert(where).second) {
      error(line_no, "'" + where + "' is given twice");
      continue;
    }

    const auto w = detail::words(value);
    auto one_real = [&](double& out, bool allow_infinity = false) {
      if (w.size() != 1 || !parse_real(w[0], out, allow_infinity))
        error(line_no, "'" + where + "' wants one number" + (allow_infinity ? " or 'inf'" : "") +
                           " that a float holds (1.2e-38 ... 3.4e38), got '" + std::string(value) +
                           "'");
    };
    auto one_integer = [&](int& out) {
      long v = 0;
      if (w.size() != 1 || !detail::parse_integer(w[0], v) || v <= 0 || v > 100000)
        error(line_no,
              "'" + where + "' wants a positive integer, got '" + std::string(value) + "'");
      else
        out = int(v);
    };

    if (section == "robot" && key == "wheel_radius")
      one_real(c.robot.wheel_radius);
    else if (section == "robot" && key == "wheel_separation")
      one_real(c.robot.wheel_separation);
    else if (section == "robot" && key == "max_wheel_speed")
      one_real(c.limits.max_speed, true);
    else if (section == "robot" && key == "max_wheel_acceleration")
      one_real(c.limits.max_acceleration, true);
    else if (section == "camera" && key == "width")
      one_integer(c.width);
    else if (section == "camera" && key == "height")
      one_integer(c.height);
    else if (section == "camera" && key == "fps")
      one_integer(c.fps);
    else if (section == "camera" && key == "px")
      one_real(c.intrinsics.px);
    else if (section == "camera" && key == "py")
      one_real(c.intrinsics.py);
    else if (section == "camera" && key == "u0")
      one_real(c.intrinsics.u0);
    else if (section == "camera" && key == "v0")
      one_real(c.intrinsics.v0);
    else if (section == "camera" && key == "distortion_model") {
      if (value == "none")
        c.lens = {};
      else if (value == "brown_conrady")
        c.lens.model = DistortionModel::brown_conrady;
      else if (value == "equidistant")
        c.lens.model = DistortionModel::equidistant;
      else
        error(line_no, "'camera.distortion_model' is none, brown_conrady or equidistant, got '" +
                           std::string(value) + "'");
    } else if (section == "camera" && key == "distortion") {
      distortion_words = w;
      distortion_line = line_no;
    } else if (section == "camera" && key == "calibration_file") {
      if (value.empty()) error(line_no, "'camera.calibration_file' wants a path");
      c.calibration_file = std::string(value);
      calibration_line = line_no;
    } else if (section == "mount" && key == "x")
      one_real(c.mount_position.x());
    else if (section == "mount" && key == "y")
      one_real(c.mount_position.y());
    else if (section == "mount" && key == "z")
      one_real(c.mount_position.z());
    else if (section == "mount" && key == "tilt")
      one_real(c.mount_tilt);
    else if (section == "law" && key == "type") {
      if (!parse_law_type(value, c.law_type))
        error(line_no, "'law.type' is ibvs or park, got '" + std::string(value) + "'");
    } else if (section == "law" && key == "position_tolerance")
      one_real(c.position_tolerance);
    else if (section == "law" && key == "heading_tolerance")
      one_real(c.heading_tolerance);
    else if (section == "law" && key == "max_speed")
      one_real(c.max_speed);
    else if (section == "law" && key == "pixel_sigma")
      one_real(c.pixel_sigma);
    else if (section == "law" && key == "focal_sigma")
      one_real(c.focal_sigma);
    else if (section == "law" && key == "command_delay") {
      long v = -1;
      if (w.size() != 1 || !detail::parse_integer(w[0], v) || v < 0 ||
          v > park::Parking<double, kDots>::max_delay)
        error(line_no, "'law.command_delay' wants an integer 0 ... " +
                           std::to_string(park::Parking<double, kDots>::max_delay) + " [frames]");
      else
        c.command_delay = int(v);
    } else if (section == "law" && key == "interaction") {
      if (value == "desired")
        c.interaction = InteractionModel::desired;
      else if (value == "current")
        c.interaction = InteractionModel::current;
      else if (value == "mean")
        c.interaction = InteractionModel::mean;
      else
        error(line_no,
              "'law.interaction' is desired, current or mean, got '" + std::string(value) + "'");
    } else if (section == "law" && key == "inversion") {
      if (value == "joint")
        c.inversion = Inversion::joint;
      else if (value == "factored")
        c.inversion = Inversion::factored;
      else
        error(line_no, "'law.inversion' is joint or factored, got '" + std::string(value) + "'");
    } else if (section == "law" && key == "gain") {
      double l = 0;
      one_real(l);
      c.gain = Gain<double>::constant(l);
    } else if (section == "law" && key == "adaptive_gain") {
      double v[3] = {0, 0, 0};
      bool ok = w.size() == 3;
      for (std::size_t i = 0; ok && i < 3; ++i) ok = parse_real(w[i], v[i]);
      if (!ok)
        error(line_no, "'law.adaptive_gain' wants three numbers: λ0 λ∞ λ'0, got '" +
                           std::string(value) + "'");
      else
        c.gain = Gain<double>::adaptive(v[0], v[1], v[2]);
    } else if (section == "law" && key == "smooth_start")
      one_real(c.smooth_start);
    else if (section == "target" && key == "dots") {
      Features<double, kDots> dots;
      bool ok = w.size() == 2 * kDots;
      for (std::size_t i = 0; ok && i < w.size(); ++i) ok = parse_real(w[i], dots(int(i)));
      if (!ok)
        error(line_no, "'target.dots' wants 8 numbers: u1 v1 u2 v2 u3 v3 u4 v4 [pixel]");
      else {
        c.target_pixels = dots;
        dots_given = true;
      }
    } else if (section == "target" && key == "layout") {
      Eigen::Matrix<double, 2, kDots> l;
      bool ok = w.size() == 2 * kDots;
      for (std::size_t i = 0; ok && i < w.size(); ++i) ok = parse_real(w[i], l(int(i)));
      if (!ok)
        error(line_no, "'target.layout' wants 8 numbers: right1 up1 ... right4 up4 [m]");
      else {
        c.layout = l;
        c.has_layout = true;
      }
    } else if (section == "target" && key == "depth") {
      bool ok = w.size() == 1 || w.size() == std::size_t(kDots);
      double z[kDots] = {};
      for (std::size_t i = 0; ok && i < w.size(); ++i) ok = parse_real(w[i], z[i]);
      if (!ok)
        error(line_no, "'target.depth' wants 1 or 4 numbers [m]");
      else
        for (int i = 0; i < kDots; ++i) c.target_depths(i) = w.size() == 1 ? z[0] : z[i];
    } else if (section == "link" && key == "baud") {
      long b = 0;
      if (w.size() != 1 || !detail::parse_integer(w[0], b) || b <= 0 || b > 4000000)
        error(line_no, "'link.baud' wants a rate in bits per second, 1 ... 4000000");
      else
        c.baud = unsigned(b);
    } else if (section == "link" && key == "camera_timeout")
      one_real(c.camera_timeout);
    else if (section == "link" && key == "write_timeout")
      one_real(c.write_timeout);
    else if (section == "sim" && key == "start") {
      double v[3] = {0, 0, 0};
      bool ok = w.size() == 3;
      for (std::size_t i = 0; ok && i < 3; ++i) ok = parse_real(w[i], v[i]);
      if (!ok)
        error(line_no, "'sim.start' wants three numbers: x y theta [m, m, rad]");
      else
        c.sim_start = {v[0], v[1], v[2]};
    } else if (section == "sim" && key == "dot_radius")
      one_real(c.sim_dot_radius);
    else if (section == "sim" && key == "noise")
      one_real(c.sim_noise);
    else if (section == "sim" && key == "blur")
      one_real(c.sim_blur);
    else if (section == "sim" && key == "wheel_lag")
      one_real(c.sim_wheel_lag);
    else if (section == "sim" && key == "seed") {
      std::uint64_t v = 0;  // long is 32 bits on the board
      const bool one = w.size() == 1;
      const auto [p, ec] = one ? std::from_chars(w[0].data(), w[0].data() + w[0].size(), v)
                               : std::from_chars_result{};
      if (!one || ec != std::errc() || p != w[0].data() + w[0].size() || v > 0xffffffffu)
        error(line_no, "'sim.seed' wants an integer 0 ... 4294967295");
      else
        c.sim_seed = unsigned(v);
    } else if (section == "robot" || section == "camera" || section == "mount" ||
               section == "law" || section == "target" || section == "link" || section == "sim")
      error(line_no, "unknown key '" + key + "' in [" + section + "]");
    // keys of an unknown section were reported with the section
  }
  if (dots_given) c.has_target = true;

  // The lens: coefficients in the model's count, or a calibration file instead of [camera]'s
  // intrinsics and lens.
  const bool typed_camera = seen.count("camera.px") || seen.count("camera.py") ||
                            seen.count("camera.u0") || seen.count("camera.v0") ||
                            seen.count("camera.distortion_model") ||
                            seen.count("camera.distortion");
  if (distortion_line) {
    const std::size_t want = c.lens.model == DistortionModel::brown_conrady ? 5
                             : c.lens.model == DistortionModel::equidistant ? 4
                                                                            : 0;
    bool ok = distortion_words.size() == want && want > 0;
    c.lens.k = {};
    for (std::size_t i = 0; ok && i < want; ++i) ok = parse_real(distortion_words[i], c.lens.k[i]);
    if (!ok)
      error(distortion_line,
            want == 0
                ? std::string("'camera.distortion' needs camera.distortion_model = "
                              "brown_conrady (k1 k2 p1 p2 k3) or equidistant (k1 k2 k3 k4)")
                : "'camera.distortion' wants " + std::to_string(want) + " numbers for " +
                      to_string(c.lens.model) + (want == 5 ? ": k1 k2 p1 p2 k3" : ": k1 k2 k3 k4"));
  } else if (seen.count("camera.distortion_model") && c.lens.model != DistortionModel::none) {
    error(0, std::string("camera.distortion_model = ") + to_string(c.lens.model) +
                 " needs camera.distortion");
  }
  if (calibration_line && typed_camera)
    error(calibration_line,
          "'camera.calibration_file' gives the intrinsics and the lens: remove camera.px, py, u0, "
          "v0, distortion_model and distortion, or the file");
  else if (calibration_line && !c.calibration_file.empty()) {
    std::filesystem::path file(c.calibration_file);
    if (file.is_relative()) file = directory / file;
    calibration::CalibrationResult r = calibration::read_calibration(file.string());
    if (r.ok()) r = calibration::check_image_size(r.calibration, c.width, c.height);
    if (!r.ok()) {
      error(calibration_line, "'camera.calibration_file' " + file.string() + ": " +
                                  to_string(r.error) + (r.field.empty() ? "" : ": " + r.field) +
                                  " " + r.message);
    } else {
      c.intrinsics = r.calibration.intrinsics;
      c.lens = r.calibration.lens;
    }
  }

  // Values that parse but cannot work.
  if (!(c.robot.wheel_radius > 0)) error(0, "robot.wheel_radius must be > 0");
  if (!(c.robot.wheel_separation > 0)) error(0, "robot.wheel_separation must be > 0");
  if (!c.limits.valid())
    error(0, "robot.max_wheel_speed and max_wheel_acceleration must be > 0 (or inf)");
  if (!(c.limits.max_speed <= kProtocolMaxWheelSpeed))
    error(0,
          "robot.max_wheel_speed must be at most 32.767 rad/s, what the wheel protocol carries "
          "(docs/protocol.md)");
  if (c.width > kMaxFrameSide || c.height > kMaxFrameSide)
    error(0, "camera.width and camera.height must be at most 4096 pixels");
  if (c.fps > kMaxFps) error(0, "camera.fps must be at most 240");
  if (const unsigned least = kFrameBits * 2 * unsigned(c.fps); c.baud < least)
    error(0, "link.baud " + std::to_string(c.baud) + " cannot carry a " +
                 std::to_string(kFrameBits) + "-bit frame per camera period with a 2x margin: at " +
                 std::to_string(c.fps) + " fps it must be at least " + std::to_string(least));
  if (!(c.intrinsics.px > 0) || !(c.intrinsics.py > 0))
    error(0, "camera.px and camera.py must be > 0");
  if (!c.gain.valid() || !(c.gain.at_zero > 0) || !(c.gain.at_infinity > 0))
    error(0, "law gain must be finite and > 0 for every error: give λ0 >= λ∞ > 0 and λ'0 >= 0");
  if (!(c.smooth_start >= 0)) error(0, "law.smooth_start must be >= 0");
  if (!(c.position_tolerance > 0) || !(c.heading_tolerance > 0))
    error(0, "law.position_tolerance and law.heading_tolerance must be > 0");
  if (!(c.max_speed > 0)) error(0, "law.max_speed must be > 0");
  if (!(c.pixel_sigma > 0)) error(0, "law.pixel_sigma must be > 0");
  if (!(c.focal_sigma >= 0) || !std::isfinite(c.focal_sigma))
    error(0, "law.focal_sigma must be >= 0 (0: the focal lengths are taken as given)");
  if (c.has_layout && pose::TargetLayout<double, kDots>::on_wall(c.layout).check() != Status::ok)
    error(0, "target.layout: the dots lie (nearly) on one line");
  if (!(c.target_depths.minCoeff() > 0)) error(0, "target.depth must be > 0");
  if (!(c.camera_timeout > 0) || !(c.write_timeout > 0) || !(c.camera_timeout <= kMaxTimeout) ||
      !(c.write_timeout <= kMaxTimeout))
    error(0, "link timeouts must be > 0 and at most 3600 s");
  if (!(c.sim_dot_radius > 0)) error(0, "sim.dot_radius must be > 0");
  if (!(c.sim_noise >= 0) || !(c.sim_blur >= 0) || !(c.sim_wheel_lag >= 0))
    error(0, "sim.noise, sim.blur and sim.wheel_lag must be >= 0");
  if (c.has_target)
    for (int i = 0; i < kDots; ++i) {
      const double u = c.target_pixels(2 * i), v = c.target_pixels(2 * i + 1);
      if (u < 0 || v < 0 || u >= c.width || v >= c.height)
        error(0, "target dot " + std::to_string(i + 1) + " lies outside the " +
                     std::to_string(c.width) + "x" + std::to_string(c.height) + " image");
      else if (c.intrinsics.px > 0 && c.intrinsics.py > 0 &&
               !c.lens.undistort(c.intrinsics.normalized(Vec2<double>(u, v))).ok())
        error(0, "target dot " + std::to_string(i + 1) +
                     " lies where the lens model has no inverse: check camera.distortion");
    }
  return result;
}

/// Reads and parses a file: a regular file of at most 1 MiB (text_file.hpp).
inline ConfigResult load_config(const std::string& path, const ServoConfig& defaults = {}) {
  const TextFile file = read_text_file(path);
  if (!file.ok()) return {defaults, {{0, file.error}}};
  return parse_config(file.text, defaults, std::filesystem::path(path).parent_path());
}

/// `text` (a configuration file) with its [target] dots replaced by `pixels` (what --teach saw):
/// the dots line is rewritten in place, or added after the [target] header, or a [target]
/// section is appended. Every other line, comments included, stays as it was.
inline std::string with_target_dots(std::string_view text, const Features<double, kDots>& pixels) {
  std::string dots = "dots =";
  char buf[32];
  for (int i = 0; i < 2 * kDots; ++i) {
    std::snprintf(buf, sizeof buf, " %.3f", pixels(i));
    dots += buf;
  }
  dots += "   # taught by ibvs_servo --teach";
  std::string out;
  std::string section;
  bool done = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    std::string_view code = line.substr(0, std::min(line.find_first_of("#;"), line.size()));
    code = detail::trim(code);
    const bool header = !code.empty() && code.front() == '[' && code.back() == ']';
    if (header && section == "target" && !done) {  // leaving [target] without a dots line
      out += dots + "\n";
      done = true;
    }
    if (header) section = std::string(detail::trim(code.substr(1, code.size() - 2)));
    const auto eq = code.find('=');
    if (!done && section == "target" && eq != std::string_view::npos &&
        detail::trim(code.substr(0, eq)) == "dots") {
      out += dots + "\n";
      done = true;
      continue;
    }
    out += std::string(line) + "\n";
  }
  if (!done) {
    if (section != "target") out += "\n[target]\n";
    out += dots + "\n";
  }
  return out;
}

/// The configuration as a file parse_config() reads back to the same values.
inline std::string format_config(const ServoConfig& c) {
  std::string s;
  auto line = [&](const std::string& l) { s += l + "\n"; };
  line("[robot]");
  line("wheel_radius = " + real_text(c.robot.wheel_radius));
  line("wheel_separation = " + real_text(c.robot.wheel_separation));
  line("max_wheel_speed = " + real_text(c.limits.max_speed));
  line("max_wheel_acceleration = " + real_text(c.limits.max_acceleration));
  line("");
  line("[camera]");
  line("width = " + std::to_string(c.width));
  line("height = " + std::to_string(c.height));
  line("fps = " + std::to_string(c.fps));
  line("px = " + real_text(c.intrinsics.px));
  line("py = " + real_text(c.intrinsics.py));
  line("u0 = " + real_text(c.intrinsics.u0));
  line("v0 = " + real_text(c.intrinsics.v0));
  line(std::string("distortion_model = ") + to_string(c.lens.model));
  if (c.lens.model != DistortionModel::none) {
    std::string k = "distortion =";
    const int n = c.lens.model == DistortionModel::brown_conrady ? 5 : 4;
    for (int i = 0; i < n; ++i) k += " " + real_text(c.lens.k[std::size_t(i)]);
    line(k);
  }
  line("");
  line("[mount]");
  line("x = " + real_text(c.mount_position.x()));
  line("y = " + real_text(c.mount_position.y()));
  line("z = " + real_text(c.mount_position.z()));
  line("tilt = " + real_text(c.mount_tilt));
  line("");
  line("[law]");
  line(std::string("type = ") + to_string(c.law_type));
  line(std::string("interaction = ") + to_string(c.interaction));
  line(std::string("inversion = ") + to_string(c.inversion));
  if (c.gain.is_constant())
    line("gain = " + real_text(c.gain.at_zero));
  else
    line("adaptive_gain = " + real_text(c.gain.at_zero) + " " + real_text(c.gain.at_infinity) +
         " " + real_text(c.gain.slope_at_zero));
  line("smooth_start = " + real_text(c.smooth_start));
  line("position_tolerance = " + real_text(c.position_tolerance));
  line("heading_tolerance = " + real_text(c.heading_tolerance));
  line("max_speed = " + real_text(c.max_speed));
  line("pixel_sigma = " + real_text(c.pixel_sigma));
  line("focal_sigma = " + real_text(c.focal_sigma));
  line("command_delay = " + std::to_string(c.command_delay));
  line("");
  line("[target]");
  if (c.has_target) {
    std::string dots = "dots =";
    for (int i = 0; i < 2 * kDots; ++i) dots += " " + real_text(c.target_pixels(i));
    line(dots);
  }
  std::string depth = "depth =";
  for (int i = 0; i < kDots; ++i) depth += " " + real_text(c.target_depths(i));
  line(depth);
  if (c.has_layout) {
    std::string layout = "layout =";
    for (int i = 0; i < 2 * kDots; ++i) layout += " " + real_text(c.layout(i));
    line(layout);
  }
  line("");
  line("[link]");
  line("baud = " + std::to_string(c.baud));
  line("camera_timeout = " + real_text(c.camera_timeout));
  line("write_timeout = " + real_text(c.write_timeout));
  line("");
  line("[sim]");
  line("start = " + real_text(c.sim_start.x) + " " + real_text(c.sim_start.y) + " " +
       real_text(c.sim_start.theta));
  line("dot_radius = " + real_text(c.sim_dot_radius));
  line("noise = " + real_text(c.sim_noise));
  line("blur = " + real_text(c.sim_blur));
  line("wheel_lag = " + real_text(c.sim_wheel_lag));
  line("seed = " + std::to_string(c.sim_seed));
  return s;
}

}  // namespace ibvs::servo
