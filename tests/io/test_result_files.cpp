// The tools' result CSVs read back for the report: the per-frame calibration table round-trips,
// columns are found by name, and a bad file is named with its line and column.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "astrodeck/io/result_files.hpp"

namespace astrodeck::io {
namespace {

using ::testing::HasSubstr;

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "astrodeck_results_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ResultFiles, TheCalibrationFrameTableRoundTrips) {
  CalibrationResult result;
  CalibrationFrameReport ok;
  ok.label = "f0001.png";
  ok.utc = ParseIso8601Utc("2013-03-15T13:00:00.100Z").utc;
  ok.accepted = true;
  ok.reason = "ok";
  ok.stars = 17;
  ok.residual_rms_arcsec = 1.234;
  ok.angles = {185.1093 * kDegToRad, 39.3734 * kDegToRad, -0.2262 * kDegToRad};
  ok.deviation_arcsec = 2.5;
  CalibrationFrameReport failed;
  failed.label = "f0002.png";
  failed.utc = ParseIso8601Utc("2013-03-15T13:00:00.200Z").utc;
  failed.reason = "too_few_stars: 2 identified, 5 needed";
  result.frames = {ok, failed};
  const auto loaded = ReadCalibrationFramesCsv(Write("frames.csv", FormatCalibrationFramesCsv(result)));
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  ASSERT_EQ(loaded.value.size(), 2u);
  const CalibrationFrameRow& a = loaded.value[0];
  EXPECT_EQ(a.label, "f0001.png");
  EXPECT_TRUE(a.accepted);
  EXPECT_EQ(a.stars, 17);
  ASSERT_TRUE(a.angles.has_value());
  EXPECT_NEAR(a.angles->azimuth_rad, ok.angles.azimuth_rad, 1e-9 * kDegToRad);
  EXPECT_NEAR(a.angles->roll_rad, ok.angles.roll_rad, 1e-9 * kDegToRad);
  EXPECT_NEAR(a.deviation_arcsec, 2.5, 1e-9);
  EXPECT_EQ(UnixNsFromUtc(a.utc), UnixNsFromUtc(ok.utc));
  const CalibrationFrameRow& b = loaded.value[1];
  EXPECT_FALSE(b.accepted);
  EXPECT_FALSE(b.angles.has_value());
  EXPECT_EQ(b.reason, failed.reason);  // with its comma, quoted
}

TEST(ResultFiles, ColumnsAreFoundByNameAndEmptyCellsAreMissingValues) {
  const std::string path = Write("fused.csv",
                                 "utc,status,sources,stars,heading_deg,pitch_deg,roll_deg,sigma_heading_arcsec,"
                                 "sigma_pitch_arcsec,sigma_roll_arcsec,extra,reason\n"
                                 "2024-06-01T20:00:00.000Z,fused,A1+A2,41,123.5,1.25,-2.5,0.4,0.3,0.6,x,ok\n"
                                 "2024-06-01T20:00:00.100Z,invalid,,0,,,,,,,x,\"no head, none\"\n");
  const auto loaded = ReadFusedCsv(path);
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  ASSERT_EQ(loaded.value.size(), 2u);
  ASSERT_TRUE(loaded.value[0].ship.has_value());
  EXPECT_NEAR(loaded.value[0].ship->heading_rad, 123.5 * kDegToRad, 1e-12);
  EXPECT_EQ(loaded.value[0].sources, "A1+A2");
  EXPECT_NEAR(loaded.value[0].sigma_arcsec.roll, 0.6, 1e-12);
  EXPECT_FALSE(loaded.value[1].ship.has_value());
}

TEST(ResultFiles, AMissingColumnOrABadCellIsNamed) {
  auto loaded = ReadFusedCsv(Write("nofused.csv", "utc,status\n2024-06-01T20:00:00.000Z,fused\n"));
  ASSERT_FALSE(loaded.ok());
  EXPECT_THAT(loaded.ErrorText(), HasSubstr("nofused.csv:1"));
  EXPECT_THAT(loaded.ErrorText(), HasSubstr("missing column sources"));
  const auto solve = ReadSolveCsv(Write("solve.csv",
                                        "file,utc,status,mode,detected,identified,residual_rms_arcsec,reason\n"
                                        "a.png,2024-06-01T20:00:00.000Z,ok,tracking,12,ten,0.5,ok\n"));
  ASSERT_FALSE(solve.ok());
  EXPECT_THAT(solve.ErrorText(), HasSubstr("solve.csv:2"));
  EXPECT_THAT(solve.ErrorText(), HasSubstr("identified"));
  EXPECT_THAT(solve.ErrorText(), HasSubstr("not a number"));
  const auto missing = ReadAlignmentCsv(::testing::TempDir() + "no/such/alignment.csv");
  EXPECT_FALSE(missing.ok());
  EXPECT_THAT(missing.ErrorText(), HasSubstr("alignment.csv"));
}

}  // namespace
}  // namespace astrodeck::io
