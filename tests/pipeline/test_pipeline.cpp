// The per-frame pipeline (core/pipeline.hpp) on simulated frames of the paper's dock scenario
// and the real catalog: lost-in-space, tracking from a prior, fallback, bad input; and the
// attitude tracker's prediction.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/sensor_run.hpp"
#include "astrodeck/core/simulator.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "astrodeck/io/config_loader.hpp"

namespace astrodeck {
namespace {

using ::testing::HasSubstr;

struct Shared {
  ScenarioConfig scenario;
  io::SensorSetup setup;
  StarCatalog catalog;
  IdentificationDatabase db;
  Shared() {
    auto scenario_loaded = io::LoadScenarioConfig("config/scenarios/paper-dock.yaml");
    auto setup_loaded = io::LoadSensorSetup("config/sensors/a1.yaml");
    auto catalog_loaded = io::LoadCatalog("data/hipparcos_nav_v75.csv");
    if (!scenario_loaded.ok() || !setup_loaded.ok() || !catalog_loaded.ok()) std::abort();
    scenario = scenario_loaded.value;
    setup = setup_loaded.value;
    catalog = std::move(catalog_loaded.value);
    const SensorConfig& s = setup.sensor;
    db = BuildIdentificationDatabase(
        catalog, NavigationStarParamsFor(s.magnitude_limit, s.camera.pixel_pitch_mm, s.camera.focal_length_mm),
        PinholeCamera(s.camera).FieldOfViewDiagonalRad());
  }
};

const Shared& Get() {
  static const Shared shared;
  return shared;
}

struct Frame {
  SimulatedFrame truth;
  cv::Mat image;
  FrameConditions conditions;
};

Frame MakeFrame(int index) {
  const Shared& s = Get();
  const SensorSimulator simulator(s.scenario, 0, s.catalog);
  Frame frame;
  frame.truth = simulator.Frame(index);
  std::mt19937_64 rng = simulator.ImageRng(index);
  frame.image = RenderFrame(frame.truth.render, s.scenario.imaging, rng).image;
  frame.conditions = {frame.truth.utc, frame.truth.position, s.scenario.weather, s.scenario.earth_orientation};
  return frame;
}

double ErrorArcsec(const FrameSolution& solution, const Mat3& R_true) {
  return RotationAngleBetween(*solution.R_dp_from_sensor(), R_true) / kArcsecToRad;
}

TEST(SensorPipeline, LostInSpaceWithoutAPrior) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  const Frame frame = MakeFrame(0);
  const FrameSolution solution = pipeline.Process(frame.image, frame.conditions, std::nullopt);
  ASSERT_TRUE(solution.ok()) << solution.reason;
  EXPECT_EQ(solution.mode, IdentificationMode::kLostInSpace);
  EXPECT_FALSE(solution.had_prior);
  EXPECT_TRUE(solution.lost_in_space.has_value());
  EXPECT_GE(solution.identified, 10);
  EXPECT_LT(ErrorArcsec(solution, frame.truth.R_dp_from_sensor), 15.0);  // roll dominates
  EXPECT_LT(AngleBetween(solution.R_dp_from_sensor()->col(0), frame.truth.R_dp_from_sensor.col(0)) / kArcsecToRad, 2.0);
  for (const ObservedStar& star : solution.stars) {
    EXPECT_GT(star.sigma_rad, 0.0);
    EXPECT_GT(star.refraction_rad, 0.0);  // every star is lifted by refraction
  }
}

TEST(SensorPipeline, TracksFromAPriorTenPixelsOff) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  const Frame frame = MakeFrame(3);
  // ~10 px (280") off across the boresight and 0.1 deg in roll.
  const Mat3 prior = frame.truth.R_dp_from_sensor * Rz(280.0 * kArcsecToRad) * Rx(0.1 * kDegToRad);
  const FrameSolution solution = pipeline.Process(frame.image, frame.conditions, prior);
  ASSERT_TRUE(solution.ok()) << solution.reason;
  EXPECT_EQ(solution.mode, IdentificationMode::kTracking);
  EXPECT_FALSE(solution.fell_back);
  EXPECT_FALSE(solution.lost_in_space.has_value());
  EXPECT_GE(solution.identified, 15);  // tracking goes a magnitude fainter
  EXPECT_LT(AngleBetween(solution.R_dp_from_sensor()->col(0), frame.truth.R_dp_from_sensor.col(0)) / kArcsecToRad, 2.0);
}

