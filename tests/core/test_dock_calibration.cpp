// The dock-calibration session (core/dock_calibration.hpp), without DDS or files: the states
// the sensor service drives with its commands, and the outcome astrodeck calibrate prints.
// Frames are synthetic pipeline results of a known installation and dock reference.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "astrodeck/core/dock_calibration.hpp"

namespace astrodeck {
namespace {

using ::testing::HasSubstr;

const ShipAttitudeAngles kReference{46.474586111 * kDegToRad, 0.0, 0.0};
const Mat3 kDeckFromSensor = DeckFromSensor({185.1093 * kDegToRad, 39.3734 * kDegToRad, -0.2262 * kDegToRad});

// A solved frame: 15 stars in a 4 deg cone, 1.5" per-axis noise, attitude by QUEST.
FrameSolution SolvedFrame(std::mt19937_64& rng) {
  const double sigma_rad = 1.5 * kArcsecToRad;
  std::normal_distribution<double> noise(0.0, sigma_rad);
  std::uniform_real_distribution<double> offset(-0.06, 0.06);
  const Mat3 R_dp_from_sensor = DpFromDeck(kReference) * kDeckFromSensor;
  FrameSolution solution;
  AttitudeInput input;
  for (int i = 0; i < 15; ++i) {
    const Vec3 w_true = Vec3(1.0, offset(rng), offset(rng)).normalized();
    const Vec3 e1 = w_true.cross(Vec3::UnitZ()).normalized();
    const Vec3 e2 = w_true.cross(e1);
    ObservedStar star;
    star.hip = static_cast<std::uint32_t>(i + 1);
    star.w_sensor = (w_true + noise(rng) * e1 + noise(rng) * e2).normalized();
    star.v_dp = R_dp_from_sensor * w_true;
    star.sigma_rad = sigma_rad;
    solution.stars.push_back(star);
    input.stars.push_back({star.hip, star.w_sensor, star.v_dp, star.sigma_rad});
  }
  solution.attitude = EstimateAttitude(input);
  solution.status = solution.attitude.ok() ? FrameStatus::kOk : FrameStatus::kHighResidual;
  solution.reason = "ok";
  return solution;
}

FrameSolution FailedFrame() {
  FrameSolution solution;
  solution.status = FrameStatus::kBadImage;
  solution.reason = "image size differs";
  return solution;
}

DockCalibrationSettings Settings(int target_solved_frames) {
  DockCalibrationSettings settings;
  settings.sensor = SensorId::kA2;
  settings.refraction_model = RefractionModel::kPaper;
  settings.target_solved_frames = target_solved_frames;
  return settings;
}

UtcTime Utc(int k) { return UtcFromUnixNs(1363352400000000000LL + 100000000LL * k); }

TEST(DockCalibration, CollectsUntilTheTargetOfSolvedFramesThenSolves) {
  std::mt19937_64 rng(3);
  DockCalibration dock(Settings(10));
  EXPECT_FALSE(dock.collecting());
  // Frames before Start() are not collected.
  EXPECT_FALSE(dock.Add(SolvedFrame(rng), "early", Utc(0)));
  EXPECT_EQ(dock.frames(), 0);
  dock.Start();
  EXPECT_TRUE(dock.collecting());
  int k = 1;
  EXPECT_FALSE(dock.Add(FailedFrame(), "bad", Utc(k++)));  // counted, not solved
  for (int i = 0; i < 9; ++i) EXPECT_FALSE(dock.Add(SolvedFrame(rng), "frame", Utc(k++)));
  EXPECT_TRUE(dock.Add(SolvedFrame(rng), "frame", Utc(k++)));  // the 10th solved frame
  EXPECT_EQ(dock.frames(), 11);
  EXPECT_EQ(dock.solved_frames(), 10);

  const DockCalibrationOutcome outcome = dock.Finish(kReference);
  ASSERT_TRUE(outcome.ok()) << outcome.reason;
  EXPECT_FALSE(dock.collecting());
  EXPECT_EQ(dock.frames(), 0);
  ASSERT_TRUE(outcome.calibration.has_value());
  const InstallationCalibration& calibration = *outcome.calibration;
  EXPECT_EQ(calibration.sensor, SensorId::kA2);
  EXPECT_EQ(calibration.refraction_model, RefractionModel::kPaper);
  EXPECT_EQ(calibration.frames_used, 10);
  EXPECT_EQ(calibration.frames_rejected, 1);
  EXPECT_EQ(calibration.Check(), "");
  // Within 4 sigma of its own covariance (roll, about the boresight, dominates).
  EXPECT_LT(RotationAngleBetween(calibration.R_deck_from_sensor, kDeckFromSensor),
            4.0 * std::sqrt(calibration.covariance_sensor.trace()));
  EXPECT_NEAR(calibration.reference_attitude.heading_rad, kReference.heading_rad, 1e-15);
  // The failed frame is in the report with the pipeline's reason.
  ASSERT_EQ(outcome.result.frames.size(), 11u);
  EXPECT_FALSE(outcome.result.frames[0].accepted);
  EXPECT_THAT(outcome.result.frames[0].reason, HasSubstr("bad_image: image size differs"));
  EXPECT_THAT(outcome.reason, HasSubstr("10 frames"));
}

TEST(DockCalibration, WithoutATargetOnlyFinishEndsTheSession) {
  std::mt19937_64 rng(4);
  DockCalibration dock(Settings(0));
  dock.Start();
  for (int k = 0; k < 50; ++k) EXPECT_FALSE(dock.Add(SolvedFrame(rng), "frame", Utc(k)));
  EXPECT_TRUE(dock.collecting());
  EXPECT_TRUE(dock.Finish(kReference).ok());
}

// Anyone on the domain can write ReferenceAttitude: a session keeps the reference it started
// with, and another one (a spoofed heading 3.5 deg off, or a new reference_id) aborts it.
TEST(DockCalibration, AReferenceThatChangesDuringTheSessionAbortsIt) {
  std::mt19937_64 rng(5);
  DockCalibration dock(Settings(0));
  const SessionReference first{1, DockReference(kReference)};
  dock.Start(first);
  for (int k = 0; k < 10; ++k) dock.Add(SolvedFrame(rng), "frame", Utc(k));
  std::string why;
  EXPECT_TRUE(dock.OfferReference(first, &why));  // republished: the same
  SessionReference rounded = first;
  rounded.value.attitude.heading_rad += 0.005 * kArcsecToRad;
  EXPECT_TRUE(dock.OfferReference(rounded, &why));
  ASSERT_TRUE(dock.session_reference().has_value());
  EXPECT_EQ(dock.session_reference()->value.attitude.heading_rad, kReference.heading_rad);  // still the first
  SessionReference spoofed{7, DockReference(kReference)};
  spoofed.value.attitude.heading_rad += 3.5 * kDegToRad;
  EXPECT_FALSE(dock.OfferReference(spoofed, &why));
  EXPECT_FALSE(dock.collecting());
  EXPECT_NE(why.find("reference attitude changed during it (reference_id 1 -> 7; heading 46.47458611 -> 49.97458611 deg"),
            std::string::npos)
      << why;
  EXPECT_EQ(dock.Finish(kReference).status, DockCalibrationStatus::kNotCollecting);  // nothing is computed

  // Without a reference at Start() the first one offered is pinned; the same values under a
  // new id are another reference too.
  dock.Start();
  EXPECT_TRUE(dock.OfferReference(first, &why));
  EXPECT_FALSE(dock.OfferReference({2, DockReference(kReference)}, &why));
  // Idle: any reference is fine (the next session pins its own).
  EXPECT_TRUE(dock.OfferReference(spoofed, &why));
}

TEST(DockCalibration, StartAgainDropsTheFramesSoFar) {
  std::mt19937_64 rng(5);
  DockCalibration dock(Settings(0));
  dock.Start();
  for (int k = 0; k < 4; ++k) dock.Add(SolvedFrame(rng), "first", Utc(k));
  dock.Start();
  EXPECT_EQ(dock.frames(), 0);
  for (int k = 0; k < 3; ++k) dock.Add(SolvedFrame(rng), "second", Utc(k));
  const DockCalibrationOutcome outcome = dock.Finish(kReference);
  ASSERT_TRUE(outcome.ok()) << outcome.reason;
  EXPECT_EQ(outcome.result.frames_used, 3);
}

TEST(DockCalibration, AbortFinishWhileIdleAndNoReferenceAreReportedNotCrashes) {
  std::mt19937_64 rng(6);
  DockCalibration dock(Settings(0));
  EXPECT_FALSE(dock.Abort());  // nothing to abort
  const DockCalibrationOutcome idle = dock.Finish(kReference);
  EXPECT_EQ(idle.status, DockCalibrationStatus::kNotCollecting);
  EXPECT_FALSE(idle.calibration.has_value());

  dock.Start();
  for (int k = 0; k < 5; ++k) dock.Add(SolvedFrame(rng), "frame", Utc(k));
  EXPECT_TRUE(dock.Abort());
  EXPECT_FALSE(dock.collecting());
  EXPECT_EQ(dock.frames(), 0);

  dock.Start();
  for (int k = 0; k < 5; ++k) dock.Add(SolvedFrame(rng), "frame", Utc(k));
  const DockCalibrationOutcome no_reference = dock.Finish(std::nullopt);
  EXPECT_EQ(no_reference.status, DockCalibrationStatus::kNoReference);
  EXPECT_THAT(no_reference.reason, HasSubstr("reference attitude"));
  EXPECT_FALSE(dock.collecting());  // the session ended: its frames are gone
}

TEST(DockCalibration, TooFewSolvedFramesFailWithTheSolversReason) {
  DockCalibration dock(Settings(0));
  dock.Start();
  dock.Add(FailedFrame(), "bad", Utc(0));
  dock.Add(FailedFrame(), "bad", Utc(1));
  const DockCalibrationOutcome outcome = dock.Finish(kReference);
  EXPECT_EQ(outcome.status, DockCalibrationStatus::kSolveFailed);
  EXPECT_EQ(outcome.result.status, CalibrationStatus::kTooFewFrames);
  EXPECT_THAT(outcome.reason, HasSubstr("0 frames accepted, 3 needed"));
  EXPECT_FALSE(outcome.calibration.has_value());
}

TEST(DockCalibration, StatusNamesAreSnakeCase) {
  EXPECT_STREQ(DockCalibrationStatusName(DockCalibrationStatus::kOk), "ok");
  EXPECT_STREQ(DockCalibrationStatusName(DockCalibrationStatus::kNotCollecting), "not_collecting");
  EXPECT_STREQ(DockCalibrationStatusName(DockCalibrationStatus::kNoReference), "no_reference");
  EXPECT_STREQ(DockCalibrationStatusName(DockCalibrationStatus::kSolveFailed), "solve_failed");
}

}  // namespace
}  // namespace astrodeck
