#include "astrodeck/core/simulator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>

namespace astrodeck {
namespace {

UtcTime AddSeconds(const UtcTime& start, double seconds) {
  // POSIX arithmetic: a run that spans a leap second would be off by 1 s after it.
  return UtcFromUnixNs(UnixNsFromUtc(start) + static_cast<std::int64_t>(std::llround(seconds * 1e9)));
}

double MaxExcursionDeg(const std::vector<Sinusoid>& terms) {
  double total = 0.0;
  for (const Sinusoid& term : terms) total += std::abs(term.amplitude_deg);
  return total;
}

// Rotates `v` by a small random angle: Gaussian, `sigma_rad` per axis perpendicular to v.
Vec3 Jitter(const Vec3& v, double sigma_rad, std::mt19937_64& rng) {
  if (sigma_rad <= 0.0) return v;
  std::normal_distribution<double> normal(0.0, sigma_rad);
  const Vec3 e1 = v.unitOrthogonal();
  const Vec3 e2 = v.cross(e1);
  return (v + normal(rng) * e1 + normal(rng) * e2).normalized();
}

// The apparent diurnal motion of a DP direction over dt seconds: rotation about the
// celestial pole (azimuth 0, elevation = latitude), westward.
Vec3 DiurnalShift(const Vec3& v_dp, double latitude_rad, double dt_s) {
  const Vec3 pole_dp(std::cos(latitude_rad), std::sin(latitude_rad), 0.0);
  return Eigen::AngleAxisd(-kEarthRotationRadPerS * dt_s, pole_dp) * v_dp;
}

int Poisson(double mean, std::mt19937_64& rng) {
  if (mean <= 0.0) return 0;
  return std::poisson_distribution<int>(mean)(rng);
}

}  // namespace

SensorSimulator::SensorSimulator(const ScenarioConfig& scenario, std::size_t sensor_index,
                                 const StarCatalog& catalog)
    : scenario_(scenario),
      sensor_(scenario.sensors.at(sensor_index)),
      sensor_index_(sensor_index),
      camera_(scenario.sensors.at(sensor_index).sensor.camera),
      motion_(scenario.attitude, scenario.track),
      truth_refraction_({scenario.truth_refraction_model, scenario.weather.pressure_hpa,
                         scenario.weather.temperature_c, scenario.weather.relative_humidity,
                         scenario.truth_wavelength_um}) {
  assert(scenario.Validate().empty());
  const InstallationAnglesDeg& angles = sensor_.true_installation;
  R_deck_from_sensor_ = DeckFromSensor({angles.azimuth_deg * kDegToRad,
                                        angles.elevation_deg * kDegToRad,
                                        angles.roll_deg * kDegToRad});
  // Candidates: stars within reach of the boresight over the whole run. Reach = half the
  // field diagonal + twice the attitude excursion + Earth rotation + track + margin.
  const double duration_s = sensor_.frames / scenario.frame_rate_hz + std::abs(sensor_.time_offset_s);
  const double excursion_deg = MaxExcursionDeg(scenario.attitude.heading_terms) +
                               MaxExcursionDeg(scenario.attitude.pitch_terms) +
                               MaxExcursionDeg(scenario.attitude.roll_terms);
  const double reach_rad = 0.5 * camera_.FieldOfViewDiagonalRad() + 2.0 * excursion_deg * kDegToRad +
                           kEarthRotationRadPerS * duration_s +
                           scenario.track.speed_mps * duration_s / 6.3e6 + 1.0 * kDegToRad;
  const double t0 = FrameTime(0);
  const SkyFrame sky = PrepareSkyFrame({AddSeconds(scenario.start_utc, t0), motion_.PositionAt(t0),
                                        scenario.earth_orientation});
  assert(sky.usable());
  const Vec3 boresight_dp = motion_.DpFromDeckAt(t0) * R_deck_from_sensor_.col(0);
  const double cos_reach = std::cos(std::min(reach_rad, kPi));
  for (const CatalogStar& star : catalog) {
    if (star.v_mag > scenario.magnitude_limit) continue;
    if (sky.Topocentric(star).v_dp.dot(boresight_dp) >= cos_reach) candidates_.push_back(star);
  }
  // The mount motion's and the flexure's paths at the frame times (each with its own random
  // stream, so a scenario without them renders exactly as before).
  const MountMotionConfig& mount = sensor_.mount_motion;
  if (mount.enabled()) {
    std::mt19937_64 rng = Rng(0, 3);
    mount_offsets_rad_ = GaussMarkovPath(
        Vec3(mount.sigma_roll_arcsec, mount.sigma_y_arcsec, mount.sigma_z_arcsec) * kArcsecToRad,
        mount.correlation_time_s, rng);
  }
  const FlexureConfig& flexure = sensor_.flexure;
  if (flexure.enabled()) {
    std::mt19937_64 rng = Rng(0, 4);
    const Vec3 offset_rad =
        Vec3(flexure.offset_bow_arcsec, flexure.offset_up_arcsec, flexure.offset_starboard_arcsec) * kArcsecToRad;
    flexure_deck_rad_ = GaussMarkovPath(Vec3::Constant(flexure.wander_sigma_arcsec * kArcsecToRad),
                                        flexure.wander_correlation_time_s, rng);
    for (Vec3& f : flexure_deck_rad_) f += offset_rad;
  }
}

std::vector<Vec3> SensorSimulator::GaussMarkovPath(const Vec3& sigma_rad, double correlation_time_s,
                                                   std::mt19937_64& rng) const {
  // First-order Gauss-Markov per axis, started from its stationary distribution:
  // x(t + dt) = a x(t) + sqrt(1 - a^2) sigma n,  a = exp(-dt / tau).
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Vec3> path;
  path.reserve(static_cast<std::size_t>(sensor_.frames));
  Vec3 x = Vec3(normal(rng), normal(rng), normal(rng)).cwiseProduct(sigma_rad);
  for (int k = 0; k < sensor_.frames; ++k) {
    if (k > 0) {
      const double a = std::exp(-(FrameTime(k) - FrameTime(k - 1)) / correlation_time_s);
      const Vec3 n(normal(rng), normal(rng), normal(rng));
      x = a * x + std::sqrt(1.0 - a * a) * n.cwiseProduct(sigma_rad);
    }
    path.push_back(x);
  }
  return path;
}

Vec3 SensorSimulator::MountOffset(int index) const {
  if (index < 0 || static_cast<std::size_t>(index) >= mount_offsets_rad_.size()) return Vec3::Zero();
  return mount_offsets_rad_[static_cast<std::size_t>(index)];
}

Vec3 SensorSimulator::Flexure(int index) const {
  if (index < 0 || static_cast<std::size_t>(index) >= flexure_deck_rad_.size()) return Vec3::Zero();
  return flexure_deck_rad_[static_cast<std::size_t>(index)];
}

double SensorSimulator::FrameTime(int index) const {
  return index / scenario_.frame_rate_hz + sensor_.time_offset_s;
}

std::mt19937_64 SensorSimulator::Rng(int index, std::uint64_t stream) const {
  std::seed_seq seq{static_cast<std::uint32_t>(scenario_.seed), static_cast<std::uint32_t>(scenario_.seed >> 32),
                    static_cast<std::uint32_t>(sensor_index_), static_cast<std::uint32_t>(index),
                    static_cast<std::uint32_t>(stream)};
  return std::mt19937_64(seq);
}

std::mt19937_64 SensorSimulator::ImageRng(int index) const { return Rng(index, 2); }

SimulatedFrame SensorSimulator::Frame(int index) const {
  std::mt19937_64 rng = Rng(index, 1);
  SimulatedFrame frame;
  frame.index = index;
  frame.t_s = FrameTime(index);
  frame.utc = AddSeconds(scenario_.start_utc, frame.t_s);
  frame.utc_unix_ns = UnixNsFromUtc(frame.utc);
  frame.stamp_unix_ns = frame.utc_unix_ns;
  if (sensor_.timestamp_jitter_s > 0.0) {
    std::mt19937_64 stamp_rng = Rng(index, 3);  // its own stream: the other draws stay as they were
    const double jitter_s = std::normal_distribution<double>(0.0, sensor_.timestamp_jitter_s)(stamp_rng);
    frame.stamp_unix_ns += static_cast<std::int64_t>(std::llround(jitter_s * 1e9));
  }
  frame.stamp_utc = UtcFromUnixNs(frame.stamp_unix_ns);
  // The focal length drifts with time; the rest of the camera model is the file's.
  CameraConfig drifted_camera = sensor_.sensor.camera;
  drifted_camera.focal_length_mm *= 1.0 + sensor_.focal_drift_ppm_per_hour * 1e-6 * frame.t_s / 3600.0;
  frame.focal_length_mm = drifted_camera.focal_length_mm;
  const std::optional<PinholeCamera> drifted =
      sensor_.focal_drift_ppm_per_hour != 0.0 ? std::optional<PinholeCamera>(std::in_place, drifted_camera) : std::nullopt;
  const PinholeCamera& camera_model = drifted ? *drifted : camera_;
  frame.position = motion_.PositionAt(frame.t_s);
  frame.ship_attitude = motion_.AttitudeAt(frame.t_s);
  frame.R_dp_from_deck = DpFromDeck(frame.ship_attitude);
  frame.mount_offset_rad = MountOffset(index);
  frame.flexure_deck_rad = Flexure(index);
  const Mat3 R_deck_from_sensor =
      ExpRotation(frame.flexure_deck_rad) * R_deck_from_sensor_ * ExpRotation(frame.mount_offset_rad);
  frame.R_dp_from_sensor = frame.R_dp_from_deck * R_deck_from_sensor;

  const Mat3 R_sensor_from_dp_mid = frame.R_dp_from_sensor.transpose();
  // The exposure in kBlurSegments equal parts: the star's path is rendered through the
  // attitudes at their boundaries, so an accelerating roll bends and spaces the trail as it
  // really does (one chord from start to end would move its centroid off the time-averaged
  // position by a T^2 / 8, ~2" at sea).
  constexpr int kBlurSegments = 4;
  Mat3 R_sensor_from_dp_at[kBlurSegments + 1];
  double dt_at[kBlurSegments + 1];
  for (int j = 0; j <= kBlurSegments; ++j) {
    dt_at[j] = scenario_.exposure_s * (static_cast<double>(j) / kBlurSegments - 0.5);
    R_sensor_from_dp_at[j] = (motion_.DpFromDeckAt(frame.t_s + dt_at[j]) * R_deck_from_sensor).transpose();
  }

  RenderInput& render = frame.render;
  const CameraConfig& camera = sensor_.sensor.camera;
  render.width_px = camera.width_px;
  render.height_px = camera.height_px;
  render.bit_depth = camera.bit_depth;
  render.exposure_s = scenario_.exposure_s;

  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  frame.clouded = uniform(rng) < scenario_.clouds.dropout_probability;
  render.transparency = frame.clouded ? uniform(rng) * scenario_.clouds.max_clouded_transparency : 1.0;

  const SkyFrame sky = PrepareSkyFrame({frame.utc, frame.position, scenario_.earth_orientation});
  assert(sky.usable());
  const double latitude_rad = frame.position.latitude_deg * kDegToRad;
  const double seeing_rad = scenario_.seeing_sigma_arcsec * kArcsecToRad;
  for (const CatalogStar& star : candidates_) {
    const ObservedPlace place = sky.Observe(star, truth_refraction_);
    if (place.status != ObservedPlaceStatus::kOk) continue;
    // Seeing is drawn for every candidate so each star's draw is independent of which others
    // happen to be in the field.
    const Vec3 v_dp = Jitter(place.v_dp, seeing_rad, rng);
    if ((R_sensor_from_dp_mid * v_dp).x() < 0.9) continue;  // > 25 deg off the boresight
    const Projection mid = camera_model.SensorToPixel(R_sensor_from_dp_mid * v_dp);
    Projection path[kBlurSegments + 1];
    bool behind = mid.status == ProjectionStatus::kBehindCamera;
    bool near = false;
    for (int j = 0; j <= kBlurSegments; ++j) {
      path[j] = camera_model.SensorToPixel(R_sensor_from_dp_at[j] * DiurnalShift(v_dp, latitude_rad, dt_at[j]));
      behind = behind || path[j].status == ProjectionStatus::kBehindCamera;
    }
    if (behind) continue;
    // Render anything whose light can reach the image (PSF tails near the edges).
    const double margin = 8.0;
    auto near_image = [&](const PixelCoord& p) {
      return p.col_px > -margin && p.col_px < camera.width_px + margin && p.row_px > -margin &&
             p.row_px < camera.height_px + margin;
    };
    for (const Projection& p : path) near = near || near_image(p.pixel);
    if (!near && !near_image(mid.pixel)) continue;
    double electrons = StarElectrons(scenario_.imaging, star.v_mag, Airmass(place.true_elevation_rad),
                                     scenario_.exposure_s);
    if (scenario_.scintillation_sigma > 0.0) {
      electrons *= std::max(0.0, 1.0 + scenario_.scintillation_sigma * std::normal_distribution<double>(0.0, 1.0)(rng));
    }
    // The tracks carry the electrons before the cloud: the renderer (and the Cramer-Rao
    // bound) scale them by render.transparency, once.
    const std::size_t first_track = render.stars.size();
    const PixelCoord& first = path[0].pixel;
    const PixelCoord& last = path[kBlurSegments].pixel;
    if (std::hypot(last.col_px - first.col_px, last.row_px - first.row_px) < 0.5) {
      render.stars.push_back({first, last, electrons});  // short trail: one segment is exact enough
    } else {
      for (int j = 0; j < kBlurSegments; ++j) {
        render.stars.push_back({path[j].pixel, path[j + 1].pixel, electrons / kBlurSegments});
      }
    }
    if (mid.status == ProjectionStatus::kOk) {
      frame.stars.push_back({star.hip, star.v_mag, mid.pixel, electrons, place.true_elevation_rad,
                             place.refraction_rad, first_track, render.stars.size() - first_track});
    }
  }

  // False objects: satellite streaks cross much of the field; cosmic rays are compact.
  const int streaks = Poisson(scenario_.false_objects.satellite_streaks_per_frame, rng);
  for (int i = 0; i < streaks; ++i) {
    FalseObject streak;
    streak.kind = FalseObject::Kind::kSatelliteStreak;
    streak.start = {uniform(rng) * camera.width_px, uniform(rng) * camera.height_px};
    const double angle = uniform(rng) * 2.0 * kPi;
    const double length = 60.0 + uniform(rng) * 300.0;
    streak.end = {streak.start.col_px + length * std::cos(angle), streak.start.row_px + length * std::sin(angle)};
    streak.electrons = StarElectrons(scenario_.imaging, 3.0 + 3.0 * uniform(rng), 1.0, scenario_.exposure_s);
    render.false_objects.push_back(streak);
  }
  const int hits = Poisson(scenario_.false_objects.cosmic_rays_per_frame, rng);
  for (int i = 0; i < hits; ++i) {
    FalseObject hit;
    hit.kind = FalseObject::Kind::kCosmicRay;
    hit.start = hit.end = {uniform(rng) * (camera.width_px - 1), uniform(rng) * (camera.height_px - 1)};
    hit.electrons = 3000.0 + 30000.0 * uniform(rng);
    render.false_objects.push_back(hit);
  }
  return frame;
}

}  // namespace astrodeck

