// `astrodeck solve` end to end: simulated frame folders (real renderer, real catalog) through
// the real extraction, identification and attitude, in a real process; errors against the
// simulator's truth, which only this test reads.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "cli_runner.hpp"
#include "solve_support.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace astrodeck;
using namespace astrodeck::testing;

struct Stats {
  int rows = 0;
  int ok = 0;
  int tracked = 0;
  double sum_boresight2 = 0.0;
  double sum_roll2 = 0.0;
  double worst_boresight = 0.0;
  double worst_roll = 0.0;
  double RmsBoresight() const { return ok > 0 ? std::sqrt(sum_boresight2 / ok) : 1e9; }
  double RmsRoll() const { return ok > 0 ? std::sqrt(sum_roll2 / ok) : 1e9; }
};

Stats Evaluate(const std::vector<CsvRow>& rows, const io::TruthSensorRecord& truth) {
  Stats stats;
  for (const CsvRow& row : rows) {
    ++stats.rows;
    if (row.at("status") != "ok") continue;
    const io::TruthFrameRecord* frame = TruthFrame(truth, row.at("file"));
    if (frame == nullptr) {
      ADD_FAILURE() << "no truth for " << row.at("file");
      continue;
    }
    ++stats.ok;
    if (row.at("mode") == "track") ++stats.tracked;
    const PointingError error = ErrorOf(TruthDpFromSensor(truth, *frame), EstimateOf(row));
    stats.sum_boresight2 += error.boresight_arcsec * error.boresight_arcsec;
    stats.sum_roll2 += error.roll_arcsec * error.roll_arcsec;
    stats.worst_boresight = std::max(stats.worst_boresight, error.boresight_arcsec);
    stats.worst_roll = std::max(stats.worst_roll, std::abs(error.roll_arcsec));
    if (std::getenv("ASTRODECK_TEST_VERBOSE") != nullptr) {
      std::printf("  %s %s det %s id %s rms %s sigma %s/%s: boresight %.2f\" roll %.1f\"\n", row.at("file").c_str(),
                  row.at("mode").c_str(), row.at("detected").c_str(), row.at("identified").c_str(),
                  row.at("residual_rms_arcsec").c_str(), row.at("sigma_cross_arcsec").c_str(),
                  row.at("sigma_roll_arcsec").c_str(), error.boresight_arcsec, error.roll_arcsec);
    }
  }
  return stats;
}

io::TruthRun LoadTruth(const std::string& run) {
  const auto truth = io::ReadTruthFile(SolveDataDir() + "/" + run + "/truth.yaml");
  EXPECT_TRUE(truth.ok()) << truth.ErrorText();
  return truth.value;
}

std::vector<CsvRow> Solve(const std::string& folder, const std::string& sensor_file, const std::string& extra = "") {
  const auto run = RunAstrodeck("solve " + folder + " --sensor " + sensor_file + CacheOption() + " " + extra);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return ParseCsv(run.out);
}

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "astrodeck_solve_" + name + "_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void CopyFolder(const std::string& from, const std::string& to) {
  fs::create_directories(to);
  for (const auto& entry : fs::directory_iterator(from)) fs::copy(entry.path(), to + "/" + entry.path().filename().string());
}

TEST(SolveCli, DockFramesMeetTheBoresightAndRollTargets) {
  const io::TruthRun truth = LoadTruth("dock");
  for (const auto& [id, file] : {std::pair{SensorId::kA1, "config/sensors/a1.yaml"}, {SensorId::kA2, "config/sensors/a2.yaml"}}) {
    const io::TruthSensorRecord& sensor = TruthSensor(truth, id);
    const auto rows = Solve(SolveDataDir() + "/dock/" + sensor.folder, file);
    const Stats stats = Evaluate(rows, sensor);
    SCOPED_TRACE(SensorIdName(id));
    EXPECT_EQ(stats.rows, static_cast<int>(sensor.frames.size()));
    EXPECT_EQ(stats.ok, stats.rows);
    EXPECT_GE(stats.tracked, stats.rows - 2);  // lost-in-space starts, tracking follows
    EXPECT_LE(stats.RmsBoresight(), 2.0);
    EXPECT_LE(stats.RmsRoll(), 30.0);
    std::printf("[measured] dock %s: %d/%d ok, %d tracked, boresight RMS %.2f\" (worst %.2f), roll RMS %.1f\" (worst %.1f)\n",
                SensorIdName(id), stats.ok, stats.rows, stats.tracked, stats.RmsBoresight(), stats.worst_boresight,
                stats.RmsRoll(), stats.worst_roll);
  }
}

