// Settings of the per-sensor service (astrodeck-sensor), the `service:` section of a sensor
// file. Plain values with defaults; parsed in services/io, validated here.
#pragma once

#include <cstdint>
#include <string>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/config.hpp"

namespace astrodeck {

enum class SensorServiceMode { kMeasure, kCalibrate };
const char* SensorServiceModeName(SensorServiceMode mode);  // measure, calibrate
bool ParseSensorServiceMode(const std::string& text, SensorServiceMode* out);
inline constexpr const char* kSensorServiceModeAllowed = "one of measure, calibrate";

struct SensorServiceConfig {
  // Where the installation calibration is loaded from at start and written to (atomically,
  // previous kept as .bak). Relative paths are relative to the working directory. Empty:
  // calibration-<sensor>.yaml, e.g. calibration-A1.yaml.
  std::string calibration_file;
  // calibrate: accumulate dock frames from the start (also started by CALIBRATION_START).
  SensorServiceMode start_mode = SensorServiceMode::kMeasure;
  // In calibration, solve after this many solved frames; 0 = wait for CALIBRATION_STOP.
  int calibration_frames = 0;
  // A ship position older than this (relative to the frame's time) is stale: the service
  // keeps using it but reports DEGRADED. Weather uses WeatherConfig::max_age_s.
  double max_position_age_s = 10.0;
  // Heartbeat period of ServiceStatus, s.
  double status_period_s = 1.0;
  // A new calibration whose installation moved more than this from the active one (rotation
  // angle, arcsec) is saved and published as a candidate for the operator to accept or reject;
  // the active one stays in use. 0: every re-calibration waits for the operator. The first
  // calibration (none active) is used at once.
  double candidate_threshold_arcsec = 60.0;
  // ServiceStatus.service_id; 0 = 100 + the sensor id.
  std::uint32_t service_id = 0;
  CalibrationConfig calibration;
  ConfigIssues Validate() const;
};

}  // namespace astrodeck