TEST(SensorPipeline, FallsBackToLostInSpaceWhenThePriorIsFarOff) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  const Frame frame = MakeFrame(4);
  const Mat3 prior = frame.truth.R_dp_from_sensor * Ry(3.0 * kDegToRad);
  const FrameSolution solution = pipeline.Process(frame.image, frame.conditions, prior);
  ASSERT_TRUE(solution.ok()) << solution.reason;
  EXPECT_TRUE(solution.had_prior);
  EXPECT_TRUE(solution.fell_back);
  EXPECT_EQ(solution.mode, IdentificationMode::kLostInSpace);
  EXPECT_LT(AngleBetween(solution.R_dp_from_sensor()->col(0), frame.truth.R_dp_from_sensor.col(0)) / kArcsecToRad, 2.0);
}

TEST(SensorPipeline, WrongImageSizeIsABadImageWithTheSizes) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  const Frame frame = MakeFrame(0);
  const FrameSolution solution = pipeline.Process(frame.image(cv::Rect(0, 0, 640, 480)).clone(), frame.conditions, std::nullopt);
  EXPECT_EQ(solution.status, FrameStatus::kBadImage);
  EXPECT_THAT(solution.reason, HasSubstr("640 x 480"));
  EXPECT_THAT(solution.reason, HasSubstr("1024 x 1024"));
  EXPECT_FALSE(solution.R_dp_from_sensor().has_value());
}

TEST(SensorPipeline, WrongPixelTypeIsABadImage) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  const Frame frame = MakeFrame(0);
  cv::Mat color;
  cv::Mat channels[] = {frame.image, frame.image, frame.image};
  cv::merge(channels, 3, color);
  const FrameSolution solution = pipeline.Process(color, frame.conditions, std::nullopt);
  EXPECT_EQ(solution.status, FrameStatus::kBadImage);
  EXPECT_THAT(solution.reason, HasSubstr("type"));
}

TEST(SensorPipeline, PixelsOfTheOtherBitDepthAreABadImage) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  const Frame frame = MakeFrame(0);
  cv::Mat eight_bit;
  frame.image.convertTo(eight_bit, CV_8U, 1.0 / 256.0);
  const FrameSolution solution = pipeline.Process(eight_bit, frame.conditions, std::nullopt);
  EXPECT_EQ(solution.status, FrameStatus::kBadImage);
  EXPECT_THAT(solution.reason, HasSubstr("8-bit"));
  EXPECT_THAT(solution.reason, HasSubstr("camera.bit_depth"));
}

TEST(SensorPipeline, InvalidWeatherIsBadConditionsNamingTheKey) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  Frame frame = MakeFrame(0);
  frame.conditions.weather.pressure_hpa = -3.0;
  const FrameSolution solution = pipeline.Process(frame.image, frame.conditions, std::nullopt);
  EXPECT_EQ(solution.status, FrameStatus::kBadConditions);
  EXPECT_THAT(solution.reason, HasSubstr("weather.pressure_hpa"));
}

TEST(SensorPipeline, AnEmptySkyHasTooFewStars) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  Frame frame = MakeFrame(0);
  frame.truth.render.stars.clear();
  frame.truth.render.transparency = 0.0;
  std::mt19937_64 rng(5);
  const cv::Mat image = RenderFrame(frame.truth.render, s.scenario.imaging, rng).image;
  const FrameSolution solution = pipeline.Process(image, frame.conditions, std::nullopt);
  EXPECT_EQ(solution.status, FrameStatus::kTooFewStars);
  EXPECT_EQ(solution.mode, IdentificationMode::kLostInSpace);
}

