// Simulation scenarios (plain structs; YAML is read in services/io). A scenario is the
// simulator's TRUTH: the true ship attitude and track, the true installation of each sensor,
// weather, Earth orientation and noise. The estimator never sees it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "astrodeck/core/config.hpp"
#include "astrodeck/core/render.hpp"
#include "astrodeck/core/time.hpp"

namespace astrodeck {

// One sinusoidal term: amplitude * sin(2 pi t / period + phase).
struct Sinusoid {
  double amplitude_deg = 0.0;
  double period_s = 10.0;
  double phase_deg = 0.0;
  ConfigIssues Validate() const;
};

// Each Euler angle is a base value plus a sum of sinusoids (in dock: base only).
struct AttitudeMotionConfig {
  double heading_deg = 0.0;
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
  std::vector<Sinusoid> heading_terms;
  std::vector<Sinusoid> pitch_terms;
  std::vector<Sinusoid> roll_terms;
  ConfigIssues Validate() const;
};

// A fixed dock site (speed 0) or a straight track at constant course and speed.
struct TrackConfig {
  SiteConfig start;
  double course_deg = 0.0;  // over ground, from north toward east
  double speed_mps = 0.0;
  ConfigIssues Validate() const;
};

struct SimulatedSensorConfig {
  std::string sensor_config;  // path of the sensor YAML (camera), relative to the scenario
  SensorConfig sensor;        // loaded from sensor_config
  InstallationAnglesDeg true_installation;
  int frames = 100;            // number of frames
  double time_offset_s = 0.0;  // exposure offset relative to the scenario clock
  ConfigIssues Validate() const;
};

struct FalseObjectConfig {
  double satellite_streaks_per_frame = 0.0;  // Poisson mean
  double cosmic_rays_per_frame = 0.0;        // Poisson mean
  ConfigIssues Validate() const;
};

struct CloudConfig {
  // Probability that a frame is clouded; a clouded frame's transparency is uniform in
  // [0, max_clouded_transparency] (few or no stars).
  double dropout_probability = 0.0;
  double max_clouded_transparency = 0.2;
  ConfigIssues Validate() const;
};

struct ScenarioConfig {
  std::string name = "scenario";
  UtcTime start_utc;
  double frame_rate_hz = 10.0;
  bool dock = true;  // dock: reference_attitude published/written; at sea: position per frame
  TrackConfig track;
  AttitudeMotionConfig attitude;
  WeatherConfig weather;
  EarthOrientationConfig earth_orientation;
  RefractionModel truth_refraction_model = RefractionModel::kPaper;
  double truth_wavelength_um = 0.65;
  double exposure_s = 0.1;
  double seeing_sigma_arcsec = 1.0;  // per star, per axis, per frame
  double magnitude_limit = 7.5;      // faintest catalog star rendered
  ImagingConfig imaging;
  FalseObjectConfig false_objects;
  CloudConfig clouds;
  std::uint64_t seed = 1;
  std::vector<SimulatedSensorConfig> sensors;
  ConfigIssues Validate() const;
};

}  // namespace astrodeck
