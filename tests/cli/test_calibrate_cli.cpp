// `astrodeck calibrate` end to end on the simulated dock folders of the solve_data fixture
// (30 frames per sensor): the installation against the simulator's truth, the file's
// contents and atomic replacement, the printed table, and refusals.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "astrodeck/io/calibration_file.hpp"
#include "cli_runner.hpp"
#include "solve_support.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace astrodeck;
using namespace astrodeck::testing;

std::string OutDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "astrodeck_cal_" + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The paper's noise level (paper-dock-real: the heads moving in their mounts, 3" seeing):
// the frames are kept, the session is worth only a few independent frames, the error is
// within the reported sigma (3 sigma; this night's run is deterministic), and the table warns
// that the session is too short for the targets.
std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(CalibrateCli, APaperNoiseNightKeepsItsFramesAndReportsAnHonestSigma) {
  const auto truth = io::ReadTruthFile(SolveDataDir() + "/dock-real/truth.yaml");
  ASSERT_TRUE(truth.ok()) << truth.ErrorText();
  const std::string dir = OutDir("real");
  for (const auto& [id, file] : {std::pair{SensorId::kA1, "config/sensors/a1.yaml"}, {SensorId::kA2, "config/sensors/a2.yaml"}}) {
    SCOPED_TRACE(SensorIdName(id));
    const io::TruthSensorRecord& sensor = TruthSensor(truth.value, id);
    const std::string out = dir + "/cal-" + SensorIdName(id) + ".yaml";
    const RunResult run = RunAstrodeck("calibrate " + SolveDataDir() + "/dock-real/" + SensorIdName(id) + " --sensor " +
                                       file + " --summary-only --out " + out + CacheOption());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_THAT(run.out, HasSubstr("eff. frames"));
    EXPECT_THAT(run.out, HasSubstr("warning: the roll sigma is"));
    EXPECT_THAT(run.out, HasSubstr("minutes of frames are needed"));
    const auto cal = io::ReadCalibrationFile(out);
    ASSERT_TRUE(cal.ok()) << cal.ErrorText();
    const int frames = static_cast<int>(sensor.frames.size());
    EXPECT_GE(cal.value.frames_used, frames * 95 / 100);  // fewer than 5 % rejected
    const AngleTripleArcsec error =
        InstallationDifferenceArcsec(cal.value.angles, InstallationAnglesFromDeg(sensor.true_installation));
    const double cos_e = std::cos(cal.value.angles.elevation_rad);
    EXPECT_LE(std::abs(error.azimuth), 3.0 * cal.value.sigma_arcsec.azimuth * cos_e);
    EXPECT_LE(std::abs(error.elevation), 3.0 * cal.value.sigma_arcsec.elevation);
    EXPECT_LE(std::abs(error.roll), 3.0 * cal.value.sigma_arcsec.roll);
    // Frames correlated over seconds: far fewer independent frames than frames.
    EXPECT_GT(cal.value.effective_frames.roll, 0.0);
    EXPECT_LT(cal.value.effective_frames.roll, frames / 10.0);
    EXPECT_LT(cal.value.effective_frames.azimuth, frames / 10.0);
    std::printf("[measured] %s at paper noise: dA cosE %.2f\" (sigma %.2f\"), dE %.2f\" (%.2f\"), dg %.1f\" (%.1f\"); "
                "effective frames %.1f / %.1f / %.1f of %d\n",
                SensorIdName(id), error.azimuth, cal.value.sigma_arcsec.azimuth * cos_e, error.elevation,
                cal.value.sigma_arcsec.elevation, error.roll, cal.value.sigma_arcsec.roll, cal.value.effective_frames.azimuth,
                cal.value.effective_frames.elevation, cal.value.effective_frames.roll, frames);
  }
}

