// Plain configuration structs with defaults and validation. No parsing here: YAML is read
// in one place (services/io, astrodeck::io) into these structs. Angles in config are degrees
// (the _deg fields) because people read and write them; algorithms take radians.
//
// Validate() returns every problem found, each naming the key (dotted path relative to the
// struct), the bad value and the allowed range, so a loader can add file and line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "astrodeck/core/frames.hpp"

namespace astrodeck {

struct ConfigIssue {
  std::string key;      // dotted path relative to the validated struct, e.g. "camera.width_px"
  std::string value;    // the offending value as text
  std::string allowed;  // human-readable allowed range or set
};
using ConfigIssues = std::vector<ConfigIssue>;

// Prefixes every issue's key with `prefix.`; used to nest struct validations.
void AppendIssues(ConfigIssues& into, const ConfigIssues& from, const std::string& prefix);

// One line for a person: "prefix.key = value outside allowed" (no prefix: "key = ...").
std::string DescribeIssue(const ConfigIssue& issue, const std::string& prefix = "");

// Star-sensor heads A1 to A8; the id is the number (sensor_id on the wire). A1 (stern) and A2
// (port) are the IDL constants SENSOR_ID_A1/SENSOR_ID_A2 (idl/common.idl) and the bundled
// heads; further heads (A3..A8) are valid anywhere a head is named.
enum class SensorId : std::uint32_t { kA1 = 1, kA2 = 2, kA3 = 3, kA4 = 4, kA5 = 5, kA6 = 6, kA7 = 7, kA8 = 8 };
inline constexpr std::uint32_t kMaxSensorHeads = 8;
const char* SensorIdName(SensorId id);  // "A1".."A8"
// Parses "A1".."A8" (case-insensitive). Returns false for anything else.
bool ParseSensorId(const std::string& text, SensorId* out);
inline constexpr const char* kSensorIdAllowed = "one of A1 to A8 (A1 stern, A2 port)";

enum class RefractionModel { kNone, kPaper, kErfa };
const char* RefractionModelName(RefractionModel model);
bool ParseRefractionModel(const std::string& text, RefractionModel* out);
inline constexpr const char* kRefractionModelAllowed = "one of none, paper, erfa";

// OpenCV-style lens distortion in normalised image coordinates (x right, y down, both
// divided by the focal length): radial k1, k2, k3 and tangential p1, p2. Zero = pinhole.
struct DistortionConfig {
  double k1 = 0.0;
  double k2 = 0.0;
  double k3 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  bool IsZero() const { return k1 == 0.0 && k2 == 0.0 && k3 == 0.0 && p1 == 0.0 && p2 == 0.0; }
  ConfigIssues Validate() const;
};

// Pinhole camera per paper eq. 4. Defaults are the paper's Table 1 sensor A1.
struct CameraConfig {
  double focal_length_mm = 94.938;
  double pixel_pitch_mm = 0.013;
  double principal_point_col_px = 512.556;  // principal point as (column, row)
  double principal_point_row_px = 497.985;
  int width_px = 1024;
  int height_px = 1024;
  int bit_depth = 16;  // of the raw images: 8 or 16
  DistortionConfig distortion;
  ConfigIssues Validate() const;
};

// Installation angles in degrees; the structure of R_deck_from_sensor (core/frames.hpp).
struct InstallationAnglesDeg {
  double azimuth_deg = 0.0;    // from the bow toward starboard, [0, 360)
  double elevation_deg = 0.0;  // above the deck plane, [-90, 90]
  double roll_deg = 0.0;       // about the boresight, (-180, 180]
  ConfigIssues Validate() const;
};

// Degrees (configuration, files) to radians (algorithms): the one place for these triples.
InstallationAngles InstallationAnglesFromDeg(const InstallationAnglesDeg& angles);
// Any struct with heading_deg, pitch_deg and roll_deg (a reference or scenario attitude).
template <typename HeadingPitchRollDeg>
ShipAttitudeAngles ShipAttitudeAnglesFromDeg(const HeadingPitchRollDeg& angles) {
  return {angles.heading_deg * kDegToRad, angles.pitch_deg * kDegToRad, angles.roll_deg * kDegToRad};
}

struct SensorConfig {
  SensorId id = SensorId::kA1;
  std::string name = "A1 stern";
  CameraConfig camera;
  // Design (nominal) installation; the calibrated one comes from dock calibration.
  InstallationAnglesDeg design_installation;
  double effective_wavelength_um = 0.65;  // for refraction; sensor's effective passband
  RefractionModel refraction_model = RefractionModel::kErfa;
  double magnitude_limit = 6.5;  // faintest V magnitude used for identification
  // Navigation stars closer than this to another star blend in the image and are dropped
  // (core/catalog.hpp SelectNavigationStars), in pixels at this camera's plate scale.
  double blend_separation_px = 2.0;
  ConfigIssues Validate() const;
};

// WGS84 geodetic site.
struct SiteConfig {
  double latitude_deg = 31.90;
  double longitude_deg = 120.26;  // east positive
  double height_m = 5.0;          // above the ellipsoid
  ConfigIssues Validate() const;
};

struct WeatherConfig {
  double temperature_c = 11.10;
  double pressure_hpa = 1021.70;  // 0 turns refraction off
  double relative_humidity = 0.5;  // 0..1
  // Values older than this are stale; services then degrade (see docs/services.md).
  double max_age_s = 600.0;
  ConfigIssues Validate() const;
};

struct EarthOrientationConfig {
  double dut1_s = 0.0;      // UT1 - UTC, |dut1| < 0.9 s by definition of UTC
  double xp_arcsec = 0.0;   // polar motion
  double yp_arcsec = 0.0;
  ConfigIssues Validate() const;
};

// The fixed orientation of a radar mount relative to the deck (same Euler structure).
struct RadarMountConfig {
  std::uint32_t id = 1;
  std::string name = "radar-1";
  // The angles of R_deck_from_mount, the same structure as a sensor's R_deck_from_sensor.
  InstallationAnglesDeg installation;
  // 1 sigma of the mount's own installation, per axis (isotropic), arcsec; 0: exact.
  double sigma_arcsec = 0.0;
  ConfigIssues Validate() const;
};

// One head of the fusion: its id and its sensor file (relative to the fusion file).
struct FusionHeadConfig {
  SensorId id = SensorId::kA1;
  std::string sensor_file;
  // 1 sigma of the head's time stamps against the true mid-exposure (its clock and trigger),
  // s, [0, 0.1]. A stamp off by dt puts the head's stars at another attitude, omega dt away:
  // fusion adds omega omega^T sigma^2 (deck axes) to the head's common error.
  double timestamp_sigma_s = 0.0;
  // The head's motion in its mount at sea, 1 sigma per sensor axis (roll about the boresight,
  // cross Y, cross Z), arcsec, [0, 3600]: a rotation common to all its stars that neither its
  // stars nor its calibration show (scenario.hpp MountMotionConfig is the simulator's). The dock
  // calibration's per-frame std, less its star noise, measures it. Non-zero for any used head:
  // fusion weights the heads by their own solutions' covariances (fusion.hpp WEIGHTING).
  double mount_sigma_roll_arcsec = 0.0;
  double mount_sigma_y_arcsec = 0.0;
  double mount_sigma_z_arcsec = 0.0;
  ConfigIssues Validate() const;
};

// How the ship's rotation between two heads' exposures is known (core/angular_motion.hpp).
struct MotionModelConfig {
  // The recent single-head attitudes fitted, s before the epoch.
  double window_s = 0.5;
  // Degree of the polynomial fitted to the rotation vector over the window: 1 (constant rate)
  // to 3.
  int polynomial_degree = 3;
  // An angular-rate input (gyro, INS) older than this at the epoch is not used, s.
  double max_rate_age_s = 0.2;
  ConfigIssues Validate() const;
};

// The head-alignment (hull flexure) monitor (core/head_alignment.hpp).
struct AlignmentMonitorConfig {
  // Epochs within this time before the latest are averaged, s.
  double window_s = 60.0;
  // Alarm when the mean misalignment of a pair exceeds this angle (and is significant), arcsec.
  double alarm_arcsec = 10.0;
  // No alarm before this many epochs are in the window.
  int min_epochs = 10;
  ConfigIssues Validate() const;
};

// Fusion of the heads into the ship attitude and the radar-mount attitudes (core/fusion.hpp).
struct FusionConfig {
  // The heads, 1 to 8, each once. The first is the reference head: the fused epochs are its
  // mid-exposure epochs (the next head's when it is missing).
  std::vector<FusionHeadConfig> heads = {{SensorId::kA1, "sensors/a1.yaml"}, {SensorId::kA2, "sensors/a2.yaml"}};
  // A head whose exposure is further than this from the epoch is not used, s.
  double max_skew_s = 0.06;
  // A head contributes only with at least this many used stars.
  int min_stars_per_sensor = 4;
  // astrodeck-fusion: a head's latest frame older than this (against the newest input) is
  // missing, and the next head gives the epochs when the reference head is, s.
  double max_sensor_age_s = 0.5;
  // A head whose attitude disagrees with the other heads' by more than this chi-square
  // (3 degrees of freedom, with both covariances) is left out.
  double consistency_chi2 = 30.0;
  MotionModelConfig motion;
  AlignmentMonitorConfig alignment;
  std::vector<RadarMountConfig> radar_mounts = {RadarMountConfig{}};
  std::vector<SensorId> HeadIds() const;  // the heads' ids, in order
  ConfigIssues Validate() const;
};

}  // namespace astrodeck
