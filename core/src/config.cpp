#include "astrodeck/core/config.hpp"

#include "validation.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

namespace astrodeck {
namespace {

using detail::CheckClosed;
using detail::CheckHalfOpen;
using detail::CheckOpenClosed;
using detail::CheckPositive;

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

}  // namespace

void AppendIssues(ConfigIssues& into, const ConfigIssues& from, const std::string& prefix) {
  for (const ConfigIssue& issue : from) {
    into.push_back({prefix + "." + issue.key, issue.value, issue.allowed});
  }
}

const char* SensorIdName(SensorId id) {
  static constexpr const char* kNames[] = {"A1", "A2", "A3", "A4", "A5", "A6", "A7", "A8"};
  const auto index = static_cast<std::uint32_t>(id);
  return index >= 1 && index <= kMaxSensorHeads ? kNames[index - 1] : "?";
}

bool ParseSensorId(const std::string& text, SensorId* out) {
  const std::string lower = Lower(text);
  if (lower.size() != 2 || lower[0] != 'a' || lower[1] < '1' || lower[1] > '0' + static_cast<int>(kMaxSensorHeads)) {
    return false;
  }
  *out = static_cast<SensorId>(lower[1] - '0');
  return true;
}

const char* RefractionModelName(RefractionModel model) {
  switch (model) {
    case RefractionModel::kNone: return "none";
    case RefractionModel::kPaper: return "paper";
    case RefractionModel::kErfa: return "erfa";
  }
  return "?";
}

bool ParseRefractionModel(const std::string& text, RefractionModel* out) {
  const std::string lower = Lower(text);
  if (lower == "none") *out = RefractionModel::kNone;
  else if (lower == "paper") *out = RefractionModel::kPaper;
  else if (lower == "erfa") *out = RefractionModel::kErfa;
  else return false;
  return true;
}

ConfigIssues DistortionConfig::Validate() const {
  // Normalised coordinates reach ~0.1 over an 8 deg field; beyond these bounds the model
  // is no longer a small correction and the undistortion iteration is not guaranteed.
  ConfigIssues issues;
  CheckClosed(issues, "k1", k1, -10.0, 10.0);
  CheckClosed(issues, "k2", k2, -100.0, 100.0);
  CheckClosed(issues, "k3", k3, -1000.0, 1000.0);
  CheckClosed(issues, "p1", p1, -0.1, 0.1);
  CheckClosed(issues, "p2", p2, -0.1, 0.1);
  return issues;
}

ConfigIssues CameraConfig::Validate() const {
  ConfigIssues issues;
  // What a real camera can have: a 1 mm lens to a 10 m telescope; pixels of 0.5 to 100 um.
  CheckClosed(issues, "focal_length_mm", focal_length_mm, 1.0, 10000.0, " mm");
  CheckClosed(issues, "pixel_pitch_mm", pixel_pitch_mm, 0.0005, 0.1, " mm");
  if (!(width_px >= 8 && width_px <= 65536)) {
    issues.push_back({"width_px", std::to_string(width_px), "[8, 65536] px"});
  }
  if (!(height_px >= 8 && height_px <= 65536)) {
    issues.push_back({"height_px", std::to_string(height_px), "[8, 65536] px"});
  }
  CheckClosed(issues, "principal_point.col_px", principal_point_col_px, 0.0, width_px - 1.0, " px");
  CheckClosed(issues, "principal_point.row_px", principal_point_row_px, 0.0, height_px - 1.0, " px");
  if (bit_depth != 8 && bit_depth != 16) {
    issues.push_back({"bit_depth", std::to_string(bit_depth), "one of 8, 16"});
  }
  AppendIssues(issues, distortion.Validate(), "distortion");
  return issues;
}

ConfigIssues InstallationAnglesDeg::Validate() const {
  ConfigIssues issues;
  CheckHalfOpen(issues, "azimuth_deg", azimuth_deg, 0.0, 360.0, " deg");
  CheckClosed(issues, "elevation_deg", elevation_deg, -90.0, 90.0, " deg");
  CheckOpenClosed(issues, "roll_deg", roll_deg, -180.0, 180.0, " deg");
  return issues;
}

ConfigIssues SensorConfig::Validate() const {
  ConfigIssues issues;
  if (name.empty()) issues.push_back({"name", "\"\"", "a non-empty string"});
  AppendIssues(issues, camera.Validate(), "camera");
  AppendIssues(issues, design_installation.Validate(), "design_installation");
  // eraRefco's optical formula is calibrated for 0.3-2 um.
  CheckClosed(issues, "effective_wavelength_um", effective_wavelength_um, 0.3, 2.0, " um");
  CheckClosed(issues, "magnitude_limit", magnitude_limit, -2.0, 9.0, " mag");
  CheckClosed(issues, "blend_separation_px", blend_separation_px, 0.0, 50.0, " px");
  return issues;
}

ConfigIssues SiteConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "latitude_deg", latitude_deg, -90.0, 90.0, " deg");
  CheckClosed(issues, "longitude_deg", longitude_deg, -180.0, 360.0, " deg");
  CheckClosed(issues, "height_m", height_m, -500.0, 10000.0, " m");
  return issues;
}

