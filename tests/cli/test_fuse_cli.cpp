// `astrodeck fuse` end to end on the solve_data fixture: both heads calibrated from the
// simulated dock folders (`astrodeck calibrate`), then the simulated at-sea folders (80
// frames per head, A2 exposing 50 ms after A1 on a rolling ship, the ship's INS rates in
// rates.csv) fused. Compared with the simulator's truth here only; the command never reads it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "astrodeck/io/atomic_file.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "cli_runner.hpp"
#include "solve_support.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace astrodeck;
using namespace astrodeck::testing;

// Calibrations of A1 and A2 from the fixture's dock folders, made once per test binary.
const std::string& CalibrationDir() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "astrodeck_fuse_" + std::to_string(::getpid());
    fs::remove_all(d);
    fs::create_directories(d);
    for (const char* head : {"A1", "A2"}) {
      const std::string sensor = std::string("config/sensors/") + (head[1] == '1' ? "a1" : "a2") + ".yaml";
      const RunResult run = RunAstrodeck("calibrate " + SolveDataDir() + "/dock/" + head + " --sensor " + sensor +
                                         " --summary-only --out " + d + "/cal-" + head + ".yaml" + CacheOption());
      if (run.exit_code != 0) throw std::runtime_error("calibrate " + std::string(head) + ": " + run.err);
    }
    return d;
  }();
  return dir;
}

std::string FuseArgs(const std::string& a2_calibration = "") {
  const std::string& cal = CalibrationDir();
  return "fuse --config config/fusion.yaml --input A1=" + SolveDataDir() + "/sea/A1 --input A2=" + SolveDataDir() +
         "/sea/A2 --calibration A1=" + cal + "/cal-A1.yaml --calibration A2=" +
         (a2_calibration.empty() ? cal + "/cal-A2.yaml" : a2_calibration) + " --rates " + SolveDataDir() +
         "/sea/rates.csv" + CacheOption();
}

TEST(FuseCli, TheAtSeaFoldersFuseToArcsecondsWithHonestSigmasAndTheMounts) {
  const auto truth = io::ReadTruthFile(SolveDataDir() + "/sea/truth.yaml");
  ASSERT_TRUE(truth.ok()) << truth.ErrorText();
  const io::TruthSensorRecord& a1 = TruthSensor(truth.value, SensorId::kA1);
  const std::string plot = CalibrationDir() + "/fused.svg";
  const std::string alignment = CalibrationDir() + "/alignment.csv";
  const RunResult run = RunAstrodeck(FuseArgs() + " --plot " + plot + " --alignment " + alignment);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // No flexure in at-sea.yaml: the monitor stays quiet.
  const std::vector<CsvRow> pairs = ParseCsv(Slurp(alignment));
  ASSERT_FALSE(pairs.empty());
  EXPECT_EQ(pairs.back().at("alarm"), "false");
  EXPECT_LT(Num(pairs.back(), "angle_arcsec"), 5.0);
  const std::string header = run.out.substr(0, run.out.find('\n'));
  EXPECT_EQ(header,
            "utc,status,sources,stars,heading_deg,pitch_deg,roll_deg,sigma_heading_arcsec,sigma_pitch_arcsec,"
            "sigma_roll_arcsec,mount1_heading_deg,mount1_pitch_deg,mount1_roll_deg,mount2_heading_deg,mount2_pitch_deg,"
            "mount2_roll_deg,reason");
  const std::vector<CsvRow> rows = ParseCsv(run.out);
  ASSERT_EQ(rows.size(), a1.frames.size());
  int fused = 0;
  double z2[3] = {0, 0, 0};
  double e2[3] = {0, 0, 0};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const CsvRow& row = rows[i];
    if (row.at("status") != "fused") continue;
    EXPECT_EQ(row.at("sources"), "A1+A2");
    ++fused;
    const io::ReferenceAttitudeDeg& t = a1.frames[i].ship_attitude;
    const double error[3] = {std::remainder(Num(row, "heading_deg") - t.heading_deg, 360.0) * 3600.0,
                             (Num(row, "pitch_deg") - t.pitch_deg) * 3600.0, (Num(row, "roll_deg") - t.roll_deg) * 3600.0};
    const double sigma[3] = {Num(row, "sigma_heading_arcsec"), Num(row, "sigma_pitch_arcsec"), Num(row, "sigma_roll_arcsec")};
    for (int k = 0; k < 3; ++k) {
      e2[k] += error[k] * error[k];
      z2[k] += std::pow(error[k] / sigma[k], 2);
    }
    // Mount 1 (stern radar, azimuth 180 deg on a level mount): its heading is the ship's + 180.
    EXPECT_NEAR(std::remainder(Num(row, "mount1_heading_deg") - Num(row, "heading_deg") - 180.0, 360.0), 0.0, 1.0);
  }
  // After the first frames (lost-in-space, then the motion history fills) nearly every epoch fuses.
  EXPECT_GE(fused, static_cast<int>(rows.size()) * 8 / 10);
  for (int k = 0; k < 3; ++k) {
    const double rms = std::sqrt(e2[k] / fused);
    const double z = std::sqrt(z2[k] / fused);
    EXPECT_LT(rms, 1.2) << "axis " << k;  // arcsec; the single heads are 5-23" about their boresights
    EXPECT_GT(z, 0.67) << "axis " << k;
    EXPECT_LT(z, 1.6) << "axis " << k;
  }
  EXPECT_THAT(run.err, HasSubstr("angular rate: "));
  EXPECT_THAT(run.err, HasSubstr("each head alone against the fused attitude"));
  EXPECT_THAT(run.err, HasSubstr("head alignment A1-A2"));
  EXPECT_THAT(Slurp(plot), HasSubstr("A2 alone"));
}

