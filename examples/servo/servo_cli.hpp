// ibvs_servo's command line.
#pragma once

#include <string>
#include <string_view>

namespace ibvs::servo {

struct CliOptions {
  std::string camera = "sim";  ///< /dev/videoN or sim
  std::string serial = "sim";  ///< /dev/ttyXN or sim
  std::string config;          ///< robot configuration file; empty: built-in defaults
  std::string log;             ///< CSV log file; empty: no log
  bool teach = false;          ///< capture the current dots as the target and write them to the config
  bool dry_run = false;        ///< run the loop, send nothing on the serial link
  bool print_config = false;   ///< print the resolved configuration and exit
  bool help = false;
};

struct CliResult {
  CliOptions options;
  std::string error;  ///< empty when the command line is usable
  bool ok() const { return error.empty(); }
};

inline constexpr const char* usage_text =
    "usage: ibvs_servo [options]\n"
    "  --camera PATH|sim    camera: a V4L2 capture device (/dev/video0) or the simulator (default sim)\n"
    "  --serial PATH|sim    motor controller link: a UART (/dev/ttyS1) or the simulated controller\n"
    "                       on a pseudo-terminal (default sim)\n"
    "  --config FILE        robot, camera, mount, law and target (see examples/servo/robot.ini)\n"
    "  --teach              capture the dots seen now as the target and write them to --config\n"
    "  --dry-run            run the loop but send nothing on the serial link\n"
    "  --log FILE           write a CSV log of every step\n"
    "  --print-config       print the configuration as read (defaults filled in) and exit\n"
    "  --help               this text\n";

/// Accepts "--key value" and "--key=value".
inline CliResult parse_command_line(int argc, const char* const* argv) {
  CliResult r;
  CliOptions& o = r.options;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    std::string_view inline_value;
    bool has_inline = false;
    if (const auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string_view::npos) {
      inline_value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_inline = true;
    }
    auto value = [&](std::string& out) {
      if (has_inline) out = std::string(inline_value);
      else if (i + 1 < argc) out = argv[++i];
      else {
        r.error = std::string(arg) + " needs a value";
        return;
      }
      if (out.empty()) r.error = std::string(arg) + " needs a non-empty value";
    };
    auto flag = [&](bool& out) {
      if (has_inline) r.error = std::string(arg) + " takes no value";
      else out = true;
    };
    if (arg == "--camera") value(o.camera);
    else if (arg == "--serial") value(o.serial);
    else if (arg == "--config") value(o.config);
    else if (arg == "--log") value(o.log);
    else if (arg == "--teach") flag(o.teach);
    else if (arg == "--dry-run") flag(o.dry_run);
    else if (arg == "--print-config") flag(o.print_config);
    else if (arg == "--help" || arg == "-h") flag(o.help);
    else r.error = "unknown option '" + std::string(argv[i]) + "' (see --help)";
    if (!r.ok()) return r;
  }
  if (o.teach && o.config.empty()) r.error = "--teach writes the target into the --config file: give one";
  else if (o.teach && o.dry_run) r.error = "--teach and --dry-run exclude each other (teach never drives)";
  return r;
}

}  // namespace ibvs::servo
