// The one place where YAML configuration is parsed into the typed structs of
// core/config.hpp. Loaders never throw: they return the struct (defaults where a key is
// optional and absent) together with every error found, each naming the file, the line,
// the key, the bad value and the allowed range.
#pragma once

#include <string>
#include <vector>

#include "astrodeck/core/config.hpp"
#include "astrodeck/core/earth_orientation.hpp"
#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/service_config.hpp"
#include "astrodeck/core/scenario.hpp"
#include "astrodeck/io/loaded.hpp"

namespace astrodeck::io {

// Site, weather and Earth orientation defaults (config/site.yaml).
struct EnvironmentConfig {
  SiteConfig site;
  WeatherConfig weather;
  EarthOrientationConfig earth_orientation;
  // `earth_orientation_file: {path, warn_after_days, degrade_after_days}`: an IERS
  // finals2000A file (the path as given, or relative to the site file), interpolated at each
  // frame's time (io/earth_orientation_file.hpp); `earth_orientation` is then the fallback
  // outside its days. Empty: the fixed values only.
  std::string earth_orientation_file;
  EarthOrientationAgeLimits earth_orientation_age;
};

// A sensor file: the sensor itself and its optional `pipeline:` and `service:` sections
// (defaults when absent). LoadSensorConfig reports the same errors and keeps the sensor part.
struct SensorSetup {
  SensorConfig sensor;
  PipelineConfig pipeline;
  SensorServiceConfig service;
};
Loaded<SensorSetup> LoadSensorSetup(const std::string& path);
Loaded<SensorSetup> ParseSensorSetup(const std::string& yaml_text, const std::string& name);

Loaded<SensorConfig> LoadSensorConfig(const std::string& path);
Loaded<EnvironmentConfig> LoadEnvironmentConfig(const std::string& path);
Loaded<FusionConfig> LoadFusionConfig(const std::string& path);
// A simulation scenario; its sensors' `config` paths are relative to the scenario file.
Loaded<ScenarioConfig> LoadScenarioConfig(const std::string& path);

// Same as the file loaders, on YAML text; `name` stands in for the file name in errors.
Loaded<SensorConfig> ParseSensorConfig(const std::string& yaml_text, const std::string& name);
Loaded<EnvironmentConfig> ParseEnvironmentConfig(const std::string& yaml_text,
                                                 const std::string& name);
Loaded<FusionConfig> ParseFusionConfig(const std::string& yaml_text, const std::string& name);

enum class ConfigKind { kSensor, kEnvironment, kFusion, kScenario, kUnknown };
// Guesses the kind from the top-level keys ("sensor", "site", "sensors"/"radar_mounts").
ConfigKind DetectConfigKind(const std::string& path, std::string* error);

}  // namespace astrodeck::io