TEST(SolveCli, SeaFramesMeetTheTargetsWhileTheShipRollsAndPitches) {
  const io::TruthRun truth = LoadTruth("sea");
  for (const auto& [id, file] : {std::pair{SensorId::kA1, "config/sensors/a1.yaml"}, {SensorId::kA2, "config/sensors/a2.yaml"}}) {
    const io::TruthSensorRecord& sensor = TruthSensor(truth, id);
    const auto rows = Solve(SolveDataDir() + "/sea/" + sensor.folder, file);
    const Stats stats = Evaluate(rows, sensor);
    SCOPED_TRACE(SensorIdName(id));
    int clouded = 0;
    for (const auto& frame : sensor.frames) clouded += frame.clouded ? 1 : 0;
    EXPECT_EQ(stats.rows, static_cast<int>(sensor.frames.size()));
    EXPECT_GE(stats.ok, stats.rows - clouded - 2);
    EXPECT_GE(stats.tracked, stats.ok / 2);
    EXPECT_LE(stats.RmsBoresight(), 2.0);
    EXPECT_LE(stats.RmsRoll(), 30.0);
    EXPECT_LE(stats.worst_boresight, 20.0);  // no wrong identification reported as ok
    std::printf("[measured] sea %s: %d/%d ok (%d clouded), %d tracked, boresight RMS %.2f\" (worst %.2f), roll RMS %.1f\" (worst %.1f)\n",
                SensorIdName(id), stats.ok, stats.rows, clouded, stats.tracked, stats.RmsBoresight(),
                stats.worst_boresight, stats.RmsRoll(), stats.worst_roll);
  }
}