TEST(CalibrateCli, BothSensorsMeetTheInstallationTargetsAgainstTruth) {
  const auto truth = io::ReadTruthFile(SolveDataDir() + "/dock/truth.yaml");
  ASSERT_TRUE(truth.ok()) << truth.ErrorText();
  const std::string dir = OutDir("targets");
  for (const auto& [id, file] : {std::pair{SensorId::kA1, "config/sensors/a1.yaml"}, {SensorId::kA2, "config/sensors/a2.yaml"}}) {
    SCOPED_TRACE(SensorIdName(id));
    const io::TruthSensorRecord& sensor = TruthSensor(truth.value, id);
    const std::string out = dir + "/cal-" + SensorIdName(id) + ".yaml";
    const auto run = RunAstrodeck("calibrate " + SolveDataDir() + "/dock/" + sensor.folder + " --sensor " + file +
                                  " --out " + out + CacheOption());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const auto cal = io::ReadCalibrationFile(out);
    ASSERT_TRUE(cal.ok()) << cal.ErrorText();
    EXPECT_EQ(cal.value.sensor, id);
    const AngleTripleArcsec error =
        InstallationDifferenceArcsec(cal.value.angles, InstallationAnglesFromDeg(sensor.true_installation));
    const double d_az = error.azimuth, d_el = error.elevation, d_roll = error.roll;
    EXPECT_LE(std::abs(d_az), 1.0);
    EXPECT_LE(std::abs(d_el), 1.0);
    EXPECT_LE(std::abs(d_roll), 10.0);
    EXPECT_LT(RotationAngleBetween(cal.value.R_deck_from_sensor, sensor.R_deck_from_sensor) / kArcsecToRad, 10.0);
    EXPECT_EQ(cal.value.frames_used + cal.value.frames_rejected, static_cast<int>(sensor.frames.size()));
    EXPECT_GE(cal.value.frames_used, 28);
    EXPECT_GT(cal.value.stars_used, 30 * 20);
    // The per-frame scatter is sqrt(frames) times the estimate's uncertainty, roughly.
    EXPECT_GT(cal.value.std_arcsec.roll, cal.value.sigma_arcsec.roll);
    EXPECT_GT(cal.value.sigma_arcsec.azimuth, 0.0);
    EXPECT_NEAR(cal.value.reference_attitude.heading_rad * kRadToDeg, 46.474586111, 1e-9);
    EXPECT_THAT(run.out, HasSubstr("frame_000029.png"));
    EXPECT_THAT(run.out, HasSubstr("azimuth"));
    EXPECT_THAT(run.out, HasSubstr("sigma"));
    std::printf("[measured] calibrate %s (30 frames): dA cosE %.3f\", dE %.3f\", dg %.3f\"; sigma %.3f/%.3f/%.3f\"\n",
                SensorIdName(id), d_az, d_el, d_roll, cal.value.sigma_arcsec.azimuth, cal.value.sigma_arcsec.elevation,
                cal.value.sigma_arcsec.roll);
  }
}

