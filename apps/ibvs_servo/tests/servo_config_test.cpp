// ibvs_servo's configuration file and command line (apps/ibvs_servo): the example file reads as
// documented, every value written reads back the same, mistakes are errors with line numbers.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <ibvs/ibvs_law.hpp>

#include "servo_cli.hpp"
#include "servo_config.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

using servo::ConfigResult;
using servo::ServoConfig;

bool has_error(const ConfigResult& r, int line, const std::string& part) {
  for (const auto& e : r.errors)
    if (e.line == line && e.message.find(part) != std::string::npos) return true;
  return false;
}

TEST(ServoConfig, TheExampleFileReadsAsDocumented) {
  const ConfigResult r = servo::load_config(IBVS_SERVO_EXAMPLE_CONFIG);
  for (const auto& e : r.errors) ADD_FAILURE() << e.line << ": " << e.message;
  ASSERT_TRUE(r.ok());
  const ServoConfig& c = r.config;
  EXPECT_EQ(c.robot.wheel_radius, 0.03);
  EXPECT_EQ(c.robot.wheel_separation, 0.20);
  EXPECT_EQ(c.limits.max_speed, 10.0);
  EXPECT_EQ(c.limits.max_acceleration, 40.0);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.fps, 30);
  EXPECT_EQ(c.intrinsics.px, 600.0);
  EXPECT_EQ(c.intrinsics.v0, 240.0);
  EXPECT_EQ(c.mount_position, Vec3<double>(0.10, 0.0, 0.20));
  EXPECT_EQ(c.interaction, InteractionModel::desired);
  EXPECT_EQ(c.inversion, Inversion::joint);
  EXPECT_TRUE(c.gain.is_constant());
  EXPECT_EQ(c.gain.at_zero, 0.5);
  ASSERT_TRUE(c.has_target);
  Features<double, 4> dots;
  dots << 260, 180, 380, 180, 380, 300, 260, 300;
  EXPECT_EQ(c.target_pixels, dots);
  EXPECT_EQ(c.target_depths, (Depths<double, 4>::Constant(1.0)));
  EXPECT_EQ(c.baud, 115200u);
  EXPECT_EQ(c.law_type, LawType::park);
  ASSERT_TRUE(c.has_layout);
  EXPECT_EQ(c.layout(0, 0), -0.1);
  EXPECT_EQ(c.layout(1, 0), 0.3);
  EXPECT_EQ(c.command_delay, 1);
  // The parking law fits its layout to the dots: the goal is 1.1 m in front of the target's
  // plane, facing it, and the dots are where the layout says.
  const auto pc = c.parking_config<double>();
  const auto goal = park::Parking<double, 4>::goal_from_pixels(pc, c.target_pixels);
  ASSERT_EQ(goal.status, Status::ok);
  EXPECT_LT(goal.rms, 1e-6);
  EXPECT_NEAR(goal.pose.x, -1.1, 1e-6);
  EXPECT_NEAR(goal.pose.y, 0.0, 1e-6);
  EXPECT_NEAR(goal.pose.theta, 0.0, 1e-6);
  const park::Parking<double, 4> parking(pc, goal.pose);
  EXPECT_EQ(parking.configuration_problem(), Status::ok);
  // The paper's law accepts it too.
  const IbvsLaw<double, 4> law(c.robot, c.mount(),
                               c.intrinsics.normalized_features<4>(c.target_pixels),
                               c.target_depths, c.law_options());
  EXPECT_EQ(law.configuration_problem(), Status::ok);
  EXPECT_NEAR(c.law_options().period, 1.0 / 30.0, 1e-15);
}

TEST(ServoConfig, MountTiltRotatesTheOpticalAxisDown) {
  ServoConfig c;
  EXPECT_TRUE(near(c.mount().rotation,
                   CameraMount<double>::forward_looking(c.mount_position).rotation, 1e-15));
  c.mount_tilt = 0.3;
  const Mat3<double> R = c.mount().rotation;
  EXPECT_TRUE(near(R.transpose() * R, Mat3<double>::Identity(), 1e-12));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  const Vec3<double> optical_axis = R.col(2);  // z_c in the robot frame
  EXPECT_TRUE(near(optical_axis, Vec3<double>(std::cos(0.3), 0.0, -std::sin(0.3)), 1e-12));
  EXPECT_TRUE(near(Vec3<double>(R.col(0)), Vec3<double>(0, -1, 0), 1e-12))
      << "image x stays to the robot's right";
}