TEST(PipelineConfig, DefaultsValidateAndBadValuesAreNamed) {
  EXPECT_TRUE(PipelineConfig{}.Validate().empty());
  PipelineConfig config;
  config.tracking.min_tracked_stars = 1;
  config.noise.centroid_scale = -1.0;
  config.identification.pair_tolerance_rad = 0.0;
  const ConfigIssues issues = config.Validate();
  ASSERT_EQ(issues.size(), 3u);
  EXPECT_EQ(issues[0].key, "identification.pair_tolerance_arcsec");
  EXPECT_EQ(issues[1].key, "tracking.min_tracked_stars");
  EXPECT_EQ(issues[2].key, "noise.centroid_scale");
}

TEST(AttitudeTracker, ExtrapolatesAConstantRate) {
  TrackingConfig config;
  AttitudeTracker tracker(config);
  const UtcTime t0 = ParseIso8601Utc("2024-11-20T14:00:00.000Z").utc;
  const UtcTime t1 = ParseIso8601Utc("2024-11-20T14:00:00.100Z").utc;
  const UtcTime t2 = ParseIso8601Utc("2024-11-20T14:00:00.200Z").utc;
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  const double rate = 2.9 * kDegToRad;  // rad/s
  const Mat3 R0 = DpFromSensor({3.2, 0.6, 0.1});
  auto at = [&](double t) { return Mat3(Eigen::AngleAxisd(rate * t, axis).toRotationMatrix() * R0); };
  EXPECT_FALSE(tracker.Predict(t0).has_value());
  tracker.Update(t0, at(0.0));
  EXPECT_LT(RotationAngleBetween(*tracker.Predict(t1), at(0.0)), 1e-12);  // one sample: hold
  tracker.Update(t1, at(0.1));
  EXPECT_LT(RotationAngleBetween(*tracker.Predict(t2), at(0.2)) / kArcsecToRad, 1e-6);
}

TEST(AttitudeTracker, StaleSolutionsGiveTheFallbackPrior) {
  TrackingConfig config;
  config.max_prior_age_s = 1.0;
  AttitudeTracker tracker(config);
  const Mat3 fallback = DpFromSensor({1.0, 0.5, 0.0});
  tracker.SetFallbackPrior(fallback);
  const UtcTime t0 = ParseIso8601Utc("2024-11-20T14:00:00.000Z").utc;
  EXPECT_LT(RotationAngleBetween(*tracker.Predict(t0), fallback), 1e-15);
  const Mat3 solved = DpFromSensor({1.1, 0.5, 0.0});
  tracker.Update(t0, solved);
  EXPECT_LT(RotationAngleBetween(*tracker.Predict(ParseIso8601Utc("2024-11-20T14:00:00.500Z").utc), solved), 1e-15);
  EXPECT_LT(RotationAngleBetween(*tracker.Predict(ParseIso8601Utc("2024-11-20T14:00:01.500Z").utc), fallback), 1e-15);
  tracker.Reset();
  EXPECT_LT(RotationAngleBetween(*tracker.Predict(t0), fallback), 1e-15);
}

TEST(DpFromDeckViaSensor, InvertsTheInstallation) {
  const Mat3 R_dp_from_deck = DpFromDeck({0.81, 0.01, -0.02});
  const Mat3 R_deck_from_sensor = DeckFromSensor({3.23, 0.69, -0.004});
  EXPECT_LT(RotationAngleBetween(DpFromDeckViaSensor(R_dp_from_deck * R_deck_from_sensor, R_deck_from_sensor), R_dp_from_deck),
            1e-14);
}