ConfigIssues WeatherConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "temperature_c", temperature_c, -60.0, 60.0, " C");
  CheckClosed(issues, "pressure_hpa", pressure_hpa, 0.0, 1200.0, " hPa");
  CheckClosed(issues, "relative_humidity", relative_humidity, 0.0, 1.0);
  CheckPositive(issues, "max_age_s", max_age_s, 86400.0, " s");
  return issues;
}

ConfigIssues EarthOrientationConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "dut1_s", dut1_s, -0.9, 0.9, " s");
  CheckClosed(issues, "xp_arcsec", xp_arcsec, -1.0, 1.0, " arcsec");
  CheckClosed(issues, "yp_arcsec", yp_arcsec, -1.0, 1.0, " arcsec");
  return issues;
}

ConfigIssues RadarMountConfig::Validate() const {
  ConfigIssues issues;
  if (id == 0) issues.push_back({"id", "0", "an integer >= 1"});
  if (name.empty()) issues.push_back({"name", "\"\"", "a non-empty string"});
  AppendIssues(issues, installation.Validate(), "installation");
  CheckClosed(issues, "sigma_arcsec", sigma_arcsec, 0.0, 3600.0, " arcsec");
  return issues;
}

ConfigIssues FusionHeadConfig::Validate() const {
  ConfigIssues issues;
  if (sensor_file.empty()) issues.push_back({"sensor", "\"\"", "the head's sensor file"});
  CheckClosed(issues, "timestamp_sigma_s", timestamp_sigma_s, 0.0, 0.1, " s");
  CheckClosed(issues, "mount_motion.sigma_roll_arcsec", mount_sigma_roll_arcsec, 0.0, 3600.0, " arcsec");
  CheckClosed(issues, "mount_motion.sigma_y_arcsec", mount_sigma_y_arcsec, 0.0, 3600.0, " arcsec");
  CheckClosed(issues, "mount_motion.sigma_z_arcsec", mount_sigma_z_arcsec, 0.0, 3600.0, " arcsec");
  return issues;
}

ConfigIssues MotionModelConfig::Validate() const {
  ConfigIssues issues;
  CheckPositive(issues, "window_s", window_s, 10.0, " s");
  if (!(polynomial_degree >= 1 && polynomial_degree <= 3)) {
    issues.push_back({"polynomial_degree", std::to_string(polynomial_degree), "1, 2 or 3"});
  }
  CheckPositive(issues, "max_rate_age_s", max_rate_age_s, 10.0, " s");
  return issues;
}

ConfigIssues AlignmentMonitorConfig::Validate() const {
  ConfigIssues issues;
  CheckPositive(issues, "window_s", window_s, 86400.0, " s");
  CheckPositive(issues, "alarm_arcsec", alarm_arcsec, 3600.0, " arcsec");
  if (!(min_epochs >= 1 && min_epochs <= 100000)) {
    issues.push_back({"min_epochs", std::to_string(min_epochs), "[1, 100000]"});
  }
  return issues;
}

std::vector<SensorId> FusionConfig::HeadIds() const {
  std::vector<SensorId> ids;
  for (const FusionHeadConfig& head : heads) ids.push_back(head.id);
  return ids;
}

ConfigIssues FusionConfig::Validate() const {
  ConfigIssues issues;
  if (heads.empty() || heads.size() > kMaxSensorHeads) {
    issues.push_back({"heads", std::to_string(heads.size()) + " heads", "1 to 8 heads"});
  }
  std::set<SensorId> seen;
  for (std::size_t i = 0; i < heads.size(); ++i) {
    const std::string prefix = "heads[" + std::to_string(i) + "]";
    AppendIssues(issues, heads[i].Validate(), prefix);
    if (!seen.insert(heads[i].id).second) {
      issues.push_back({prefix + ".id", SensorIdName(heads[i].id), "each head at most once"});
    }
  }
  CheckPositive(issues, "max_skew_s", max_skew_s, 1.0, " s");
  if (!(min_stars_per_sensor >= 3 && min_stars_per_sensor <= 100)) {
    issues.push_back({"min_stars_per_sensor", std::to_string(min_stars_per_sensor), "[3, 100]"});
  }
  CheckPositive(issues, "max_sensor_age_s", max_sensor_age_s, 60.0, " s");
  CheckClosed(issues, "consistency_chi2", consistency_chi2, 7.81, 1e6,
              " (7.81: the 95 % point of chi-square with 3 degrees of freedom)");
  AppendIssues(issues, motion.Validate(), "motion");
  AppendIssues(issues, alignment.Validate(), "alignment");
  std::set<std::uint32_t> mount_ids;
  for (std::size_t i = 0; i < radar_mounts.size(); ++i) {
    const std::string prefix = "radar_mounts[" + std::to_string(i) + "]";
    AppendIssues(issues, radar_mounts[i].Validate(), prefix);
    if (!mount_ids.insert(radar_mounts[i].id).second) {
      issues.push_back({prefix + ".id", std::to_string(radar_mounts[i].id), "unique among mounts"});
    }
  }
  return issues;
}

InstallationAngles InstallationAnglesFromDeg(const InstallationAnglesDeg& angles) {
  return {angles.azimuth_deg * kDegToRad, angles.elevation_deg * kDegToRad, angles.roll_deg * kDegToRad};
}

std::string DescribeIssue(const ConfigIssue& issue, const std::string& prefix) {
  return (prefix.empty() ? issue.key : prefix + "." + issue.key) + " = " + issue.value + " outside " + issue.allowed;
}

}  // namespace astrodeck
