#include "astrodeck/core/scenario.hpp"

#include "validation.hpp"

namespace astrodeck {
namespace {

using detail::CheckClosed;
using detail::Text;

void CheckTerms(ConfigIssues& issues, const std::vector<Sinusoid>& terms, const std::string& key) {
  for (std::size_t i = 0; i < terms.size(); ++i) {
    AppendIssues(issues, terms[i].Validate(), key + "[" + std::to_string(i) + "]");
  }
}

}  // namespace

ConfigIssues Sinusoid::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "amplitude_deg", amplitude_deg, -45.0, 45.0, " deg");
  CheckClosed(issues, "period_s", period_s, 0.1, 3600.0, " s");
  CheckClosed(issues, "phase_deg", phase_deg, -360.0, 360.0, " deg");
  return issues;
}

ConfigIssues AttitudeMotionConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "heading_deg", heading_deg, 0.0, 360.0, " deg");
  CheckClosed(issues, "pitch_deg", pitch_deg, -30.0, 30.0, " deg");
  CheckClosed(issues, "roll_deg", roll_deg, -45.0, 45.0, " deg");
  CheckTerms(issues, heading_terms, "heading_terms");
  CheckTerms(issues, pitch_terms, "pitch_terms");
  CheckTerms(issues, roll_terms, "roll_terms");
  return issues;
}

ConfigIssues TrackConfig::Validate() const {
  ConfigIssues issues;
  AppendIssues(issues, start.Validate(), "start");
  CheckClosed(issues, "course_deg", course_deg, 0.0, 360.0, " deg");
  CheckClosed(issues, "speed_mps", speed_mps, 0.0, 30.0, " m/s");
  return issues;
}

ConfigIssues SimulatedSensorConfig::Validate() const {
  ConfigIssues issues;
  AppendIssues(issues, sensor.Validate(), "sensor");
  AppendIssues(issues, true_installation.Validate(), "true_installation");
  if (!(frames >= 1 && frames <= 1000000)) {
    issues.push_back({"frames", std::to_string(frames), "[1, 1000000]"});
  }
  CheckClosed(issues, "time_offset_s", time_offset_s, -10.0, 10.0, " s");
  AppendIssues(issues, mount_motion.Validate(), "mount_motion");
  AppendIssues(issues, flexure.Validate(), "flexure");
  CheckClosed(issues, "timestamp_jitter_s", timestamp_jitter_s, 0.0, 1.0, " s");
  CheckClosed(issues, "focal_drift_ppm_per_hour", focal_drift_ppm_per_hour, -10000.0, 10000.0, " ppm/h");
  return issues;
}

ConfigIssues FalseObjectConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "satellite_streaks_per_frame", satellite_streaks_per_frame, 0.0, 10.0, "");
  CheckClosed(issues, "cosmic_rays_per_frame", cosmic_rays_per_frame, 0.0, 100.0, "");
  return issues;
}

ConfigIssues CloudConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "dropout_probability", dropout_probability, 0.0, 1.0, "");
  CheckClosed(issues, "max_clouded_transparency", max_clouded_transparency, 0.0, 1.0, "");
  return issues;
}

ConfigIssues MountMotionConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "sigma_roll_arcsec", sigma_roll_arcsec, 0.0, 3600.0, " arcsec");
  CheckClosed(issues, "sigma_y_arcsec", sigma_y_arcsec, 0.0, 3600.0, " arcsec");
  CheckClosed(issues, "sigma_z_arcsec", sigma_z_arcsec, 0.0, 3600.0, " arcsec");
  CheckClosed(issues, "correlation_time_s", correlation_time_s, 0.01, 86400.0, " s");
  return issues;
}

ConfigIssues FlexureConfig::Validate() const {
  ConfigIssues issues;
  // Hull flexure is arcseconds to arcminutes; a degree is a mis-entered installation.
  CheckClosed(issues, "offset_bow_arcsec", offset_bow_arcsec, -3600.0, 3600.0, " arcsec");
  CheckClosed(issues, "offset_up_arcsec", offset_up_arcsec, -3600.0, 3600.0, " arcsec");
  CheckClosed(issues, "offset_starboard_arcsec", offset_starboard_arcsec, -3600.0, 3600.0, " arcsec");
  CheckClosed(issues, "wander_sigma_arcsec", wander_sigma_arcsec, 0.0, 3600.0, " arcsec");
  CheckClosed(issues, "wander_correlation_time_s", wander_correlation_time_s, 0.01, 1.0e6, " s");
  return issues;
}

ConfigIssues GyroConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "rate_hz", rate_hz, 1.0, 10000.0, " Hz");
  CheckClosed(issues, "noise_arcsec_per_s", noise_arcsec_per_s, 0.0, 36000.0, " arcsec/s");
  return issues;
}

ConfigIssues ScenarioConfig::Validate() const {
  ConfigIssues issues;
  if (name.empty()) issues.push_back({"name", "\"\"", "a non-empty string"});
  CheckClosed(issues, "frame_rate_hz", frame_rate_hz, 0.01, 100.0, " Hz");
  AppendIssues(issues, track.Validate(), "track");
  AppendIssues(issues, gyro.Validate(), "gyro");
  if (dock && track.speed_mps != 0.0) {
    issues.push_back({"track.speed_mps", Text(track.speed_mps), "0 in dock"});
  }
  AppendIssues(issues, attitude.Validate(), "attitude");
  AppendIssues(issues, weather.Validate(), "weather");
  AppendIssues(issues, earth_orientation.Validate(), "earth_orientation");
  CheckClosed(issues, "truth_wavelength_um", truth_wavelength_um, 0.3, 2.0, " um");
  CheckClosed(issues, "exposure_s", exposure_s, 1e-4, 10.0, " s");
  if (frame_rate_hz > 0.0 && exposure_s > 1.0 / frame_rate_hz) {
    issues.push_back({"exposure_s", Text(exposure_s), "at most 1 / frame_rate_hz"});
  }
  CheckClosed(issues, "seeing_sigma_arcsec", seeing_sigma_arcsec, 0.0, 30.0, " arcsec");
  CheckClosed(issues, "scintillation_sigma", scintillation_sigma, 0.0, 1.0, "");
  CheckClosed(issues, "magnitude_limit", magnitude_limit, -2.0, 9.0, " mag");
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
