// The simulator's forward model against physics it must obey: truth pixels consistent with
// the truth attitudes, frame-to-frame motion matching the motion model, stars where the
// sky says they are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "astrodeck/core/simulator.hpp"

namespace astrodeck {
namespace {

// A synthetic patch of sky around where the at-sea A1 boresight points, so the test needs
// no catalog file: a grid of stars every 0.7 deg.
StarCatalog SyntheticCatalog(const ScenarioConfig& scenario, const SimulatedSensorConfig& sensor) {
  const ShipMotion motion(scenario.attitude, scenario.track);
  const Mat3 R_deck_from_sensor = DeckFromSensor({sensor.true_installation.azimuth_deg * kDegToRad,
                                                  sensor.true_installation.elevation_deg * kDegToRad,
                                                  sensor.true_installation.roll_deg * kDegToRad});
  const SkyFrame sky = PrepareSkyFrame({scenario.start_utc, scenario.track.start, scenario.earth_orientation});
  const Vec3 boresight_dp = motion.DpFromDeckAt(0.0) * R_deck_from_sensor.col(0);
  // Find RA/Dec of the boresight by search over a coarse then fine grid of catalog stars.
  std::vector<CatalogStar> stars;
  std::uint32_t hip = 1;
  for (double ra = 0; ra < 360; ra += 0.7) {
    for (double dec = -80; dec <= 80; dec += 0.7) {
      CatalogStar star;
      star.hip = hip++;
      star.ra_rad = ra * kDegToRad;
      star.dec_rad = dec * kDegToRad;
      star.v_mag = 5.0;
      if (sky.Topocentric(star).v_dp.dot(boresight_dp) > std::cos(12 * kDegToRad)) stars.push_back(star);
    }
  }
  return StarCatalog(stars);
}

ScenarioConfig AtSea() {
  ScenarioConfig s;
  s.name = "test-sea";
  s.dock = false;
  s.start_utc = {2024, 11, 20, 14, 0, 0.0};
  s.frame_rate_hz = 10;
  s.track = {{28.0, 125.0, 12.0}, 120.0, 8.0};
  s.attitude.heading_deg = 120;
  s.attitude.roll_terms = {{5.0, 11.0, 90.0}};
  s.attitude.pitch_terms = {{1.5, 7.3, 0.0}};
  s.exposure_s = 0.05;
  s.seeing_sigma_arcsec = 1.0;
  SimulatedSensorConfig a1;
  a1.sensor.id = SensorId::kA1;
  a1.true_installation = {185.1093, 39.3734, -0.2262};
  a1.frames = 40;
  s.sensors = {a1};
  return s;
}

TEST(Simulator, TruthPixelsFollowTheFrameToFrameRotationOfTheMotionModel) {
  const ScenarioConfig scenario = AtSea();
  for (const ConfigIssue& issue : scenario.Validate()) ADD_FAILURE() << issue.key << " = " << issue.value << " not in " << issue.allowed;
  const StarCatalog catalog = SyntheticCatalog(scenario, scenario.sensors[0]);
  const SensorSimulator simulator(scenario, 0, catalog);
  const PinholeCamera camera(scenario.sensors[0].sensor.camera);
  const ShipMotion motion(scenario.attitude, scenario.track);
  std::vector<double> residuals_px, displacements_px;
  for (int k = 0; k + 1 < scenario.sensors[0].frames; ++k) {
    const SimulatedFrame a = simulator.Frame(k);
    const SimulatedFrame b = simulator.Frame(k + 1);
    // The truth attitude is the motion model at the frame time.
    ASSERT_LT(RotationAngleBetween(a.R_dp_from_deck, motion.DpFromDeckAt(a.t_s)), 1e-12);
    // Predicted motion: sensor rotation between the frames, plus the sky's diurnal turn.
    const double dt = b.t_s - a.t_s;
    const Vec3 pole_dp(std::cos(a.position.latitude_deg * kDegToRad), std::sin(a.position.latitude_deg * kDegToRad), 0);
    const Mat3 diurnal = Eigen::AngleAxisd(-kEarthRotationRadPerS * dt, pole_dp).toRotationMatrix();
    const Mat3 R_b_from_a = b.R_dp_from_sensor.transpose() * diurnal * a.R_dp_from_sensor;
    for (const TruthStar& star_a : a.stars) {
      const auto match = std::find_if(b.stars.begin(), b.stars.end(),
                                      [&](const TruthStar& s) { return s.hip == star_a.hip; });
      if (match == b.stars.end()) continue;
      const Projection predicted = camera.SensorToPixel(R_b_from_a * camera.PixelToSensor(star_a.pixel));
      residuals_px.push_back(std::hypot(predicted.pixel.col_px - match->pixel.col_px,
                                        predicted.pixel.row_px - match->pixel.row_px));
      displacements_px.push_back(std::hypot(match->pixel.col_px - star_a.pixel.col_px,
                                            match->pixel.row_px - star_a.pixel.row_px));
    }
  }
  ASSERT_GT(residuals_px.size(), 200u);
  double sum2 = 0;
  for (double r : residuals_px) sum2 += r * r;
  const double rms = std::sqrt(sum2 / residuals_px.size());
  std::sort(displacements_px.begin(), displacements_px.end());
  // Stars really move (the ship rolls), and only seeing (1" per axis per frame, 0.05 px
  // per axis for the difference of two frames) separates prediction and truth.
  EXPECT_GT(displacements_px[displacements_px.size() / 2], 5.0);
  EXPECT_LT(rms, 0.12);
  EXPECT_GT(rms, 0.02);  // the seeing is there
  EXPECT_LT(*std::max_element(residuals_px.begin(), residuals_px.end()), 0.5);
}

// Frame 7 of the first sensor at sea (the ship rolling: trailed stars), with what made it.
struct AtSeaFrame {
  ScenarioConfig scenario = AtSea();
  StarCatalog catalog = SyntheticCatalog(scenario, scenario.sensors[0]);
  SensorSimulator simulator{scenario, 0, catalog};
  SimulatedFrame frame = simulator.Frame(7);
};

TEST(Simulator, MotionBlurTrackIsCentredOnTheMidExposurePosition) {
  const AtSeaFrame at_sea;
  const SimulatedFrame& frame = at_sea.frame;
  ASSERT_FALSE(frame.stars.empty());
  // A blurred star is a chain of equal-time segments (end of one = start of the next). The
  // chain's centroid (the time-averaged position) must sit at the truth pixel, which is the
  // position at mid-exposure: they differ only by the acceleration term a T^2 / 24.
  const auto& tracks = frame.render.stars;
  double longest = 0.0;
  int chains = 0;
  for (std::size_t i = 0; i < tracks.size();) {
    std::size_t j = i + 1;
    while (j < tracks.size() && tracks[j].start.col_px == tracks[j - 1].end.col_px &&
           tracks[j].start.row_px == tracks[j - 1].end.row_px) {
      ++j;
    }
    double col = 0.0, row = 0.0;
    for (std::size_t k = i; k < j; ++k) {
      col += 0.5 * (tracks[k].start.col_px + tracks[k].end.col_px) / static_cast<double>(j - i);
      row += 0.5 * (tracks[k].start.row_px + tracks[k].end.row_px) / static_cast<double>(j - i);
    }
    longest = std::max(longest, std::hypot(tracks[j - 1].end.col_px - tracks[i].start.col_px,
                                           tracks[j - 1].end.row_px - tracks[i].start.row_px));
    double nearest = 1e9;
    for (const TruthStar& star : frame.stars) nearest = std::min(nearest, std::hypot(star.pixel.col_px - col, star.pixel.row_px - row));
    if (col > 0 && row > 0 && col < 1023 && row < 1023) {
      EXPECT_LT(nearest, 0.03) << "chain at " << col << ", " << row;
      ++chains;
    }
    i = j;
  }
  EXPECT_GT(chains, 5);
  EXPECT_GT(longest, 3.0);  // the ship's rotation smears stars in 50 ms
}

TEST(Simulator, EachTruthStarNamesItsOwnRenderedTracks) {
  // A clouded frame: its tracks carry the star's light before the cloud, which the renderer
  // scales by the frame's transparency once (the tracks once held the scaled light, and the
  // image the light scaled twice).
  ScenarioConfig scenario = AtSea();
  scenario.clouds.dropout_probability = 1.0;
  scenario.clouds.max_clouded_transparency = 1.0;
  const StarCatalog catalog = SyntheticCatalog(scenario, scenario.sensors[0]);
  const SimulatedFrame frame = SensorSimulator(scenario, 0, catalog).Frame(7);
  ASSERT_TRUE(frame.clouded);
  ASSERT_GT(frame.render.transparency, 0.0);
  ASSERT_LT(frame.render.transparency, 0.99);
  ASSERT_FALSE(frame.stars.empty());
  for (const TruthStar& star : frame.stars) {
    ASSERT_GE(star.track_count, 1u);
    ASSERT_LE(star.first_track + star.track_count, frame.render.stars.size());
    // Its tracks carry its light and are centred on its mid-exposure image.
    double electrons = 0.0, col = 0.0, row = 0.0;
    for (std::size_t t = star.first_track; t < star.first_track + star.track_count; ++t) {
      const StarTrack& track = frame.render.stars[t];
      electrons += track.electrons;
      col += 0.5 * (track.start.col_px + track.end.col_px) / static_cast<double>(star.track_count);
      row += 0.5 * (track.start.row_px + track.end.row_px) / static_cast<double>(star.track_count);
    }
    EXPECT_NEAR(electrons, star.electrons, 1e-9 * star.electrons);
    EXPECT_LT(std::hypot(col - star.pixel.col_px, row - star.pixel.row_px), 0.03);
  }
}

TEST(Simulator, SameSeedSameFrameDifferentSeedDifferentSeeing) {
  ScenarioConfig scenario = AtSea();
  const StarCatalog catalog = SyntheticCatalog(scenario, scenario.sensors[0]);
  const SimulatedFrame a = SensorSimulator(scenario, 0, catalog).Frame(3);
  const SimulatedFrame b = SensorSimulator(scenario, 0, catalog).Frame(3);
  scenario.seed = 99;
  const SimulatedFrame c = SensorSimulator(scenario, 0, catalog).Frame(3);
  ASSERT_FALSE(a.stars.empty());
  EXPECT_EQ(a.stars[0].pixel.col_px, b.stars[0].pixel.col_px);
  EXPECT_NE(a.stars[0].pixel.col_px, c.stars[0].pixel.col_px);
  EXPECT_NEAR(a.stars[0].pixel.col_px, c.stars[0].pixel.col_px, 0.5);
}

TEST(ShipMotion, TrackMovesAtTheGivenSpeedAndCourse) {
  const ShipMotion motion({}, {{28.0, 125.0, 0.0}, 90.0, 10.0});
  const SiteConfig later = motion.PositionAt(100.0);  // 1 km due east
  EXPECT_NEAR(later.latitude_deg, 28.0, 1e-9);
  const double east_m = (later.longitude_deg - 125.0) * kDegToRad * 6378137.0 * std::cos(28.0 * kDegToRad) /
                        std::sqrt(1 - 6.69437999014e-3 * std::pow(std::sin(28.0 * kDegToRad), 2));
  EXPECT_NEAR(east_m, 1000.0, 0.01);
}

// Mount motion (scenario.hpp MountMotionConfig): the frames' actual attitude is the true
// installation moved by a Gauss-Markov rotation with the configured sigmas and correlation,
// the truth pixels follow the actual attitude, and without it nothing changes.
TEST(Simulator, MountMotionIsAGaussMarkovRotationOfTheActualAttitude) {
  ScenarioConfig scenario = AtSea();
  scenario.dock = true;
  scenario.track.speed_mps = 0.0;
  scenario.attitude.roll_terms.clear();
  scenario.attitude.pitch_terms.clear();
  scenario.sensors[0].frames = 4000;  // 400 s: 100 correlation times
  MountMotionConfig& mount = scenario.sensors[0].mount_motion;
  mount.sigma_roll_arcsec = 60.0;
  mount.sigma_y_arcsec = 7.0;
  mount.sigma_z_arcsec = 5.0;
  mount.correlation_time_s = 4.0;
  for (const ConfigIssue& issue : scenario.Validate()) ADD_FAILURE() << issue.key << " = " << issue.value;
  const StarCatalog catalog = SyntheticCatalog(scenario, scenario.sensors[0]);
  const SensorSimulator moving(scenario, 0, catalog);
  ScenarioConfig still_scenario = scenario;
  still_scenario.sensors[0].mount_motion = MountMotionConfig{};
  const SensorSimulator still(still_scenario, 0, catalog);

  Vec3 sum2 = Vec3::Zero(), lag = Vec3::Zero();
  Vec3 previous = moving.MountOffset(0);
  const int n = scenario.sensors[0].frames;
  for (int k = 0; k < n; ++k) {
    const Vec3 m = moving.MountOffset(k);
    sum2 += m.cwiseProduct(m);
    if (k > 0) lag += m.cwiseProduct(previous);
    previous = m;
  }
  const Vec3 sigma_arcsec = (sum2 / n).cwiseSqrt() / kArcsecToRad;
  EXPECT_NEAR(sigma_arcsec.x(), 60.0, 60.0 * 0.2);
  EXPECT_NEAR(sigma_arcsec.y(), 7.0, 7.0 * 0.2);
  EXPECT_NEAR(sigma_arcsec.z(), 5.0, 5.0 * 0.2);
  const Vec3 rho = lag.cwiseQuotient(sum2);
  const double expected_rho = std::exp(-0.1 / 4.0);  // 10 Hz frames
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(rho[a], expected_rho, 0.01) << "axis " << a;

  // Frame 7: actual attitude = nominal * exp(m); the stars are drawn with it (seeing and
  // every other draw are unchanged, so each truth pixel moves exactly as that rotation says).
  const SimulatedFrame a = moving.Frame(7);
  const SimulatedFrame b = still.Frame(7);
  const Vec3 m = moving.MountOffset(7);
  EXPECT_EQ(a.mount_offset_rad, m);
  EXPECT_EQ(b.mount_offset_rad, Vec3::Zero());
  const Mat3 R_mount = Eigen::AngleAxisd(m.norm(), m.normalized()).toRotationMatrix();
  EXPECT_LT(RotationAngleBetween(a.R_dp_from_sensor, b.R_dp_from_sensor * R_mount), 1e-12);
  const PinholeCamera camera(scenario.sensors[0].sensor.camera);
  int compared = 0;
  for (const TruthStar& star_b : b.stars) {
    const auto match = std::find_if(a.stars.begin(), a.stars.end(), [&](const TruthStar& s) { return s.hip == star_b.hip; });
    if (match == a.stars.end()) continue;
    const Projection predicted = camera.SensorToPixel(R_mount.transpose() * camera.PixelToSensor(star_b.pixel));
    EXPECT_NEAR(predicted.pixel.col_px, match->pixel.col_px, 1e-6);
    EXPECT_NEAR(predicted.pixel.row_px, match->pixel.row_px, 1e-6);
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

}  // namespace
}  // namespace astrodeck

namespace astrodeck {
namespace {

// The gyro measures the deck's body rate: integrated over a second it reproduces the ship's
// own rotation, its noise has the configured sigma, and without a gyro there are no samples.
// Timestamp jitter moves only the reported time (its own random stream: the image and the
// truth stay those of the run without it); focal drift scales the image about the principal
// point by f(t) / f.
TEST(Simulator, TimestampJitterAndFocalDriftChangeOnlyWhatTheyModel) {
  ScenarioConfig scenario = AtSea();
  scenario.dock = true;
  scenario.track.speed_mps = 0.0;
  scenario.attitude.roll_terms.clear();
  scenario.attitude.pitch_terms.clear();
  scenario.sensors[0].frames = 1801;
  ScenarioConfig noisy = scenario;
  noisy.sensors[0].timestamp_jitter_s = 0.005;
  noisy.sensors[0].focal_drift_ppm_per_hour = 10000.0;  // the largest allowed, so it shows
  for (const ConfigIssue& issue : noisy.Validate()) ADD_FAILURE() << issue.key << " = " << issue.value;
  const StarCatalog catalog = SyntheticCatalog(scenario, scenario.sensors[0]);
  const SensorSimulator plain(scenario, 0, catalog);
  const SensorSimulator jittered(noisy, 0, catalog);
  double sum = 0.0, sum_sq = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const SimulatedFrame a = plain.Frame(k), b = jittered.Frame(k);
    ASSERT_EQ(a.utc_unix_ns, b.utc_unix_ns);  // the true time is the same
    EXPECT_EQ(a.stamp_unix_ns, a.utc_unix_ns);
    const double error_s = static_cast<double>(b.stamp_unix_ns - b.utc_unix_ns) * 1e-9;
    sum += error_s;
    sum_sq += error_s * error_s;
  }
  EXPECT_NEAR(sum / 1000, 0.0, 0.0005);
  EXPECT_NEAR(std::sqrt(sum_sq / 1000), 0.005, 0.0004);
  // Frame 1800 is 180 s in: f grew by 500 ppm, so every star sits 500 ppm further from the
  // principal point, and the attitude truth is unchanged.
  const SimulatedFrame a = plain.Frame(1800), b = jittered.Frame(1800);
  const CameraConfig& camera = scenario.sensors[0].sensor.camera;
  EXPECT_NEAR(b.focal_length_mm / camera.focal_length_mm, 1.0 + 500e-6, 1e-9);
  EXPECT_LT(RotationAngleBetween(a.R_dp_from_sensor, b.R_dp_from_sensor), 1e-15);
  ASSERT_EQ(a.stars.size(), b.stars.size());
  ASSERT_FALSE(a.stars.empty());
  for (std::size_t i = 0; i < a.stars.size(); ++i) {
    const double ca = a.stars[i].pixel.col_px - camera.principal_point_col_px;
    const double ra = a.stars[i].pixel.row_px - camera.principal_point_row_px;
    const double cb = b.stars[i].pixel.col_px - camera.principal_point_col_px;
    const double rb = b.stars[i].pixel.row_px - camera.principal_point_row_px;
    const double radius = std::hypot(ca, ra);
    if (radius < 50.0) continue;
    EXPECT_NEAR(std::hypot(cb, rb) / radius, 1.0 + 500e-6, 2e-5) << "star " << a.stars[i].hip;
  }
}

TEST(Simulator, TheGyroMeasuresTheDeckRateWithItsNoise) {
  ScenarioConfig scenario = AtSea();
  EXPECT_TRUE(SimulateGyro(scenario, 1.0).empty());
  scenario.gyro.enabled = true;
  scenario.gyro.rate_hz = 100.0;
  scenario.gyro.noise_arcsec_per_s = 0.0;
  const std::vector<GyroSample> exact = SimulateGyro(scenario, 1.0);
  ASSERT_EQ(exact.size(), 101u);
  const ShipMotion motion(scenario.attitude, scenario.track);
  Mat3 integrated = Mat3::Identity();
  for (std::size_t k = 0; k + 1 < exact.size(); ++k) {
    integrated = integrated * ExpRotation(0.5 * (exact[k].omega_deck + exact[k + 1].omega_deck) * 0.01);
  }
  const Mat3 truth = motion.DpFromDeckAt(0.0).transpose() * motion.DpFromDeckAt(1.0);
  EXPECT_GT(RotationAngleBetween(truth, Mat3::Identity()) * kRadToArcsec, 1000.0);  // the ship turned
  EXPECT_LT(RotationAngleBetween(integrated, truth) * kRadToArcsec, 0.5);
  scenario.gyro.noise_arcsec_per_s = 2.0;
  const std::vector<GyroSample> noisy = SimulateGyro(scenario, 10.0);
  double sum2 = 0.0;
  scenario.gyro.noise_arcsec_per_s = 0.0;
  const std::vector<GyroSample> clean = SimulateGyro(scenario, 10.0);
  ASSERT_EQ(clean.size(), noisy.size());
  for (std::size_t k = 0; k < noisy.size(); ++k) sum2 += (noisy[k].omega_deck - clean[k].omega_deck).squaredNorm();
  const double rms_per_axis_arcsec = std::sqrt(sum2 / (3.0 * noisy.size())) * kRadToArcsec;
  EXPECT_NEAR(rms_per_axis_arcsec, 2.0, 0.1);
  EXPECT_NEAR(noisy[0].sigma_rad_per_s * kRadToArcsec, 2.0, 1e-9);
}

}  // namespace
}  // namespace astrodeck
