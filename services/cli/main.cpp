// astrodeck: the command-line entry point. Exit codes: 0 success, 1 failure, 2 usage error.
// Errors go to stderr, results to stdout.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"

namespace {

using astrodeck::cli::Command;

const Command kCommands[] = {
    {"config", "check configuration files (sensor, site, fusion) and report every error",
     astrodeck::cli::RunConfig},
    {"geometry", "show a sensor's camera model and installation geometry",
     astrodeck::cli::RunGeometry},
    {"observe", "observed azimuth/elevation of a catalog star from a site at a UTC instant",
     astrodeck::cli::RunObserve},
    {"simulate", "star-sensor frames from a scenario: frame folders and truth, or live over DDS",
     astrodeck::cli::RunSimulate},
    {"calibrate", "dock calibration of a sensor's installation angles from its frame folder",
     astrodeck::cli::RunCalibrate},
    {"calibration", "start, stop, abort, accept or reject a running sensor service's dock calibration (DDS)",
     astrodeck::cli::RunCalibration},
    {"solve", "the sensor attitude for every frame of a frame folder, as CSV",
     astrodeck::cli::RunSolve},
    {"fuse", "the ship attitude fused from several heads' frame folders, with the radar mounts, as CSV",
     astrodeck::cli::RunFuse},
    {"topics", "list the DDS topics, their types and QoS profiles", astrodeck::cli::RunTopics},
    {"record", "record DDS topics into an MCAP file (until SIGINT/SIGTERM or --duration)",
     astrodeck::cli::RunRecord},
    {"replay", "republish an MCAP recording on its DDS topics; --info checks it",
     astrodeck::cli::RunReplay},
    {"report", "the calibration and sea-trial report: one self-contained HTML file", astrodeck::cli::RunReport},
    {"earth-orientation", "check an IERS finals2000A file, interpolate it, or serve it on DDS to every sensor service",
     astrodeck::cli::RunEarthOrientation},
};

void PrintHelp(std::FILE* out) {
  std::fprintf(out,
               "usage: astrodeck <command> [options]\n"
               "\n"
               "Ship attitude from star sensors: dock calibration of the installation angles and\n"
               "dual-sensor attitude at sea.\n"
               "\n"
               "commands:\n");
  for (const Command& command : kCommands) {
    std::fprintf(out, "  %-18s %s\n", command.name, command.summary);
  }
  std::fprintf(out,
               "\n"
               "Run 'astrodeck <command> --help' for a command's options.\n"
               "Exit codes: 0 success, 1 failure, 2 usage error.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintHelp(stderr);
    return astrodeck::app::kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "-h" || name == "--help" || name == "help") {
    PrintHelp(stdout);
    return 0;
  }
  if (name == "--version") {
    std::printf("astrodeck %s\n", ASTRODECK_VERSION);
    return 0;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const Command& command : kCommands) {
    if (name != command.name) continue;
    return astrodeck::app::RunGuarded(std::string("astrodeck ") + command.name, "astrodeck ",
                                      [&] { return command.run(args); });
  }
  std::fprintf(stderr, "astrodeck: unknown command '%s' (see astrodeck --help)\n", name.c_str());
  return astrodeck::app::kExitUsage;
}