TEST(ServoConfig, EveryConfigurationReadsBackExactly) {
  EXPECT_TRUE(rc::check("parse(format(c)) == c", [] {
    ServoConfig c;
    c.robot = {*real(0.01, 0.2), *real(0.05, 1.0)};
    c.limits.max_speed = *rc::gen::element(1.5, 32.0, 32.767);
    c.limits.max_acceleration = *rc::gen::element(3.25, std::numeric_limits<double>::infinity());
    c.width = *rc::gen::inRange(100, 2000);
    c.height = *rc::gen::inRange(100, 2000);
    c.fps = *rc::gen::inRange(1, 120);
    c.intrinsics = {*real(100, 2000), *real(100, 2000), *real(0, 99), *real(0, 99)};
    c.lens.model = *rc::gen::element(DistortionModel::none, DistortionModel::brown_conrady,
                                     DistortionModel::equidistant);
    if (c.lens.model != DistortionModel::none)
      for (int i = 0; i < (c.lens.model == DistortionModel::equidistant ? 4 : 5); ++i)
        c.lens.k[std::size_t(i)] = *real(-0.05, 0.05);
    c.mount_position = Vec3<double>(*real(-1, 1), *real(-1, 1), *real(0, 1));
    c.mount_tilt = *real(-0.5, 0.5);
    c.interaction = *rc::gen::element(InteractionModel::desired, InteractionModel::current,
                                      InteractionModel::mean);
    c.inversion = *rc::gen::element(Inversion::joint, Inversion::factored);
    c.gain = *rc::gen::element(0, 1)
                 ? Gain<double>::constant(*real(0.01, 3))
                 : Gain<double>::adaptive(*real(2, 4), *real(0.1, 1), *real(0, 30));
    c.smooth_start = *real(0, 10);
    c.law_type = *rc::gen::element(LawType::ibvs, LawType::park);
    c.position_tolerance = *real(0.001, 0.05);
    c.heading_tolerance = *real(0.001, 0.05);
    c.max_speed = *real(0.05, 1);
    c.pixel_sigma = *real(0.01, 2);
    c.focal_sigma = *real(0, 0.5);
    c.command_delay = *rc::gen::inRange(0, 8);
    c.has_layout = *rc::gen::arbitrary<bool>();
    c.layout.col(0) << *real(-1, -0.1), *real(0.1, 1);  // one dot in each quadrant: no line
    c.layout.col(1) << *real(0.1, 1), *real(0.1, 1);
    c.layout.col(2) << *real(0.1, 1), *real(-1, -0.1);
    c.layout.col(3) << *real(-1, -0.1), *real(-1, -0.1);
    c.has_target = *rc::gen::arbitrary<bool>();
    for (int i = 0; i < 8; ++i) c.target_pixels(i) = *real(0, 99);
    for (int i = 0; i < 4; ++i) c.target_depths(i) = *real(0.2, 5);
    c.baud = *rc::gen::element(38400u, 115200u, 921600u);  // 120 fps needs 28800
    c.camera_timeout = *real(0.01, 1);
    c.write_timeout = *real(0.001, 0.1);
    const std::string text = servo::format_config(c);
    // Read on top of different defaults: every value must come from the text.
    ServoConfig other;
    other.robot = {1, 1};
    other.width = 7;
    other.gain = Gain<double>::constant(9);
    other.inversion = c.inversion == Inversion::joint ? Inversion::factored : Inversion::joint;
    const ConfigResult r = servo::parse_config(text, other);
    for (const auto& e : r.errors) RC_LOG() << e.line << ": " << e.message << "\n";
    RC_ASSERT(r.ok());
    other.law_type = c.law_type == LawType::park ? LawType::ibvs : LawType::park;
    other.command_delay = 7 - c.command_delay;
    if (!c.has_target) other.has_target = false;
    RC_ASSERT(r.config == c);
  }));
}