TEST(FuseCli, AHeadCalibratedOneArcminuteOffIsLeftOutAndAlarmed) {
  auto cal = io::ReadCalibrationFile(CalibrationDir() + "/cal-A2.yaml");
  ASSERT_TRUE(cal.ok()) << cal.ErrorText();
  // 1' about A2's image-right axis: its boresight's elevation.
  cal.value.R_deck_from_sensor = cal.value.R_deck_from_sensor * ExpRotation(Vec3(0, 0, 60.0 * kArcsecToRad));
  cal.value.angles = InstallationFromMatrix(cal.value.R_deck_from_sensor);
  const std::string shifted = CalibrationDir() + "/cal-A2-shifted.yaml";
  std::string error;
  ASSERT_TRUE(io::WriteCalibrationFile(shifted, cal.value, &error)) << error;
  const RunResult run = RunAstrodeck(FuseArgs(shifted));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<CsvRow> rows = ParseCsv(run.out);
  int inconsistent = 0;
  for (const CsvRow& row : rows) inconsistent += row.at("reason").find("inconsistent") != std::string::npos;
  EXPECT_GE(inconsistent, static_cast<int>(rows.size()) / 2);
  EXPECT_THAT(run.err, HasSubstr("alarm: A2 turned"));
}

std::string FlexureFuseArgs() {
  const std::string& cal = CalibrationDir();
  const std::string run = SolveDataDir() + "/sea-flexure";
  return "fuse --config config/fusion.yaml --input A1=" + run + "/A1 --input A2=" + run + "/A2 --calibration A1=" + cal +
         "/cal-A1.yaml --calibration A2=" + cal + "/cal-A2.yaml --rates " + run + "/rates.csv" + CacheOption();
}