TEST(DeckAttitudeFromSensor, RotatesBothCovariancesIntoDeckAxes) {
  const Mat3 R_dp_from_deck = DpFromDeck({0.81, 0.01, -0.02});
  InstallationCalibration calibration;
  calibration.R_deck_from_sensor = DeckFromSensor({kPi / 2, 0.0, 0.0});  // boresight to starboard
  calibration.covariance_sensor = Vec3(4e-10, 1e-12, 1e-12).asDiagonal();
  AttitudeEstimate sensor;
  sensor.R_ref_from_sensor = R_dp_from_deck * calibration.R_deck_from_sensor;
  sensor.covariance_sensor = Vec3(9e-10, 2e-12, 3e-12).asDiagonal();
  const DeckAttitudeEstimate deck = DeckAttitudeFromSensor(sensor, calibration);
  EXPECT_LT(RotationAngleBetween(deck.R_dp_from_deck, R_dp_from_deck), 1e-14);
  // The boresight (sensor X) is deck Z here, so the weak roll about it lands on deck Z.
  EXPECT_NEAR(deck.covariance_deck(2, 2), 13e-10, 1e-20);
  EXPECT_NEAR(deck.covariance_deck(0, 0) + deck.covariance_deck(1, 1), 7e-12, 1e-20);
  EXPECT_NEAR((deck.covariance_deck - deck.covariance_deck.transpose()).norm(), 0.0, 1e-25);
}

TEST(SensorRun, TheFirstFrameTracksFromTheShipAttitudeAndTheNextFromTheTracker) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  const Mat3 R_deck_from_sensor_design = DeckFromSensor(InstallationAnglesFromDeg(s.setup.sensor.design_installation));
  SensorRun run(pipeline, R_deck_from_sensor_design);
  const Frame first = MakeFrame(0);
  EXPECT_FALSE(run.Prior(first.conditions.utc).has_value());
  const Mat3 R_dp_from_deck = DpFromDeck(ShipAttitudeAnglesFromDeg(s.scenario.attitude));
  run.SetShipAttitude(R_dp_from_deck);
  ASSERT_TRUE(run.Prior(first.conditions.utc).has_value());
  EXPECT_LT(RotationAngleBetween(*run.Prior(first.conditions.utc), R_dp_from_deck * R_deck_from_sensor_design), 1e-15);

  // The design installation is arcminutes off the true one (this scenario's), beyond the
  // coarse gate: the prior is given, tracking does not hold, lost-in-space solves.
  const FrameSolution a = run.Process(first.image, first.conditions);
  ASSERT_TRUE(a.ok()) << a.reason;
  EXPECT_TRUE(a.had_prior);
  EXPECT_EQ(a.fell_back, a.mode == IdentificationMode::kLostInSpace);
  // The next prior is the solution (the design installation is arcminutes off).
  const Frame second = MakeFrame(1);
  EXPECT_LT(RotationAngleBetween(*run.Prior(second.conditions.utc), *a.R_dp_from_sensor()), 1e-9);
  const FrameSolution b = run.Process(second.image, second.conditions);
  ASSERT_TRUE(b.ok()) << b.reason;
  EXPECT_EQ(b.mode, IdentificationMode::kTracking);

  // A bad image changes nothing; Reset forgets the solutions, not the ship attitude.
  const FrameSolution bad = run.Process(cv::Mat(), second.conditions);
  EXPECT_EQ(bad.status, FrameStatus::kBadImage);
  EXPECT_LT(RotationAngleBetween(*run.Prior(second.conditions.utc), *b.R_dp_from_sensor()), 1e-9);
  run.Reset();
  EXPECT_LT(RotationAngleBetween(*run.Prior(second.conditions.utc), R_dp_from_deck * R_deck_from_sensor_design), 1e-15);
  const Mat3 R_deck_from_sensor_calibrated = R_deck_from_sensor_design * Rx(1e-3);
  run.SetInstallation(R_deck_from_sensor_calibrated);
  EXPECT_LT(RotationAngleBetween(*run.Prior(second.conditions.utc), R_dp_from_deck * R_deck_from_sensor_calibrated),
            1e-15);
  run.SetShipAttitude(std::nullopt);
  EXPECT_FALSE(run.Prior(second.conditions.utc).has_value());
}