TEST(ServoConfig, MistakesAreErrorsWithTheirLine) {
  const ConfigResult r = servo::parse_config(
      "[robot]\n"
      "wheel_radius = 0.03\n"
      "wheel_radus = 0.03\n"         // 3: typo
      "wheel_separation = twenty\n"  // 4: not a number
      "wheel_radius = 0.04\n"        // 5: twice
      "[wheels]\n"                   // 6: unknown section
      "speed = 3\n"                  // 7: ignored, its section was reported
      "[law]\n"
      "inversion = pseudo\n"  // 9
      "gain\n"                // 10: no '='
      "[target]\n"
      "dots = 1 2 3\n"  // 12: too few
      "depth = 1 2\n"   // 13: neither 1 nor 4
      "[camera]\n"
      "fps = -30\n"  // 15
      "px = nan\n"   // 16
      "[link\n"      // 17
      "[law]\n"
      "type = visual\n"      // 19
      "command_delay = 9\n"  // 20
      "[target]\n"
      "layout = 1 2\n");  // 22
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(has_error(r, 3, "unknown key 'wheel_radus' in [robot]"));
  EXPECT_TRUE(has_error(r, 4, "'robot.wheel_separation' wants one number"));
  EXPECT_TRUE(has_error(r, 5, "given twice"));
  EXPECT_TRUE(has_error(r, 6, "unknown section [wheels]"));
  EXPECT_TRUE(has_error(r, 9, "joint or factored"));
  EXPECT_TRUE(has_error(r, 10, "expected 'key = value'"));
  EXPECT_TRUE(has_error(r, 12, "8 numbers"));
  EXPECT_TRUE(has_error(r, 13, "1 or 4 numbers"));
  EXPECT_TRUE(has_error(r, 15, "positive integer"));
  EXPECT_TRUE(has_error(r, 16, "wants one number"));
  EXPECT_TRUE(has_error(r, 17, "must end with ']'"));
  EXPECT_TRUE(has_error(r, 19, "ibvs or park"));
  EXPECT_TRUE(has_error(r, 20, "0 ... 7"));
  EXPECT_TRUE(has_error(r, 22, "8 numbers"));
  EXPECT_EQ(r.errors.size(), 14u);
  EXPECT_FALSE(r.config.has_target) << "a bad dots line gives no target";
}

// Hostile files: a directory, a file that never ends, one too large, 40 k keys (the duplicate
// check is a set: 40 k keys took 20 s with the old linear scan per line).
// The lens: typed into [camera], or read from an OpenCV or ROS calibration file next to the
// configuration, which then replaces [camera]'s intrinsics.
TEST(ServoConfig, TheLensIsTypedInOrReadFromACalibrationFile) {
  ConfigResult r = servo::parse_config(
      "[camera]\ndistortion_model = brown_conrady\ndistortion = -0.3 0.1 0.001 -0.002 0.01\n");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.config.lens.model, DistortionModel::brown_conrady);
  EXPECT_EQ(r.config.lens.k, (std::array<double, 5>{-0.3, 0.1, 0.001, -0.002, 0.01}));
  r = servo::parse_config("[camera]\ndistortion_model = equidistant\ndistortion = 0.1 0 0 0\n");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.config.lens.model, DistortionModel::equidistant);
  EXPECT_TRUE(has_error(servo::parse_config("[camera]\ndistortion_model = fisheye\n"), 2,
                        "none, brown_conrady or equidistant"));
  EXPECT_TRUE(has_error(
      servo::parse_config("[camera]\ndistortion_model = equidistant\ndistortion = 1 2 3 4 5\n"), 3,
      "wants 4 numbers for equidistant"));
  EXPECT_TRUE(has_error(servo::parse_config("[camera]\ndistortion = 0.1 0 0 0 0\n"), 2,
                        "needs camera.distortion_model"));
  EXPECT_TRUE(has_error(servo::parse_config("[camera]\ndistortion_model = brown_conrady\n"), 0,
                        "needs camera.distortion"));
  // A lens under which a taught dot has no inverse (k1 = -10 folds over at r ≈ 0.18).
  EXPECT_TRUE(has_error(servo::parse_config("[camera]\ndistortion_model = brown_conrady\n"
                                            "distortion = -10 0 0 0 0\n"
                                            "[target]\ndots = 20 20 600 20 600 460 20 460\n"),
                        0, "no inverse"));

  const std::string dir = ::testing::TempDir() + "ibvs_servo_calibration/";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "ost.yaml") << "image_width: 640\nimage_height: 480\n"
                                     "camera_matrix: {rows: 3, cols: 3, data: [612, 0, 322, 0, "
                                     "611, 239, 0, 0, 1]}\n"
                                     "distortion_model: plumb_bob\n"
                                     "distortion_coefficients: {rows: 1, cols: 5, "
                                     "data: [-0.2, 0.05, 0, 0, 0]}\n";
  std::ofstream(dir + "robot.ini") << "[camera]\ncalibration_file = ost.yaml\n";
  r = servo::load_config(dir + "robot.ini");  // relative to the configuration's directory
  for (const auto& e : r.errors) ADD_FAILURE() << e.line << ": " << e.message;
  EXPECT_EQ(r.config.intrinsics.px, 612.0);
  EXPECT_EQ(r.config.intrinsics.v0, 239.0);
  EXPECT_EQ(r.config.lens.model, DistortionModel::brown_conrady);
  EXPECT_EQ(r.config.lens.k[0], -0.2);
  // format_config writes what the file gave, and that reads back without the file.
  const ConfigResult back = servo::parse_config(servo::format_config(r.config));
  EXPECT_TRUE(back.ok());
  EXPECT_TRUE(back.config == r.config);

  std::ofstream(dir + "both.ini") << "[camera]\npx = 500\ncalibration_file = ost.yaml\n";
  EXPECT_TRUE(has_error(servo::load_config(dir + "both.ini"), 3, "remove camera.px"));
  std::ofstream(dir + "small.ini") << "[camera]\nwidth = 320\nheight = 240\n"
                                      "calibration_file = ost.yaml\n";
  EXPECT_TRUE(has_error(servo::load_config(dir + "small.ini"), 4,
                        "size_mismatch: image_width the calibration is for 640x480, the camera "
                        "gives 320x240"));
  std::ofstream(dir + "missing.ini") << "[camera]\ncalibration_file = nowhere.yaml\n";
  EXPECT_TRUE(has_error(servo::load_config(dir + "missing.ini"), 2, "unreadable_file"));
  std::ofstream(dir + "bad.yaml") << "image_width: 640\nimage_height: 480\n"
                                     "camera_matrix: {rows: 3, cols: 3, data: [-612, 0, 322, 0, "
                                     "611, 239, 0, 0, 1]}\n"
                                     "distortion_coefficients: {rows: 1, cols: 5, "
                                     "data: [0, 0, 0, 0, 0]}\n";
  std::ofstream(dir + "bad.ini") << "[camera]\ncalibration_file = bad.yaml\n";
  EXPECT_TRUE(has_error(servo::load_config(dir + "bad.ini"), 2,
                        "non_positive_focal: camera_matrix fx = -612"));
  std::filesystem::remove_all(dir);
}