// Six bright point sources that are no catalog star (glints, debris, planets) are painted
// into every dock frame, away from the true stars; satellite streaks and cosmic rays are
// already part of the simulation. A wrong identification would put the attitude off by
// degrees: no ok row may be further than 20" from truth.
TEST(SolveCli, FalseObjectsNeverGiveAWrongAttitudeReportedOk) {
  const io::TruthRun truth = LoadTruth("dock");
  const io::TruthSensorRecord& sensor = TruthSensor(truth, SensorId::kA1);
  const std::string dir = TempDir("false") + "/A1";
  CopyFolder(SolveDataDir() + "/dock/" + sensor.folder, dir);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> where(20.0, 1000.0);
  for (const auto& frame : sensor.frames) {
    cv::Mat image = cv::imread(dir + "/" + frame.file, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(image.empty());
    int painted = 0;
    while (painted < 6) {
      const double col = where(rng), row = where(rng);
      bool near_star = false;
      for (const auto& star : frame.stars) near_star |= std::hypot(star.col_px - col, star.row_px - row) < 12.0;
      if (near_star) continue;
      for (int r = static_cast<int>(row) - 4; r <= static_cast<int>(row) + 4; ++r) {
        for (int c = static_cast<int>(col) - 4; c <= static_cast<int>(col) + 4; ++c) {
          const double g = 12000.0 * std::exp(-((c - col) * (c - col) + (r - row) * (r - row)) / (2 * 0.8 * 0.8));
          image.at<std::uint16_t>(r, c) = cv::saturate_cast<std::uint16_t>(image.at<std::uint16_t>(r, c) + g);
        }
      }
      ++painted;
    }
    ASSERT_TRUE(cv::imwrite(dir + "/" + frame.file, image));
  }
  for (const std::string mode : {"--no-tracking", ""}) {
    SCOPED_TRACE(mode.empty() ? "tracking" : mode);
    const Stats stats = Evaluate(Solve(dir, "config/sensors/a1.yaml", mode), sensor);
    EXPECT_GE(stats.ok, stats.rows * 9 / 10);
    EXPECT_LE(stats.worst_boresight, 20.0);
    EXPECT_LE(stats.worst_roll, 120.0);
    std::printf("[measured] 6 false point sources per frame (%s): %d/%d ok, worst boresight %.2f\", worst roll %.1f\"\n",
                mode.empty() ? "tracking" : "lost-in-space only", stats.ok, stats.rows, stats.worst_boresight,
                stats.worst_roll);
  }
}

TEST(SolveCli, CorruptAndMissingImagesGiveBadImageRowsAndTheRunGoesOn) {
  const std::string dir = TempDir("corrupt") + "/A1";
  CopyFolder(SolveDataDir() + "/dock/A1", dir);
  { std::ofstream(dir + "/frame_000003.png", std::ios::trunc) << "not a png"; }
  fs::remove(dir + "/frame_000005.png");
  const std::string out = dir + "/../solve.csv";
  const auto run = RunAstrodeck("solve " + dir + " --sensor config/sensors/a1.yaml --out " + out + CacheOption());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto rows = ParseCsv(Slurp(out));
  ASSERT_GE(rows.size(), 8u);
  EXPECT_EQ(rows[3].at("status"), "bad_image");
  EXPECT_THAT(rows[3].at("reason"), HasSubstr("frame_000003.png"));
  EXPECT_EQ(rows[5].at("status"), "bad_image");
  EXPECT_THAT(rows[5].at("reason"), HasSubstr("frame_000005.png"));
  EXPECT_EQ(rows[3].at("azimuth_deg"), "");
  EXPECT_EQ(rows[4].at("status"), "ok");
  EXPECT_EQ(rows[6].at("status"), "ok");
  EXPECT_EQ(rows[6].at("mode"), "track");
  EXPECT_THAT(run.err, HasSubstr("bad_image 2"));
}

TEST(SolveCli, BadSessionYamlStopsTheRunNamingTheKey) {
  const std::string dir = TempDir("session") + "/A1";
  CopyFolder(SolveDataDir() + "/dock/A1", dir);
  std::string session = Slurp(dir + "/session.yaml");
  const auto at = session.find("pressure_hpa:");
  ASSERT_NE(at, std::string::npos);
  session.replace(at, session.find_first_of(",}\n", at) - at, "pressure_hpa: lots");
  { std::ofstream(dir + "/session.yaml", std::ios::trunc) << session; }
  const auto run = RunAstrodeck("solve " + dir + " --sensor config/sensors/a1.yaml" + CacheOption());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("session.yaml"));
  EXPECT_THAT(run.err, HasSubstr("weather.pressure_hpa"));
  EXPECT_EQ(run.out, "");
}

