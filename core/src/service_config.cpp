#include "astrodeck/core/service_config.hpp"

#include "validation.hpp"

namespace astrodeck {

const char* SensorServiceModeName(SensorServiceMode mode) {
  return mode == SensorServiceMode::kCalibrate ? "calibrate" : "measure";
}

bool ParseSensorServiceMode(const std::string& text, SensorServiceMode* out) {
  if (text == "measure") {
    *out = SensorServiceMode::kMeasure;
  } else if (text == "calibrate") {
    *out = SensorServiceMode::kCalibrate;
  } else {
    return false;
  }
  return true;
}

ConfigIssues SensorServiceConfig::Validate() const {
  ConfigIssues issues;
  if (calibration_frames < 0 || calibration_frames > 1000000) {
    issues.push_back({"calibration_frames", std::to_string(calibration_frames), "[0, 1000000] (0 = until STOP)"});
  }
  detail::CheckPositive(issues, "max_position_age_s", max_position_age_s, 86400.0, " s");
  detail::CheckClosed(issues, "status_period_s", status_period_s, 0.05, 60.0, " s");
  detail::CheckClosed(issues, "candidate_threshold_arcsec", candidate_threshold_arcsec, 0.0, 36000.0, " arcsec");
  AppendIssues(issues, calibration.Validate(), "calibration");
  return issues;
}

}  // namespace astrodeck