TEST(ServoConfig, LoadsOnlyARegularFileOfBoundedSize) {
  EXPECT_NE(servo::load_config("/").errors.at(0).message.find("not a regular file"),
            std::string::npos);
  EXPECT_NE(servo::load_config("/dev/zero").errors.at(0).message.find("not a regular file"),
            std::string::npos);
  const std::string big = ::testing::TempDir() + "ibvs_big.ini";
  {
    std::ofstream out(big);
    out << std::string(ibvs::kMaxTextFileBytes + 1, '#');
  }
  EXPECT_NE(servo::load_config(big).errors.at(0).message.find("larger than 1 MiB"),
            std::string::npos);
  std::string many = "[robot]\n";
  for (int i = 0; i < 40000; ++i) many += "key" + std::to_string(i) + " = 1\n";
  EXPECT_EQ(servo::parse_config(many).errors.size(), 40000u) << "every unknown key is named";
  std::remove(big.c_str());
}

TEST(ServoConfig, ValuesThatParseButCannotWorkAreRefused) {
  EXPECT_TRUE(
      has_error(servo::parse_config("[robot]\nwheel_radius = 0\n"), 0, "wheel_radius must be > 0"));
  EXPECT_TRUE(
      has_error(servo::parse_config("[robot]\nmax_wheel_speed = -1\n"), 0, "max_wheel_speed"));
  // Beyond what the protocol carries, the driver could only send stops.
  EXPECT_TRUE(has_error(servo::parse_config("[robot]\nmax_wheel_speed = inf\n"), 0, "32.767"));
  EXPECT_TRUE(has_error(servo::parse_config("[robot]\nmax_wheel_speed = 40\n"), 0, "32.767"));
  EXPECT_TRUE(servo::parse_config("[robot]\nmax_wheel_speed = 32.767\n").ok());
  EXPECT_TRUE(servo::parse_config("[robot]\nmax_wheel_acceleration = inf\n").ok());
  // A gain that falls below zero for large errors (λ0 < λ∞ with λ'0 > 0), or reaches zero.
  EXPECT_TRUE(has_error(servo::parse_config("[law]\nadaptive_gain = 0.1 1 1\n"), 0, "gain"));
  EXPECT_TRUE(has_error(servo::parse_config("[law]\nadaptive_gain = 1 0 1\n"), 0, "gain"));
  EXPECT_TRUE(servo::parse_config("[law]\nadaptive_gain = 1 0.2 5\n").ok());
  // Numbers the board's float cannot hold.
  EXPECT_TRUE(has_error(servo::parse_config("[robot]\nwheel_radius = 1e39\n"), 2, "a float holds"));
  EXPECT_TRUE(
      has_error(servo::parse_config("[robot]\nwheel_radius = 1e-40\n"), 2, "a float holds"));
  // A rate that wraps around 32 bits, or cannot carry the command stream.
  EXPECT_TRUE(has_error(servo::parse_config("[link]\nbaud = 4295082496\n"), 2, "link.baud"));
  EXPECT_TRUE(has_error(servo::parse_config("[link]\nbaud = 4800\n"), 0, "at least 7200"));
  EXPECT_TRUE(servo::parse_config("[link]\nbaud = 9600\n").ok());
  // Frames larger than a webcam delivers, and timeouts beyond an hour.
  EXPECT_TRUE(has_error(servo::parse_config("[camera]\nwidth = 100000\nheight = 100000\n"), 0,
                        "at most 4096"));
  EXPECT_TRUE(has_error(servo::parse_config("[link]\ncamera_timeout = 1e30\n"), 0, "3600"));
  EXPECT_TRUE(
      has_error(servo::parse_config("[robot]\nwheel_radius = inf\n"), 2, "wants one number"));
  EXPECT_TRUE(has_error(servo::parse_config("[law]\ngain = -0.5\n"), 0, "gain"));
  EXPECT_TRUE(has_error(servo::parse_config("[target]\ndots = 0 0 1 1 2 2 640 3\n"), 0,
                        "dot 4 lies outside"));
  EXPECT_TRUE(
      has_error(servo::parse_config("[target]\ndepth = 0\n"), 0, "target.depth must be > 0"));
  EXPECT_TRUE(has_error(servo::parse_config("wheel_radius = 1\n"), 1, "outside any section"));
  EXPECT_TRUE(
      has_error(servo::parse_config("[target]\nlayout = 0 0 1 1 2 2 3 3\n"), 0, "on one line"));
  EXPECT_TRUE(has_error(servo::parse_config("[law]\npixel_sigma = 0\n"), 0, "pixel_sigma"));
  EXPECT_TRUE(has_error(servo::parse_config("[law]\nfocal_sigma = -0.1\n"), 0, "focal_sigma"));
  EXPECT_TRUE(has_error(servo::load_config("/nonexistent/ibvs.ini"), 0, "cannot read"));
  // Comments and blank lines are nothing.
  const ConfigResult r =
      servo::parse_config("# a comment\n\n  [robot]  ; another\n  wheel_radius=0.05   # r\n");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.config.robot.wheel_radius, 0.05);
}