TEST(FuseCli, DeckFlexureIsMeasuredByTheAlignmentMonitorAgainstTruthAndTheTurnedHeadLeftOut) {
  // at-sea-flexure.yaml: since the dock calibration the hull has turned A1 by ~5" and A2 by
  // ~1' in deck axes. The monitor sees only the difference, in A2's sensor axes:
  //   delta = R_deck_from_A2^T (f_A2 - f_A1)   (small angles).
  const auto truth = io::ReadTruthFile(SolveDataDir() + "/sea-flexure/truth.yaml");
  ASSERT_TRUE(truth.ok()) << truth.ErrorText();
  const io::TruthSensorRecord& a1 = TruthSensor(truth.value, SensorId::kA1);
  const io::TruthSensorRecord& a2 = TruthSensor(truth.value, SensorId::kA2);
  Vec3 f_difference_arcsec = Vec3::Zero();
  for (std::size_t k = 0; k < a2.frames.size(); ++k) f_difference_arcsec += a2.frames[k].flexure_arcsec - a1.frames[k].flexure_arcsec;
  f_difference_arcsec /= static_cast<double>(a2.frames.size());
  const Vec3 expected_arcsec = a2.R_deck_from_sensor.transpose() * f_difference_arcsec;
  ASSERT_GT(expected_arcsec.norm(), 50.0);  // the scenario is what this test says it is

  const std::string alignment = CalibrationDir() + "/alignment-flexure.csv";
  const RunResult run = RunAstrodeck(FlexureFuseArgs() + " --alignment " + alignment);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<CsvRow> pairs = ParseCsv(Slurp(alignment));
  ASSERT_GT(pairs.size(), 40u);
  const CsvRow& last = pairs.back();
  EXPECT_EQ(last.at("pair"), "A1-A2");
  EXPECT_EQ(last.at("alarm"), "true");
  const char* axes[3] = {"roll", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const double mean = Num(last, std::string("mean_") + axes[k] + "_arcsec");
    const double sigma = Num(last, std::string("sigma_") + axes[k] + "_arcsec");
    // The window's sigma treats epochs as independent and is optimistic under correlated frame
    // errors (head_alignment.hpp); 2" covers that on the cross axes.
    EXPECT_NEAR(mean, expected_arcsec[k], 4.0 * sigma + 2.0) << axes[k] << " sigma " << sigma;
  }
  EXPECT_NEAR(Num(last, "angle_arcsec"), expected_arcsec.norm(), 10.0);
  // The fused output: A2 disagrees with A1 far beyond its covariance and is left out.
  const std::vector<CsvRow> rows = ParseCsv(run.out);
  int single_inconsistent = 0;
  for (const CsvRow& row : rows) {
    single_inconsistent += row.at("status") == "single" && row.at("reason").find("A2 inconsistent") != std::string::npos;
  }
  EXPECT_GE(single_inconsistent, static_cast<int>(rows.size()) * 3 / 4);
  EXPECT_THAT(run.err, HasSubstr("alarm: A2 turned"));
}

TEST(FuseCli, AnInputWithoutACalibrationOrAnUnknownHeadIsAUsageError) {
  RunResult run = RunAstrodeck("fuse --config config/fusion.yaml --input A1=" + SolveDataDir() + "/sea/A1");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("--input A1 needs --calibration A1=FILE"));
  run = RunAstrodeck("fuse --config config/fusion.yaml --input A3=x --calibration A3=y");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("A3: not a head of the fusion file"));
  run = RunAstrodeck("fuse --config config/fusion.yaml --input A1");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("expected HEAD=VALUE"));
}

// An --out (or --plot, --alignment) that is one of fuse's inputs, here a head's calibration
// file or the rates, is refused before any frame runs, and the file is untouched.
TEST(FuseCli, AnOutputThatIsACalibrationOrTheRatesIsRefusedBeforeTheRun) {
  const std::string calibration = CalibrationDir() + "/cal-A2.yaml";
  const std::string before = Slurp(calibration);
  RunResult run = RunAstrodeck(FuseArgs() + " --out " + calibration);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("cal-A2.yaml: is also an input"));
  EXPECT_THAT(run.err, ::testing::Not(HasSubstr("frames")));  // refused before the first head ran
  EXPECT_EQ(Slurp(calibration), before);
  run = RunAstrodeck(FuseArgs() + " --alignment " + SolveDataDir() + "/sea/rates.csv");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("rates.csv: is also an input"));
}

}  // namespace