TEST(SensorRun, AFallbackPriorCloseToTheTruthTracksTheFirstFrame) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  // With the true installation (test only) the fallback prior is within the gates.
  SensorRun run(pipeline, DeckFromSensor(InstallationAnglesFromDeg(s.scenario.sensors[0].true_installation)));
  run.SetShipAttitude(DpFromDeck(ShipAttitudeAnglesFromDeg(s.scenario.attitude)));
  const Frame first = MakeFrame(0);
  const FrameSolution a = run.Process(first.image, first.conditions);
  ASSERT_TRUE(a.ok()) << a.reason;
  EXPECT_TRUE(a.had_prior);
  EXPECT_FALSE(a.fell_back);
  EXPECT_EQ(a.mode, IdentificationMode::kTracking);
}

TEST(SensorRun, WithoutTrackingEveryFrameIsLostInSpace) {
  const Shared& s = Get();
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  SensorRun run(pipeline, DeckFromSensor(InstallationAnglesFromDeg(s.setup.sensor.design_installation)),
                /*tracking=*/false);
  run.SetShipAttitude(DpFromDeck(ShipAttitudeAnglesFromDeg(s.scenario.attitude)));
  const Frame frame = MakeFrame(0);
  EXPECT_FALSE(run.Prior(frame.conditions.utc).has_value());
  const FrameSolution solution = run.Process(frame.image, frame.conditions);
  ASSERT_TRUE(solution.ok()) << solution.reason;
  EXPECT_FALSE(solution.had_prior);
  EXPECT_EQ(solution.mode, IdentificationMode::kLostInSpace);
}

// The frame's own residuals set its sigmas (pipeline.hpp WEIGHTS): 3" seeing where the model
// assumes 1" gives a large variance factor and stars whose sigmas are scaled by its root;
// the bundled night's noise gives a factor near 1; switched off, the model's sigmas stay.
TEST(SensorPipeline, SigmasFollowTheFramesOwnResiduals) {
  const Shared& s = Get();
  ScenarioConfig noisy = s.scenario;
  noisy.seeing_sigma_arcsec = 3.0;
  auto solve = [&](const ScenarioConfig& scenario, const PipelineConfig& config) {
    SensorPipeline pipeline(s.setup.sensor, config, s.catalog, s.db);
    const SensorSimulator simulator(scenario, 0, s.catalog);
    const SimulatedFrame truth = simulator.Frame(3);
    std::mt19937_64 rng = simulator.ImageRng(3);
    const cv::Mat image = RenderFrame(truth.render, scenario.imaging, rng).image;
    return pipeline.Process(image, {truth.utc, truth.position, scenario.weather, scenario.earth_orientation}, std::nullopt);
  };
  const FrameSolution quiet = solve(s.scenario, s.setup.pipeline);
  ASSERT_TRUE(quiet.ok()) << quiet.reason;
  EXPECT_GT(quiet.variance_factor, 0.5);
  EXPECT_LT(quiet.variance_factor, 2.0);

  const FrameSolution scaled = solve(noisy, s.setup.pipeline);
  ASSERT_TRUE(scaled.ok()) << scaled.reason;
  EXPECT_GT(scaled.variance_factor, 3.0);
  PipelineConfig off = s.setup.pipeline;
  off.noise.residual_scaling = false;
  const FrameSolution model = solve(noisy, off);
  ASSERT_TRUE(model.ok()) << model.reason;
  EXPECT_EQ(model.variance_factor, 1.0);
  // Same stars, sigmas scaled by sqrt(F); the covariance grows with them.
  ASSERT_EQ(scaled.stars.size(), model.stars.size());
  for (std::size_t i = 0; i < scaled.stars.size(); ++i) {
    EXPECT_NEAR(scaled.stars[i].sigma_rad, model.stars[i].sigma_rad * std::sqrt(scaled.variance_factor),
                1e-9 * model.stars[i].sigma_rad);
  }
  EXPECT_GT(scaled.attitude.estimate->sigma_roll_arcsec, 1.5 * model.attitude.estimate->sigma_roll_arcsec);
}