servo::CliResult cli(std::vector<const char*> args) {
  args.insert(args.begin(), "ibvs_servo");
  return servo::parse_command_line(int(args.size()), args.data());
}

TEST(ServoCli, DefaultsRunAnywhereInSimulation) {
  const auto r = cli({});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.options.camera, "sim");
  EXPECT_EQ(r.options.serial, "sim");
  EXPECT_FALSE(r.options.dry_run);
}

TEST(ServoCli, ReadsEveryOptionInBothSpellings) {
  const auto r = cli({"--camera", "/dev/video0", "--serial=/dev/ttyS1", "--config", "robot.ini",
                      "--log=run.csv", "--dry-run", "--print-config"});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.options.camera, "/dev/video0");
  EXPECT_EQ(r.options.serial, "/dev/ttyS1");
  EXPECT_EQ(r.options.config, "robot.ini");
  EXPECT_EQ(r.options.log, "run.csv");
  EXPECT_TRUE(r.options.dry_run);
  EXPECT_TRUE(r.options.print_config);
  EXPECT_TRUE(cli({"--teach", "--config", "r.ini"}).options.teach);
  EXPECT_TRUE(cli({"-h"}).options.help);
  const auto avr = cli({"--serial", "avr", "--firmware=motors.elf"});
  ASSERT_TRUE(avr.ok()) << avr.error;
  EXPECT_EQ(avr.options.serial, "avr");
  EXPECT_EQ(avr.options.firmware, "motors.elf");
}

TEST(ServoCli, RefusesWhatItCannotDo) {
  EXPECT_NE(cli({"--camara", "x"}).error.find("unknown option '--camara'"), std::string::npos);
  EXPECT_NE(cli({"--camera"}).error.find("needs a value"), std::string::npos);
  EXPECT_NE(cli({"--serial="}).error.find("non-empty"), std::string::npos);
  EXPECT_NE(cli({"--dry-run=yes"}).error.find("takes no value"), std::string::npos);
  EXPECT_NE(cli({"--teach"}).error.find("give one"), std::string::npos);
  EXPECT_NE(cli({"--firmware", "m.elf"}).error.find("needs --serial avr"), std::string::npos);
  EXPECT_NE(cli({"--teach", "--config", "r.ini", "--dry-run"}).error.find("exclude"),
            std::string::npos);
}

}  // namespace
}  // namespace ibvs::test
