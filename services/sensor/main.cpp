// astrodeck-sensor --config config/sensors/a1.yaml: one star sensor's DDS service.
// Exit codes: 0 after SIGINT/SIGTERM, 1 failure at start (message on stderr), 2 usage error.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "astrodeck/io/identification_cache.hpp"
#include "sensor_service.hpp"

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop.store(true); }

constexpr const char* kUsage =
    "usage: astrodeck-sensor --config SENSOR.yaml [options]\n"
    "\n"
    "One star sensor's service: raw images, ship position, weather, reference attitude and\n"
    "calibration commands in; star observations, sensor attitude, single-sensor ship attitude,\n"
    "installation calibration (durable) and a status heartbeat out. See docs/services.md.\n"
    "\n"
    "options:\n"
    "  --config FILE           sensor file with its pipeline: and service: sections (required)\n"
    "  --environment FILE      site, weather and Earth orientation defaults (config/site.yaml)\n"
    "                          until live values arrive\n"
    "  --calibration-file FILE overrides service.calibration_file\n"
    "  --mode measure|calibrate  overrides service.start_mode\n"
    "  --calibration-frames N  overrides service.calibration_frames (0..1000000)\n"
    "  --domain N              DDS domain id (0..232), default 0\n"
    "  --dds-profile NAME      participant profile, default astrodeck_participant\n"
    "  --catalog FILE          catalog, default $ASTRODECK_CATALOG or the bundled one\n"
    "  --cache-dir DIR         identification database cache (default ~/.cache/astrodeck)\n";

int Usage(const std::string& problem) {
  std::fprintf(stderr, "astrodeck-sensor: %s\n\n%s", problem.c_str(), kUsage);
  return 2;
}

bool ParseInt(const std::string& text, long lo, long hi, long* out) {
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || value < lo || value > hi) return false;
  *out = value;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace astrodeck;
  sensor::ServiceOptions options;
  const char* env_catalog = std::getenv("ASTRODECK_CATALOG");
  options.catalog_file = env_catalog != nullptr && *env_catalog != '\0' ? env_catalog : ASTRODECK_DEFAULT_CATALOG;
  options.cache_dir = io::DefaultCacheDir();
  const std::vector<std::string> args(argv + 1, argv + argc);
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (i + 1 >= args.size()) return Usage(arg + ": missing value");
    const std::string& value = args[++i];
    long number = 0;
    if (arg == "--config") {
      options.sensor_file = value;
    } else if (arg == "--environment") {
      options.environment_file = value;
    } else if (arg == "--calibration-file") {
      options.calibration_file = value;
    } else if (arg == "--mode") {
      SensorServiceMode mode{};
      if (!ParseSensorServiceMode(value, &mode)) return Usage("--mode " + value + ": " + kSensorServiceModeAllowed);
      options.start_mode = mode;
    } else if (arg == "--calibration-frames") {
      if (!ParseInt(value, 0, 1000000, &number)) return Usage("--calibration-frames " + value + ": allowed [0, 1000000]");
      options.calibration_frames = static_cast<int>(number);
    } else if (arg == "--domain") {
      if (!ParseInt(value, 0, 232, &number)) return Usage("--domain " + value + ": allowed [0, 232]");
      options.participant.domain_id = static_cast<std::uint32_t>(number);
    } else if (arg == "--dds-profile") {
      options.participant.profile = value;
    } else if (arg == "--catalog") {
      options.catalog_file = value;
    } else if (arg == "--cache-dir") {
      options.cache_dir = value;
    } else {
      return Usage("unknown option " + arg);
    }
  }
  if (options.sensor_file.empty()) return Usage("--config is required");
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    options.participant.name = std::string("astrodeck-sensor");
    sensor::SensorService service(options);
    service.Run(g_stop);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "astrodeck-sensor: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