TEST(SolveCli, TheSensorFileMustMatchTheFolder) {
  const auto run = RunAstrodeck("solve " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a2.yaml" + CacheOption());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("sensor A1"));
  EXPECT_THAT(run.err, HasSubstr("a2.yaml"));
}

TEST(SolveCli, ACalibrationAddsTheSingleSensorShipAttitude) {
  // The calibration here is made from the truth installation: this checks the ship-attitude
  // columns, not the calibration (CalibrateCli does that).
  const io::TruthRun truth = LoadTruth("sea");
  const io::TruthSensorRecord& sensor = TruthSensor(truth, SensorId::kA2);
  InstallationCalibration calibration;
  calibration.sensor = SensorId::kA2;
  calibration.R_deck_from_sensor = sensor.R_deck_from_sensor;
  calibration.angles = InstallationFromMatrix(sensor.R_deck_from_sensor);
  const std::string cal = TempDir("cal") + "/cal-a2.yaml";
  std::string error;
  ASSERT_TRUE(io::WriteCalibrationFile(cal, calibration, &error)) << error;
  const std::string plot = cal + ".svg";
  const auto rows =
      Solve(SolveDataDir() + "/sea/" + sensor.folder, "config/sensors/a2.yaml", "--calibration " + cal + " --plot " + plot);
  const std::string svg = Slurp(plot);
  EXPECT_THAT(svg, HasSubstr("single-sensor ship attitude from A2"));
  EXPECT_THAT(svg, HasSubstr("roll about its median"));
  std::size_t circles = 0;
  for (std::size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++circles;
  int ok_rows = 0;
  for (const CsvRow& row : rows) ok_rows += row.at("status") == "ok" ? 1 : 0;
  EXPECT_EQ(circles, 3u * static_cast<std::size_t>(ok_rows));  // one point per solved frame and panel
  int checked = 0;
  for (const CsvRow& row : rows) {
    if (row.at("status") != "ok") continue;
    const io::TruthFrameRecord* frame = TruthFrame(sensor, row.at("file"));
    ASSERT_NE(frame, nullptr);
    const Mat3 R_est = DpFromDeck({Num(row, "ship_heading_deg") * kDegToRad, Num(row, "ship_pitch_deg") * kDegToRad,
                                   Num(row, "ship_roll_deg") * kDegToRad});
    const Mat3 R_true = DpFromDeck(ShipAttitudeAnglesFromDeg(frame->ship_attitude));
    // One sensor: weak about its boresight (tens of arcsec), good across it.
    EXPECT_LT(RotationAngleBetween(R_est, R_true) / kArcsecToRad, 120.0) << row.at("file");
    ++checked;
  }
  EXPECT_GT(checked, static_cast<int>(rows.size()) * 8 / 10);
}

// --timings: one row per frame with every stage's time, consistent with each other (the
// stages are parts of the total), and the medians on stderr. Only the shape and the sums are
// checked here: the times themselves are measured by the benchmarks, not by tests.
TEST(SolveCli, TimingsGiveEveryStagePerFrameAndTheMedians) {
  const std::string dir = TempDir("timings");
  const auto run = RunAstrodeck("solve " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml --out " + dir +
                                "/solve.csv --timings " + dir + "/timings.csv" + CacheOption());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("median per frame: decode "));
  EXPECT_THAT(run.err, HasSubstr(" ms, total "));
  const std::vector<CsvRow> rows = ParseCsv(Slurp(dir + "/timings.csv"));
  const std::vector<CsvRow> solved = ParseCsv(Slurp(dir + "/solve.csv"));
  ASSERT_EQ(rows.size(), solved.size());
  ASSERT_FALSE(rows.empty());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].at("file"), solved[i].at("file"));
    // Each stage lies inside the frame's total. (Not their sum: a lost-in-space frame's
    // identification times the attitude fits it makes, which the attitude stage also counts.)
    for (const char* stage : {"decode_ms", "extract_ms", "identify_ms", "attitude_ms"}) {
      EXPECT_GE(Num(rows[i], stage), 0.0) << stage;
      EXPECT_GE(Num(rows[i], "total_ms") + 0.01, Num(rows[i], stage)) << stage << " of " << rows[i].at("file");
    }
    EXPECT_GT(Num(rows[i], "decode_ms"), 0.0);
    EXPECT_GE(Num(rows[i], "total_ms") + 0.01, Num(rows[i], "decode_ms") + Num(rows[i], "extract_ms"));
  }
  const auto self = RunAstrodeck("solve " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml --out " + dir +
                                 "/same.csv --timings " + dir + "/same.csv" + CacheOption());
  EXPECT_EQ(self.exit_code, 1);  // two outputs may not be one file
}

TEST(SolveCli, AMismatchedCalibrationIsRefused) {
  InstallationCalibration calibration;
  calibration.sensor = SensorId::kA2;
  const std::string cal = TempDir("calmis") + "/cal.yaml";
  std::string error;
  ASSERT_TRUE(io::WriteCalibrationFile(cal, calibration, &error)) << error;
  const auto run = RunAstrodeck("solve " + SolveDataDir() + "/dock/A1 --sensor config/sensors/a1.yaml --calibration " +
                                cal + CacheOption());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("calibration of sensor A2"));
}

}  // namespace
