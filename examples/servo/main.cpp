// ibvs_servo: the program a robot builder runs on the BeagleBone Black.
//
// This version reads and checks the command line and the configuration file (the law is built
// from it, so a configuration the law refuses is reported here) and prints the resolved
// configuration with --print-config. The servo loop itself (camera → dots → law → limits →
// UART) is not written yet: it needs the dot tracker and the simulated camera, and says so.
#include <cstdio>

#include <ibvs/ibvs_law.hpp>

#include "servo_cli.hpp"
#include "servo_config.hpp"

int main(int argc, char** argv) {
  using namespace ibvs::servo;
  const CliResult cli = parse_command_line(argc, argv);
  if (!cli.ok()) {
    std::fprintf(stderr, "ibvs_servo: %s\n", cli.error.c_str());
    return 2;
  }
  const CliOptions& o = cli.options;
  if (o.help) {
    std::fputs(usage_text, stdout);
    return 0;
  }

  const ConfigResult config = o.config.empty() ? ConfigResult{} : load_config(o.config);
  for (const ConfigError& e : config.errors) {
    if (e.line > 0) std::fprintf(stderr, "%s:%d: %s\n", o.config.c_str(), e.line, e.message.c_str());
    else std::fprintf(stderr, "%s: %s\n", o.config.empty() ? "defaults" : o.config.c_str(), e.message.c_str());
  }
  if (!config.ok()) return 2;
  const ServoConfig& c = config.config;

  if (c.has_target) {
    const ibvs::IbvsLaw<double, kDots> law(c.robot, c.mount(), c.intrinsics.normalized_features<kDots>(c.target_pixels),
                                          c.target_depths, c.law_options());
    if (law.configuration_problem() != ibvs::Status::ok) {
      std::fprintf(stderr, "ibvs_servo: the law cannot run with this configuration: %s\n",
                   ibvs::to_string(law.configuration_problem()));
      return 2;
    }
  } else if (!o.teach && !o.print_config) {
    std::fprintf(stderr, "ibvs_servo: no [target] dots in the configuration: give them, or --teach them\n");
    return 2;
  }

  if (o.print_config) {
    std::fputs(format_config(c).c_str(), stdout);
    return 0;
  }
  std::fprintf(stderr,
               "ibvs_servo: configuration ok, but the servo loop is not built into this version yet "
               "(it needs the dot tracker and the simulated camera); only --print-config and --help work\n");
  return 3;
}