// At sea every star of a frame is a trail running the same way, and the roll accelerates
// during the exposure. Per sensor axis, RMS(error) / RMS(reported sigma) against the actual
// attitude at mid-exposure must be honest (0.8-1.25 is the target; this short run of 80
// frames allows 0.75-1.33). One isotropic sigma per trail gave 1.55 on A1's cross Y, and
// the exposure-mean offset alpha T^2 / 24 added up to 0.6" common to all stars.
TEST(SensorRun, TrailsAtSeaGiveHonestSigmasOnEveryAxisAtMidExposure) {
  const Shared& s = Get();
  auto loaded = io::LoadScenarioConfig("config/scenarios/at-sea.yaml");
  ASSERT_TRUE(loaded.ok());
  const ScenarioConfig& sea = loaded.value;
  SensorPipeline pipeline(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  const SensorSimulator simulator(sea, 0, s.catalog);
  // The true installation gives the first prior (test only: the frames then track at once).
  SensorRun run(pipeline, simulator.R_deck_from_sensor());
  run.SetShipAttitude(DpFromDeck(ShipAttitudeAnglesFromDeg(sea.attitude)));
  Vec3 sum_sq_error = Vec3::Zero(), sum_variance = Vec3::Zero();
  int solved = 0, trails = 0, stars = 0;
  double largest_offset_arcsec = 0.0;
  for (int index = 0; index < 80; ++index) {
    const SimulatedFrame truth = simulator.Frame(index);
    std::mt19937_64 rng = simulator.ImageRng(index);
    const cv::Mat image = RenderFrame(truth.render, sea.imaging, rng).image;
    const FrameSolution solution =
        run.Process(image, {truth.utc, truth.position, sea.weather, sea.earth_orientation, sea.exposure_s});
    if (!solution.ok()) continue;
    ++solved;
    const Vec3 d = LogRotation(Mat3(truth.R_dp_from_sensor.transpose() * *solution.R_dp_from_sensor()));
    sum_sq_error += d.cwiseAbs2();
    sum_variance += solution.attitude.estimate->covariance_sensor.diagonal();
    largest_offset_arcsec = std::max(largest_offset_arcsec, solution.exposure_mean_offset_rad.norm() / kArcsecToRad);
    for (const ObservedStar& star : solution.stars) {
      ++stars;
      if (star.sigma_along_rad > 2.0 * star.sigma_rad) ++trails;
    }
  }
  const Vec3 ratio = sum_sq_error.cwiseQuotient(sum_variance).cwiseSqrt();
  std::cout << "[ info     ] " << solved << " frames; RMS error / RMS sigma (roll, Y, Z) " << ratio.transpose()
            << "; RMS error " << (sum_sq_error / solved).cwiseSqrt().transpose() / kArcsecToRad << "\"; "
            << trails << " of " << stars << " stars are trails; largest exposure-mean offset "
            << largest_offset_arcsec << "\"\n";
  EXPECT_GE(solved, 70);
  EXPECT_GT(trails, stars / 2);
  EXPECT_GT(largest_offset_arcsec, 0.1);
  EXPECT_LT(largest_offset_arcsec, 2.0);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_GT(ratio[axis], 0.75) << "axis " << axis;
    EXPECT_LT(ratio[axis], 1.33) << "axis " << axis;
  }
}

// ---- windowed tracking (pipeline.hpp WINDOWS) ---------------------------------------------------

