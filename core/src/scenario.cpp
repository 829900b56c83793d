#include "astrodeck/core/scenario.hpp"

#include <sstream>

namespace astrodeck {
namespace {

std::string Text(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

void Check(ConfigIssues& issues, const std::string& key, double value, double lo, double hi,
           const std::string& allowed) {
  if (!(value >= lo && value <= hi)) issues.push_back({key, Text(value), allowed});
}

void CheckTerms(ConfigIssues& issues, const std::vector<Sinusoid>& terms, const std::string& key) {
  for (std::size_t i = 0; i < terms.size(); ++i) {
    AppendIssues(issues, terms[i].Validate(), key + "[" + std::to_string(i) + "]");
  }
}

}  // namespace

ConfigIssues Sinusoid::Validate() const {
  ConfigIssues issues;
  Check(issues, "amplitude_deg", amplitude_deg, -45.0, 45.0, "[-45, 45] deg");
  Check(issues, "period_s", period_s, 0.1, 3600.0, "[0.1, 3600] s");
  Check(issues, "phase_deg", phase_deg, -360.0, 360.0, "[-360, 360] deg");
  return issues;
}

ConfigIssues AttitudeMotionConfig::Validate() const {
  ConfigIssues issues;
  Check(issues, "heading_deg", heading_deg, 0.0, 360.0, "[0, 360] deg");
  Check(issues, "pitch_deg", pitch_deg, -30.0, 30.0, "[-30, 30] deg");
  Check(issues, "roll_deg", roll_deg, -45.0, 45.0, "[-45, 45] deg");
  CheckTerms(issues, heading_terms, "heading_terms");
  CheckTerms(issues, pitch_terms, "pitch_terms");
  CheckTerms(issues, roll_terms, "roll_terms");
  return issues;
}

ConfigIssues TrackConfig::Validate() const {
  ConfigIssues issues;
  AppendIssues(issues, start.Validate(), "start");
  Check(issues, "course_deg", course_deg, 0.0, 360.0, "[0, 360] deg");
  Check(issues, "speed_mps", speed_mps, 0.0, 30.0, "[0, 30] m/s");
  return issues;
}

ConfigIssues SimulatedSensorConfig::Validate() const {
  ConfigIssues issues;
  AppendIssues(issues, sensor.Validate(), "sensor");
  AppendIssues(issues, true_installation.Validate(), "true_installation");
  if (!(frames >= 1 && frames <= 1000000)) {
    issues.push_back({"frames", std::to_string(frames), "[1, 1000000]"});
  }
  Check(issues, "time_offset_s", time_offset_s, -10.0, 10.0, "[-10, 10] s");
  return issues;
}

ConfigIssues FalseObjectConfig::Validate() const {
  ConfigIssues issues;
  Check(issues, "satellite_streaks_per_frame", satellite_streaks_per_frame, 0.0, 10.0, "[0, 10]");
  Check(issues, "cosmic_rays_per_frame", cosmic_rays_per_frame, 0.0, 100.0, "[0, 100]");
  return issues;
}

ConfigIssues CloudConfig::Validate() const {
  ConfigIssues issues;
  Check(issues, "dropout_probability", dropout_probability, 0.0, 1.0, "[0, 1]");
  Check(issues, "max_clouded_transparency", max_clouded_transparency, 0.0, 1.0, "[0, 1]");
  return issues;
}

ConfigIssues ScenarioConfig::Validate() const {
  ConfigIssues issues;
  if (name.empty()) issues.push_back({"name", "\"\"", "a non-empty string"});
  Check(issues, "frame_rate_hz", frame_rate_hz, 0.01, 100.0, "[0.01, 100] Hz");
  AppendIssues(issues, track.Validate(), "track");
  if (dock && track.speed_mps != 0.0) {
    issues.push_back({"track.speed_mps", Text(track.speed_mps), "0 in dock"});
  }
  AppendIssues(issues, attitude.Validate(), "attitude");
  AppendIssues(issues, weather.Validate(), "weather");
  AppendIssues(issues, earth_orientation.Validate(), "earth_orientation");
  Check(issues, "truth_wavelength_um", truth_wavelength_um, 0.3, 2.0, "[0.3, 2] um");
  Check(issues, "exposure_s", exposure_s, 1e-4, 10.0, "[0.0001, 10] s");
  if (frame_rate_hz > 0.0 && exposure_s > 1.0 / frame_rate_hz) {
    issues.push_back({"exposure_s", Text(exposure_s), "at most 1 / frame_rate_hz"});
  }
  Check(issues, "seeing_sigma_arcsec", seeing_sigma_arcsec, 0.0, 30.0, "[0, 30] arcsec");
  Check(issues, "magnitude_limit", magnitude_limit, -2.0, 9.0, "[-2, 9] mag");
  AppendIssues(issues, imaging.Validate(), "imaging");
  AppendIssues(issues, false_objects.Validate(), "false_objects");
  AppendIssues(issues, clouds.Validate(), "clouds");
  if (sensors.empty()) issues.push_back({"sensors", "[]", "at least one sensor"});
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    AppendIssues(issues, sensors[i].Validate(), "sensors[" + std::to_string(i) + "]");
    for (std::size_t j = 0; j < i; ++j) {
      if (sensors[j].sensor.id == sensors[i].sensor.id) {
        issues.push_back({"sensors[" + std::to_string(i) + "].sensor_config",
                          SensorIdName(sensors[i].sensor.id), "each sensor id at most once"});
      }
    }
  }
  return issues;
}

}  // namespace astrodeck