TEST(CalibrateCli, ASecondRunKeepsThePreviousFileAsBak) {
  const std::string out = OutDir("bak") + "/cal.yaml";
  const std::string base = "calibrate " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml --summary-only" +
                           CacheOption() + " --out " + out;
  ASSERT_EQ(RunAstrodeck(base).exit_code, 0);
  ASSERT_EQ(RunAstrodeck(base + " --min-stars 30 --plot " + out + ".svg").exit_code, 0);
  const std::string svg = Slurp(out + ".svg");
  EXPECT_THAT(svg, HasSubstr("<svg"));
  EXPECT_THAT(svg, HasSubstr("roll - estimate"));
  std::size_t circles = 0;
  for (std::size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++circles;
  EXPECT_EQ(circles, 3u * 30u);  // a point per frame and panel
  const auto current = io::ReadCalibrationFile(out);
  const auto previous = io::ReadCalibrationFile(out + ".bak");
  ASSERT_TRUE(current.ok()) << current.ErrorText();
  ASSERT_TRUE(previous.ok()) << previous.ErrorText();
  EXPECT_LE(current.value.frames_used, previous.value.frames_used);
  EXPECT_FALSE(fs::exists(out + ".tmp." + std::to_string(::getpid())));
}

TEST(CalibrateCli, AFolderWithoutReferenceAttitudeIsRefused) {
  const std::string out = OutDir("noref") + "/cal.yaml";
  const auto run = RunAstrodeck("calibrate " + SolveDataDir() + "/sea/A1 --sensor config/sensors/a1.yaml --out " + out +
                                CacheOption());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("reference_attitude"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(CalibrateCli, TooFewUsableFramesFailsWithoutWritingAFile) {
  const std::string out = OutDir("few") + "/cal.yaml";
  const auto run = RunAstrodeck("calibrate " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml --out " + out +
                                " --min-stars 500" + CacheOption());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("too_few_frames"));
  EXPECT_FALSE(fs::exists(out));
}

// Checked before the run: an --out that is one of the inputs (here the sensor file, through a
// symlink) or lies in a missing folder is refused at once, and the input is untouched.
TEST(CalibrateCli, AnOutThatIsAnInputOrUnwritableIsRefusedBeforeTheRun) {
  const std::string dir = OutDir("outcheck");
  fs::copy_file("config/sensors/a1.yaml", dir + "/a1.yaml");
  fs::create_symlink(dir + "/a1.yaml", dir + "/link.yaml");
  const std::string before = ReadText(dir + "/a1.yaml");
  const auto input = RunAstrodeck("calibrate " + SolveDataDir() + "/dock/A1 --sensor " + dir + "/a1.yaml --out " + dir +
                                  "/link.yaml" + CacheOption());
  EXPECT_EQ(input.exit_code, 1);
  EXPECT_THAT(input.err, HasSubstr("is also an input (" + dir + "/a1.yaml)"));
  EXPECT_EQ(ReadText(dir + "/a1.yaml"), before);
  const auto frames = RunAstrodeck("calibrate " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml --out " +
                                   SolveDataDir() + "/dock/A1/frames.csv" + CacheOption());
  EXPECT_EQ(frames.exit_code, 1);
  EXPECT_THAT(frames.err, HasSubstr("frames.csv: is also an input"));
  const auto missing = RunAstrodeck("calibrate " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml --out " +
                                    dir + "/no/such/cal.yaml" + CacheOption());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("does not exist"));
  EXPECT_THAT(missing.err, Not(HasSubstr("frames used")));  // refused before any frame ran
}

// One bad line in frames.csv stops the run with every bad line named (docs/frame-folder.md):
// a calibration from a silently shortened session would claim frames it does not have.
TEST(CalibrateCli, ABadFramesCsvLineStopsTheRunNamingIt) {
  const std::string dir = OutDir("badline");
  fs::copy_file(SolveDataDir() + "/dock/A1/session.yaml", dir + "/session.yaml");
  std::string csv = ReadText(SolveDataDir() + "/dock/A1/frames.csv");
  const int lines = static_cast<int>(std::count(csv.begin(), csv.end(), '\n'));
  csv += "late.png,2013-03-15 13:00:59,0.1\n";
  std::ofstream(dir + "/frames.csv") << csv;
  const auto run = RunAstrodeck("calibrate " + dir + " --sensor config/sensors/a1.yaml --out " + dir + "/cal.yaml" +
                                CacheOption());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("frames.csv:" + std::to_string(lines + 1) + ": utc: not a UTC time"));
  EXPECT_FALSE(fs::exists(dir + "/cal.yaml"));
}

TEST(CalibrateCli, OutIsRequiredAndRangesAreChecked) {
  EXPECT_EQ(RunAstrodeck("calibrate " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml").exit_code, 2);
  const auto run = RunAstrodeck("calibrate " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml --out x.yaml --min-frames 0");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("--min-frames"));
}

}  // namespace