TEST(SensorPipelineWindows, TrackingFramesAreSearchedInWindowsAsAccuratelyAsWhole) {
  // Ten frames in time order through two runs of the same pipeline, windows on and off: the
  // first frame is whole (no solved frame before it), the next ones windowed, each within a
  // small fraction of an arcsecond of the whole-frame solution (centroids within ~0.02 px).
  const Shared& s = Get();
  PipelineConfig whole_config = s.setup.pipeline;
  whole_config.tracking.windowed = false;
  SensorPipeline windowed(s.setup.sensor, s.setup.pipeline, s.catalog, s.db);
  SensorPipeline whole(s.setup.sensor, whole_config, s.catalog, s.db);
  const Mat3 R_deck_from_sensor = DeckFromSensor(InstallationAnglesFromDeg(s.setup.sensor.design_installation));
  SensorRun run_windowed(windowed, R_deck_from_sensor);
  SensorRun run_whole(whole, R_deck_from_sensor);
  int windowed_frames = 0;
  for (int k = 0; k < 10; ++k) {
    const Frame frame = MakeFrame(k);
    const FrameSolution a = run_windowed.Process(frame.image, frame.conditions);
    const FrameSolution b = run_whole.Process(frame.image, frame.conditions);
    ASSERT_TRUE(a.ok()) << "frame " << k << ": " << a.reason;
    ASSERT_TRUE(b.ok()) << "frame " << k << ": " << b.reason;
    EXPECT_FALSE(b.windowed);
    EXPECT_EQ(a.windowed, k > 0) << "frame " << k;  // frame 0 has no solved frame before it
    if (!a.windowed) continue;
    ++windowed_frames;
    EXPECT_EQ(a.mode, IdentificationMode::kTracking);
    EXPECT_FALSE(a.window_fallback);
    EXPECT_LT(a.extraction.windows_px, a.extraction.width_px * a.extraction.height_px / 5);
    EXPECT_GE(a.used, b.used - 2) << "frame " << k;
    const double boresight_arcsec = AngleBetween(a.R_dp_from_sensor()->col(0), b.R_dp_from_sensor()->col(0)) / kArcsecToRad;
    EXPECT_LT(boresight_arcsec, 0.1) << "frame " << k;
    EXPECT_LT(ErrorArcsec(a, frame.truth.R_dp_from_sensor), ErrorArcsec(b, frame.truth.R_dp_from_sensor) + 1.0);
  }
  EXPECT_EQ(windowed_frames, 9);
}

TEST(SensorPipelineWindows, EveryNthFrameIsWholeAndAPriorOffByMoreThanTheWindowsFallsBack) {
  const Shared& s = Get();
  PipelineConfig config = s.setup.pipeline;
  config.tracking.full_frame_every = 3;
  SensorPipeline pipeline(s.setup.sensor, config, s.catalog, s.db);
  // Frame 0 without a prior (lost-in-space, whole); then priors from the truth.
  const Frame first = MakeFrame(0);
  ASSERT_TRUE(pipeline.Process(first.image, first.conditions, std::nullopt).ok());
  std::vector<bool> windowed;
  for (int k = 1; k <= 6; ++k) {
    const Frame frame = MakeFrame(k);
    const FrameSolution solution = pipeline.Process(frame.image, frame.conditions, frame.truth.R_dp_from_sensor);
    ASSERT_TRUE(solution.ok()) << solution.reason;
    windowed.push_back(solution.windowed);
  }
  // Two windowed frames, then a whole one (full_frame_every 3), and again.
  EXPECT_EQ(windowed, (std::vector<bool>{true, true, false, true, true, false}));

  // A prior 10 px off (more than half the 8 px window margin): the windows do not decide;
  // the frame is extracted whole and tracks.
  const Frame frame = MakeFrame(7);
  const Mat3 prior = frame.truth.R_dp_from_sensor * Rz(280.0 * kArcsecToRad);
  const FrameSolution solution = pipeline.Process(frame.image, frame.conditions, prior);
  ASSERT_TRUE(solution.ok()) << solution.reason;
  EXPECT_TRUE(solution.window_fallback);
  EXPECT_FALSE(solution.windowed);
  EXPECT_EQ(solution.mode, IdentificationMode::kTracking);
  EXPECT_LT(AngleBetween(solution.R_dp_from_sensor()->col(0), frame.truth.R_dp_from_sensor.col(0)) / kArcsecToRad, 2.0);
}

}  // namespace
}  // namespace astrodeck
