// Dock calibration (core/calibration.hpp) on synthetic star vectors: a known installation,
// a known dock reference, noisy observations; the joint estimate, its covariance, the
// per-frame statistics and the frame rejection rules.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "astrodeck/core/calibration.hpp"

namespace astrodeck {
namespace {

using ::testing::HasSubstr;

struct DockTruth {
  Mat3 R_deck_from_sensor = DeckFromSensor({185.1093 * kDegToRad, 39.3734 * kDegToRad, -0.2262 * kDegToRad});
  Mat3 R_dp_from_deck = DpFromDeck({46.474586111 * kDegToRad, 0.0, 0.0});
  double sigma_rad = 1.5 * kArcsecToRad;
};

// One frame: `stars` directions inside a 4 deg cone around the boresight, observed with
// per-axis noise sigma. The per-frame attitude is solved from them, as the pipeline does.
// `mount` is a frame-level rotation of the sensor (sensor axes) that every star shares.
CalibrationFrame MakeFrame(const DockTruth& s, int stars, std::mt19937_64& rng, int index,
                           const Vec3& mount = Vec3::Zero()) {
  std::normal_distribution<double> noise(0.0, s.sigma_rad);
  std::uniform_real_distribution<double> offset(-0.06, 0.06);
  const double angle = mount.norm();
  const Mat3 R_mount = angle > 0.0 ? Mat3(Eigen::AngleAxisd(angle, mount / angle)) : Mat3::Identity();
  const Mat3 R_dp_from_sensor = s.R_dp_from_deck * s.R_deck_from_sensor * R_mount;
  CalibrationFrame frame;
  frame.label = "frame " + std::to_string(index);
  frame.utc = UtcFromUnixNs(1363352400000000000LL + 100000000LL * index);
  AttitudeInput input;
  for (int i = 0; i < stars; ++i) {
    const Vec3 w_true = Vec3(1.0, offset(rng), offset(rng)).normalized();
    const Vec3 v_dp = R_dp_from_sensor * w_true;
    // Perturb perpendicular to w.
    Vec3 e1 = w_true.cross(Vec3::UnitZ()).normalized();
    Vec3 e2 = w_true.cross(e1);
    const Vec3 w = (w_true + noise(rng) * e1 + noise(rng) * e2).normalized();
    input.stars.push_back({static_cast<std::uint32_t>(i + 1), w, v_dp, s.sigma_rad});
  }
  const AttitudeResult attitude = EstimateAttitude(input);
  frame.solved = attitude.ok();
  frame.R_dp_from_sensor = attitude.estimate->R_ref_from_sensor;
  frame.residual_rms_arcsec = attitude.diagnostics.residual_rms_arcsec;
  frame.covariance_sensor = attitude.estimate->covariance_sensor;
  frame.stars = input.stars;
  return frame;
}

TEST(Calibration, RecoversTheInstallationWithinItsSigma) {
  const DockTruth s;
  std::mt19937_64 rng(11);
  std::vector<CalibrationFrame> frames;
  for (int k = 0; k < 40; ++k) frames.push_back(MakeFrame(s, 15, rng, k));
  const CalibrationResult result = CalibrateInstallation(frames, s.R_dp_from_deck);
  ASSERT_TRUE(result.ok()) << result.reason;
  EXPECT_EQ(result.frames_used, 40);
  EXPECT_EQ(result.stars_used, 600);
  const double error_arcsec = RotationAngleBetween(result.R_deck_from_sensor, s.R_deck_from_sensor) / kArcsecToRad;
  EXPECT_LT(error_arcsec, 5.0 * std::sqrt(result.covariance_sensor.trace()) / kArcsecToRad);
  // Roll is the weak axis: its sigma is far larger than the cross-axis ones.
  EXPECT_GT(result.sigma_arcsec.roll, 5.0 * result.sigma_arcsec.elevation);
  // Scatter of single frames ~ sqrt(40) times the sigma of the joint estimate.
  EXPECT_NEAR(result.std_arcsec.roll / result.sigma_arcsec.roll, std::sqrt(40.0), 3.0);
  EXPECT_NEAR(result.std_arcsec.elevation / result.sigma_arcsec.elevation, std::sqrt(40.0), 3.0);
  for (const CalibrationFrameReport& report : result.frames) EXPECT_EQ(report.reason, "ok");
  // White star noise only: every frame counts (about 40 on each angle), no warning about the
  // session's worth.
  EXPECT_GT(result.effective_frames.roll, 25.0);
  EXPECT_GT(result.effective_frames.elevation, 25.0);
}

// A first-order Gauss-Markov rotation per sensor axis, sampled every dt.
std::vector<Vec3> GaussMarkov(const Vec3& sigma_rad, double tau_s, double dt_s, int n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const double a = std::exp(-dt_s / tau_s);
  std::vector<Vec3> path;
  Vec3 m = Vec3(normal(rng), normal(rng), normal(rng)).cwiseProduct(sigma_rad);
  for (int k = 0; k < n; ++k) {
    if (k > 0) m = a * m + std::sqrt(1.0 - a * a) * Vec3(normal(rng), normal(rng), normal(rng)).cwiseProduct(sigma_rad);
    path.push_back(m);
  }
  return path;
}

// The paper's dock noise: the sensor moves in its mount (60" roll, 6" cross, 2 s correlation
// time) for 60 s at 10 Hz. Monte Carlo over 150 sessions: the error normalised by the reported
// sigma has an RMS near 1 per angle and Gaussian-like tails, few frames are rejected, and the
// session is worth about 15 independent frames, not 600. (Shorter sessions are worth so few
// that the sigma, estimated from their own scatter, has heavy tails: bench_calibration_mc.)
TEST(Calibration, FrameErrorsCorrelatedInTimeGiveAnHonestSigma) {
  const DockTruth s;
  std::mt19937_64 rng(21);
  const Vec3 sigma_mount = Vec3(60.0, 6.0, 6.0) * kArcsecToRad;
  const InstallationAngles truth = InstallationFromMatrix(s.R_deck_from_sensor);
  const int runs = 150;
  double sum_norm2[3] = {0, 0, 0};
  int beyond_3_sigma = 0, rejected_frames = 0, total_frames = 0;
  double effective_roll = 0.0;
  for (int run = 0; run < runs; ++run) {
    const std::vector<Vec3> mount = GaussMarkov(sigma_mount, 2.0, 0.1, 600, rng);
    std::vector<CalibrationFrame> frames;
    for (int k = 0; k < 600; ++k) frames.push_back(MakeFrame(s, 15, rng, k, mount[static_cast<std::size_t>(k)]));
    const CalibrationResult result = CalibrateInstallation(frames, s.R_dp_from_deck);
    ASSERT_TRUE(result.ok()) << result.reason;
    const double d[3] = {WrapPi(result.angles.azimuth_rad - truth.azimuth_rad) / kArcsecToRad,
                         (result.angles.elevation_rad - truth.elevation_rad) / kArcsecToRad,
                         WrapPi(result.angles.roll_rad - truth.roll_rad) / kArcsecToRad};
    const double sigma[3] = {result.sigma_arcsec.azimuth, result.sigma_arcsec.elevation, result.sigma_arcsec.roll};
    for (int i = 0; i < 3; ++i) {
      sum_norm2[i] += d[i] * d[i] / (sigma[i] * sigma[i]);
      if (std::abs(d[i]) > 3.0 * sigma[i]) ++beyond_3_sigma;
    }
    rejected_frames += result.frames_rejected;
    total_frames += static_cast<int>(frames.size());
    effective_roll += result.effective_frames.roll;
  }
  for (int i = 0; i < 3; ++i) {
    const double ratio = std::sqrt(sum_norm2[i] / runs);
    std::printf("[measured] angle %d: RMS(error / sigma) %.2f\n", i, ratio);
    EXPECT_GT(ratio, 0.8) << "angle " << i;
    EXPECT_LT(ratio, 1.25) << "angle " << i;
  }
  std::printf("[measured] %d of %d beyond 3 sigma, %d of %d frames rejected, effective frames (roll) %.1f\n",
              beyond_3_sigma, 3 * runs, rejected_frames, total_frames, effective_roll / runs);
  EXPECT_LT(beyond_3_sigma, 3 * runs * 2 / 100);  // a Gaussian gives 0.3 %
  EXPECT_LT(rejected_frames, total_frames / 20);
  // 60 s with a 2 s correlation time: tau_int = 2 tau = 40 frames, about 15 independent.
  EXPECT_GT(effective_roll / runs, 8.0);
  EXPECT_LT(effective_roll / runs, 25.0);
}

TEST(Calibration, ASessionTooShortForTheTargetSaysHowLongIsNeeded) {
  const DockTruth s;
  std::mt19937_64 rng(22);
  const std::vector<Vec3> mount = GaussMarkov(Vec3(60.0, 6.0, 6.0) * kArcsecToRad, 2.0, 0.1, 100, rng);
  std::vector<CalibrationFrame> frames;
  for (int k = 0; k < 100; ++k) frames.push_back(MakeFrame(s, 15, rng, k, mount[static_cast<std::size_t>(k)]));
  const CalibrationResult result = CalibrateInstallation(frames, s.R_dp_from_deck);
  ASSERT_TRUE(result.ok()) << result.reason;
  ASSERT_FALSE(result.warnings.empty());
  EXPECT_THAT(result.warnings.front(), HasSubstr("sigma is"));
  EXPECT_THAT(result.warnings.front(), HasSubstr("of frames are needed"));
}

TEST(Calibration, SigmasMatchTheMonteCarloScatter) {
  const DockTruth s;
  std::mt19937_64 rng(12);
  double sum_norm2[3] = {0, 0, 0};
  const int runs = 150;
  for (int run = 0; run < runs; ++run) {
    std::vector<CalibrationFrame> frames;
    for (int k = 0; k < 5; ++k) frames.push_back(MakeFrame(s, 12, rng, k));
    const CalibrationResult result = CalibrateInstallation(frames, s.R_dp_from_deck);
    ASSERT_TRUE(result.ok()) << result.reason;
    const InstallationAngles truth = InstallationFromMatrix(s.R_deck_from_sensor);
    const double d[3] = {WrapPi(result.angles.azimuth_rad - truth.azimuth_rad) / kArcsecToRad,
                         (result.angles.elevation_rad - truth.elevation_rad) / kArcsecToRad,
                         WrapPi(result.angles.roll_rad - truth.roll_rad) / kArcsecToRad};
    const double sigma[3] = {result.sigma_arcsec.azimuth, result.sigma_arcsec.elevation, result.sigma_arcsec.roll};
    for (int i = 0; i < 3; ++i) sum_norm2[i] += d[i] * d[i] / (sigma[i] * sigma[i]);
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::sqrt(sum_norm2[i] / runs), 1.0, 0.2) << "angle " << i;
}

TEST(Calibration, FramesFailingTheRulesAreRejectedWithReasons) {
  const DockTruth s;
  std::mt19937_64 rng(13);
  std::vector<CalibrationFrame> frames;
  for (int k = 0; k < 10; ++k) frames.push_back(MakeFrame(s, 15, rng, k));
  frames[2].solved = false;
  frames[2].reason = "no_match: lost-in-space found nothing";
  frames[4].stars.resize(3);
  frames[6].residual_rms_arcsec = 25.0;
  // A frame whose attitude (and stars) are 5' off: a wrong identification or a bumped sensor.
  const Mat3 bump = Rz(300.0 * kArcsecToRad);
  frames[8].R_dp_from_sensor = frames[8].R_dp_from_sensor * bump;
  for (AttitudeStar& star : frames[8].stars) star.w_sensor = bump.transpose() * star.w_sensor;
  const CalibrationResult result = CalibrateInstallation(frames, s.R_dp_from_deck);
  ASSERT_TRUE(result.ok()) << result.reason;
  EXPECT_EQ(result.frames_used, 6);
  EXPECT_EQ(result.frames_rejected, 4);
  EXPECT_THAT(result.frames[2].reason, HasSubstr("no_match"));
  EXPECT_THAT(result.frames[4].reason, HasSubstr("3 stars"));
  EXPECT_THAT(result.frames[6].reason, HasSubstr("residual"));
  EXPECT_THAT(result.frames[8].reason, HasSubstr("from the median"));
  EXPECT_GT(result.frames[8].deviation_arcsec, 250.0);
  EXPECT_LT(RotationAngleBetween(result.R_deck_from_sensor, s.R_deck_from_sensor),
            5.0 * std::sqrt(result.covariance_sensor.trace()));
}

TEST(Calibration, TooFewFramesIsAStatusNotAnEstimate) {
  const DockTruth s;
  std::mt19937_64 rng(14);
  std::vector<CalibrationFrame> frames = {MakeFrame(s, 15, rng, 0), MakeFrame(s, 15, rng, 1)};
  const CalibrationResult result = CalibrateInstallation(frames, s.R_dp_from_deck);
  EXPECT_EQ(result.status, CalibrationStatus::kTooFewFrames);
  EXPECT_THAT(result.reason, HasSubstr("2 frames accepted, 3 needed"));
  CalibrationConfig bad;
  bad.min_frames = 0;
  EXPECT_EQ(CalibrateInstallation(frames, s.R_dp_from_deck, bad).status, CalibrationStatus::kInvalidConfig);
}

TEST(Calibration, RollNearHalfTurnDoesNotInflateTheScatter) {
  // Per-frame rolls either side of +-180 deg: statistics on wrapped differences, never on raw
  // Euler angles.
  DockTruth s;
  s.R_deck_from_sensor = DeckFromSensor({275.0 * kDegToRad, 35.0 * kDegToRad, 179.9999 * kDegToRad});
  std::mt19937_64 rng(15);
  std::vector<CalibrationFrame> frames;
  for (int k = 0; k < 20; ++k) frames.push_back(MakeFrame(s, 15, rng, k));
  const CalibrationResult result = CalibrateInstallation(frames, s.R_dp_from_deck);
  ASSERT_TRUE(result.ok());
  EXPECT_LT(result.std_arcsec.roll, 60.0);
  EXPECT_LT(RotationAngleBetween(result.R_deck_from_sensor, s.R_deck_from_sensor) / kArcsecToRad, 3.0);
}

TEST(InstallationCalibration, CheckCatchesInconsistentRecords) {
  InstallationCalibration c;
  c.angles = {1.0, 0.5, 0.1};
  c.R_deck_from_sensor = DeckFromSensor(c.angles);
  EXPECT_EQ(c.Check(), "");
  c.angles.roll_rad += 1e-6;
  EXPECT_THAT(c.Check(), HasSubstr("disagree"));
  c.R_deck_from_sensor *= 1.001;
  EXPECT_THAT(c.Check(), HasSubstr("not a rotation"));
}

TEST(CalibrationChange, IsTheRotationBetweenTheInstallationsAndEachAngle) {
  InstallationCalibration active;
  active.angles = {kPi - 1e-7, 0.6, -0.01};  // azimuth just below 180 deg: the change wraps
  active.R_deck_from_sensor = DeckFromSensor(active.angles);
  InstallationCalibration next = active;
  EXPECT_NEAR(CompareCalibrations(active, next).rotation_arcsec, 0.0, 1e-6);
  next.angles.azimuth_rad += 90.0 * kArcsecToRad;
  next.angles.roll_rad -= 30.0 * kArcsecToRad;
  next.R_deck_from_sensor = DeckFromSensor(next.angles);
  const CalibrationChange change = CompareCalibrations(active, next);
  EXPECT_NEAR(change.angles_arcsec.azimuth, 90.0, 1e-6);
  EXPECT_NEAR(change.angles_arcsec.elevation, 0.0, 1e-6);
  EXPECT_NEAR(change.angles_arcsec.roll, -30.0, 1e-6);
  // The azimuth turn is about the deck's vertical, the roll about the boresight (40 deg from
  // that vertical's normal plane): the rotation lies between |90 - 30| and 90 + 30 arcsec.
  EXPECT_GT(change.rotation_arcsec, 60.0);
  EXPECT_LT(change.rotation_arcsec, 120.0);
  EXPECT_NEAR(CompareCalibrations(next, active).rotation_arcsec, change.rotation_arcsec, 1e-6);
}

}  // namespace
}  // namespace astrodeck
