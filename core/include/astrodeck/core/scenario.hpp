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

// Slow motion of each sensor in its mount, and of the image as a whole (tip-tilt): a
// first-order Gauss-Markov rotation m(t) in sensor axes about the true installation,
//   R_deck_from_sensor(t) = R_deck_from_sensor_true * exp([m(t)]x),
//   m(t + dt) = a m(t) + sqrt(1 - a^2) sigma n,  a = exp(-dt / tau),  n ~ N(0, 1) per axis,
// stationary with zero mean, per-axis variance sigma^2 and correlation exp(-|dt| / tau).
// Each sensor has its own (SimulatedSensorConfig) and draws its own path. It is a common rotation of all the frame's stars, so it
// never shows in star residuals; frames close in time share it, which is what makes a dock
// session worth fewer independent frames than it has.
struct MountMotionConfig {
  double sigma_roll_arcsec = 0.0;  // about the boresight (sensor X)
  // About sensor Y (image up): moves the boresight sideways, i.e. in azimuth for a level
  // sensor; about sensor Z (image right): moves it up and down, in elevation.
  double sigma_y_arcsec = 0.0;
  double sigma_z_arcsec = 0.0;
  double correlation_time_s = 5.0;
  bool enabled() const { return sigma_roll_arcsec > 0.0 || sigma_y_arcsec > 0.0 || sigma_z_arcsec > 0.0; }
  ConfigIssues Validate() const;
};

// Deck flexure at sea: the hull bends with sea state, temperature and load, and that moves a
// head relative to the deck frame it was calibrated in (the installation truth stays the dock
// one). A rotation f(t) in DECK axes (bow, up, starboard), outside the installation:
//   R_deck_from_sensor(t) = exp([f(t)]x) R_deck_from_sensor_true exp([m(t)]x),
//   f(t) = offset + w(t),
// w a first-order Gauss-Markov process (the same model as MountMotionConfig) with sigma
// wander_sigma_arcsec per axis and correlation time wander_correlation_time_s: a slow wander
// about the static offset. Each head draws its own path.
struct FlexureConfig {
  double offset_bow_arcsec = 0.0;        // about the deck X axis (bow)
  double offset_up_arcsec = 0.0;         // about the deck Y axis (up): a change of azimuth
  double offset_starboard_arcsec = 0.0;  // about the deck Z axis (starboard)
  double wander_sigma_arcsec = 0.0;
  double wander_correlation_time_s = 600.0;
  bool enabled() const {
    return offset_bow_arcsec != 0.0 || offset_up_arcsec != 0.0 || offset_starboard_arcsec != 0.0 ||
           wander_sigma_arcsec > 0.0;
  }
  ConfigIssues Validate() const;
};

// A gyro (or INS) on the deck: its angular rate omega_deck (dR_dp_from_deck/dt =
// R_dp_from_deck [omega_deck]x) sampled at rate_hz with white noise, written as rates.csv
// (docs/simulator.md) and read by `astrodeck fuse --rates`.
struct GyroConfig {
  bool enabled = false;
  double rate_hz = 100.0;
  double noise_arcsec_per_s = 1.0;  // 1 sigma per axis per sample
  ConfigIssues Validate() const;
};

struct SimulatedSensorConfig {
  std::string sensor_config;  // path of the sensor YAML (camera), relative to the scenario
  SensorConfig sensor;        // loaded from sensor_config
  InstallationAnglesDeg true_installation;
  int frames = 100;            // number of frames
  double time_offset_s = 0.0;  // exposure offset relative to the scenario clock
  MountMotionConfig mount_motion;  // none by default
  FlexureConfig flexure;           // none by default
  // The camera's time stamp: the reported mid-exposure is the true one plus N(0, this) per
  // frame, s ([0, 1]); frames.csv and RawImage carry the reported time, the truth the true.
  double timestamp_jitter_s = 0.0;
  // A slow focal-length drift (thermal): f(t) = f (1 + drift t / 3600 s * 1e-6), ppm per
  // hour ([-10000, 10000]); the estimator keeps the sensor file's f.
  double focal_drift_ppm_per_hour = 0.0;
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
  // Scintillation: each star's flux in each frame times (1 + this * n), n ~ N(0, 1), at
  // least 0 (relative 1 sigma).
  double scintillation_sigma = 0.0;
  double magnitude_limit = 7.5;      // faintest catalog star rendered
  ImagingConfig imaging;
  FalseObjectConfig false_objects;
  CloudConfig clouds;
  GyroConfig gyro;  // none by default
  std::uint64_t seed = 1;
  std::vector<SimulatedSensorConfig> sensors;
  ConfigIssues Validate() const;
};

}  // namespace astrodeck
