// astrodeck-sensor --config config/sensors/a1.yaml: one star sensor's DDS service.
// Exit codes (app/program.hpp): 0 after SIGINT/SIGTERM, 1 failure at start (message on
// stderr), 2 usage error.
#include <opencv2/core/utility.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "astrodeck/app/args.hpp"
#include "astrodeck/app/program.hpp"
#include "astrodeck/io/identification_cache.hpp"
#include "sensor_service.hpp"

namespace {

using astrodeck::app::OptionSpec;

const std::vector<OptionSpec> kOptions = {
    {"config", "FILE", "sensor file with its pipeline: and service: sections (required)"},
    {"environment", "FILE", "site, weather and Earth orientation defaults (config/site.yaml) until live values arrive"},
    {"calibration-file", "FILE", "overrides service.calibration_file"},
    {"mode", "MODE", "measure|calibrate, overrides service.start_mode"},
    {"calibration-frames", "N", "overrides service.calibration_frames (0..1000000)"},
    {"domain", "N", "DDS domain id (0..232), default 0"},
    {"dds-profile", "NAME", "participant profile, default astrodeck_participant"},
    {"catalog", "FILE", "catalog, default $ASTRODECK_CATALOG or the bundled one"},
    {"cache-dir", "DIR", "identification database cache, default $ASTRODECK_CACHE_DIR or ~/.cache/astrodeck"},
    {"opencv-threads", "N", "OpenCV worker threads (0..64), default 0: sequential, one frame on one core"},
};

constexpr const char* kProgram = "astrodeck-sensor";

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: astrodeck-sensor --config SENSOR.yaml [options]\n"
               "\n"
               "One star sensor's service: raw images, ship position, weather, reference attitude and\n"
               "calibration commands in; star observations, sensor attitude, single-sensor ship attitude,\n"
               "installation calibration (durable) and a status heartbeat out. See docs/services.md.\n"
               "\n"
               "options:\n%s",
               astrodeck::app::FormatOptions(kOptions).c_str());
}

int Run(const std::vector<std::string>& argv) {
  using namespace astrodeck;
  const app::ParsedArgs args(kProgram, kOptions, argv, "astrodeck-sensor --help");
  if (args.help()) {
    PrintUsage(stdout);
    return app::kExitOk;
  }
  if (!args.positionals().empty()) throw app::UsageError(std::string(kProgram) + ": unexpected argument " + args.positionals()[0]);
  sensor::ServiceOptions options;
  options.sensor_file = args.Required("config");
  options.environment_file = args.Value("environment").value_or("");
  options.calibration_file = args.Value("calibration-file").value_or("");
  if (const auto mode_text = args.Value("mode")) {
    SensorServiceMode mode{};
    if (!ParseSensorServiceMode(*mode_text, &mode)) {
      throw app::UsageError(std::string(kProgram) + ": --mode " + *mode_text + ": " + kSensorServiceModeAllowed);
    }
    options.start_mode = mode;
  }
  if (const auto n = args.Integer("calibration-frames", 0, 1000000)) options.calibration_frames = static_cast<int>(*n);
  options.participant.domain_id = static_cast<std::uint32_t>(args.Integer("domain", 0, 232).value_or(0));
  if (const auto profile = args.Value("dds-profile")) options.participant.profile = *profile;
  options.catalog_file = args.Value("catalog").value_or(app::DefaultCatalogPath());
  options.cache_dir = args.Value("cache-dir").value_or(io::DefaultCacheDir());
  options.participant.name = kProgram;
  // Frames are processed one at a time, and the sensors of a ship computer share its cores:
  // OpenCV's own threads (TBB) would spin on them for a few small filters per frame.
  cv::setNumThreads(static_cast<int>(args.Integer("opencv-threads", 0, 64).value_or(0)));

  const std::atomic<bool>& stop = app::StopOnSignals();
  sensor::SensorService service(options);
  service.Run(stop);
  return app::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> argv_list(argv + 1, argv + argc);
  return astrodeck::app::RunGuarded(kProgram, "", [&] { return Run(argv_list); });
}
