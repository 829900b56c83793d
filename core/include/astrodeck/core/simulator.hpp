// The simulator's forward model for one sensor: catalog stars -> observed directions (full
// apparent place, the scenario's truth refraction) -> seeing jitter -> deck frame (true ship
// attitude) -> sensor frame (TRUE installation) -> pixels (camera model), with the star's
// track during the exposure for motion blur. Produces what RenderFrame() draws plus the
// truth. Deterministic: frame k of sensor s depends only on (seed, s, k).
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "astrodeck/core/apparent_place.hpp"
#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/render.hpp"
#include "astrodeck/core/scenario.hpp"
#include "astrodeck/core/ship_motion.hpp"

namespace astrodeck {

inline constexpr double kEarthRotationRadPerS = 7.292115e-5;

struct TruthStar {
  std::uint32_t hip = 0;
  double v_mag = 0.0;
  PixelCoord pixel;              // mid-exposure, seeing included: where the centroid belongs
  double electrons = 0.0;        // expected signal (before transparency)
  double true_elevation_rad = 0.0;
  double refraction_rad = 0.0;   // truth model
  // Its image in RenderInput::stars: tracks [first_track, first_track + track_count) (a trail
  // is rendered in pieces); what the Cramer-Rao bound (cramer_rao.hpp) integrates.
  std::size_t first_track = 0;
  std::size_t track_count = 0;
};

struct SimulatedFrame {
  int index = 0;
  double t_s = 0.0;  // mid-exposure, seconds since the scenario start
  UtcTime utc;       // mid-exposure (true)
  std::int64_t utc_unix_ns = 0;
  // What the camera reports as the mid-exposure: utc plus the timestamp jitter
  // (SimulatedSensorConfig::timestamp_jitter_s). The estimator is given this one.
  UtcTime stamp_utc;
  std::int64_t stamp_unix_ns = 0;
  double focal_length_mm = 0.0;  // the camera's actual focal length in this frame (drift)
  SiteConfig position;
  ShipAttitudeAngles ship_attitude;  // at mid-exposure
  Mat3 R_dp_from_deck = Mat3::Identity();
  // The sensor's actual attitude at mid-exposure: the true installation moved by the deck
  // flexure and the mount motion (scenario.hpp FlexureConfig, MountMotionConfig),
  // R_dp_from_deck exp([f]x) R_deck_from_sensor exp([m]x).
  Mat3 R_dp_from_sensor = Mat3::Identity();
  Vec3 mount_offset_rad = Vec3::Zero();  // m, sensor axes (roll, cross Y, cross Z)
  Vec3 flexure_deck_rad = Vec3::Zero();  // f, deck axes (bow, up, starboard)
  std::vector<TruthStar> stars;  // mid-exposure position inside the image
  bool clouded = false;
  RenderInput render;
};

class SensorSimulator {
 public:
  // `scenario` must be valid (Validate() empty) and `sensor_index` < scenario.sensors.size().
  SensorSimulator(const ScenarioConfig& scenario, std::size_t sensor_index, const StarCatalog& catalog);

  SimulatedFrame Frame(int index) const;
  // The engine for frame `index`'s image noise; independent of the forward model's draws.
  std::mt19937_64 ImageRng(int index) const;

  // The true (nominal) installation; a frame's actual one includes its mount offset.
  const Mat3& R_deck_from_sensor() const { return R_deck_from_sensor_; }
  // The mount-motion rotation m of frame `index` (zero without mount motion).
  Vec3 MountOffset(int index) const;
  // The deck-flexure rotation f of frame `index` (zero without flexure).
  Vec3 Flexure(int index) const;
  const SimulatedSensorConfig& sensor() const { return sensor_; }
  std::size_t candidate_count() const { return candidates_.size(); }
  double FrameTime(int index) const;

 private:
  std::mt19937_64 Rng(int index, std::uint64_t stream) const;
  // A first-order Gauss-Markov rotation vector at the frame times (scenario.hpp).
  std::vector<Vec3> GaussMarkovPath(const Vec3& sigma_rad, double correlation_time_s, std::mt19937_64& rng) const;

  ScenarioConfig scenario_;
  SimulatedSensorConfig sensor_;
  std::size_t sensor_index_;
  PinholeCamera camera_;
  ShipMotion motion_;
  Refraction truth_refraction_;
  Mat3 R_deck_from_sensor_;
  std::vector<CatalogStar> candidates_;  // stars that can enter the field during the run
  std::vector<Vec3> mount_offsets_rad_;  // m per frame, drawn once for the whole run
  std::vector<Vec3> flexure_deck_rad_;   // f per frame, drawn once for the whole run
};

// The scenario's gyro (GyroConfig) over [0, duration_s] of the scenario clock: its samples in
// time order, each with the noise's covariance. Own random stream: the frames do not change.
struct GyroSample {
  double t_s = 0.0;
  UtcTime utc;
  std::int64_t utc_unix_ns = 0;
  Vec3 omega_deck = Vec3::Zero();  // rad/s, measured (truth + noise)
  double sigma_rad_per_s = 0.0;    // per axis
};
std::vector<GyroSample> SimulateGyro(const ScenarioConfig& scenario, double duration_s);

}  // namespace astrodeck