namespace astrodeck {

std::vector<GyroSample> SimulateGyro(const ScenarioConfig& scenario, double duration_s) {
  std::vector<GyroSample> samples;
  if (!scenario.gyro.enabled) return samples;
  const ShipMotion motion(scenario.attitude, scenario.track);
  // Stream 7 of its own seed sequence: independent of every sensor's draws.
  std::seed_seq seq{static_cast<std::uint32_t>(scenario.seed), static_cast<std::uint32_t>(scenario.seed >> 32), 0xFFFFu, 7u};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> noise(0.0, scenario.gyro.noise_arcsec_per_s * kArcsecToRad);
  const double step = 1.0 / scenario.gyro.rate_hz;
  const std::int64_t start_ns = UnixNsFromUtc(scenario.start_utc);
  constexpr double kH = 1e-4;  // s: central difference of the attitude
  for (long k = 0; k * step <= duration_s + 1e-9; ++k) {
    GyroSample sample;
    sample.t_s = k * step;
    sample.utc_unix_ns = start_ns + static_cast<std::int64_t>(std::llround(sample.t_s * 1e9));
    sample.utc = UtcFromUnixNs(sample.utc_unix_ns);
    const Vec3 truth =
        LogRotation(motion.DpFromDeckAt(sample.t_s - kH).transpose() * motion.DpFromDeckAt(sample.t_s + kH)) / (2 * kH);
    sample.omega_deck = truth + Vec3(noise(rng), noise(rng), noise(rng));
    sample.sigma_rad_per_s = scenario.gyro.noise_arcsec_per_s * kArcsecToRad;
    samples.push_back(sample);
  }
  return samples;
}

}  // namespace astrodeck
