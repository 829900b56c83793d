// The astrodeck executable, run as a real process: exit codes, stdout and stderr.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "cli_runner.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

using astrodeck::testing::RunAstrodeck;
using astrodeck::testing::RunResult;

TEST(CliHelp, ListsTheSubcommandsAndExitsZero) {
  const RunResult r = RunAstrodeck("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("config"));
  EXPECT_THAT(r.out, HasSubstr("geometry"));
  EXPECT_THAT(r.out, HasSubstr("observe"));
  EXPECT_THAT(r.out, HasSubstr("simulate"));  // planned commands are listed as such
  EXPECT_THAT(r.err, IsEmpty());
}

TEST(CliUsage, NoCommandIsAUsageError) {
  const RunResult r = RunAstrodeck("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("usage: astrodeck"));
}

TEST(CliUsage, UnknownCommandExitsTwoOnStderr) {
  const RunResult r = RunAstrodeck("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown command 'frobnicate'"));
  EXPECT_THAT(r.out, IsEmpty());
}

TEST(CliUsage, UnknownOptionIsNamed) {
  const RunResult r = RunAstrodeck("geometry --sensor config/sensors/a1.yaml --colour red");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--colour"));
}

TEST(CliUsage, AWholeNumberOptionRefusesAFraction) {
  const RunResult r = RunAstrodeck("calibrate some/dir --sensor config/sensors/a1.yaml --out x.yaml --min-frames 3.7");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--min-frames '3.7' is not a whole number; allowed [1, 100000]"));
  const RunResult frames = RunAstrodeck("simulate config/scenarios/paper-dock.yaml --out /tmp/never --frames 2.5");
  EXPECT_EQ(frames.exit_code, 2);
  EXPECT_THAT(frames.err, HasSubstr("--frames '2.5' is not a whole number"));
}

TEST(CliUsage, OutOfRangeNumberNamesTheOptionAndRange) {
  const RunResult r = RunAstrodeck("geometry --sensor config/sensors/a1.yaml --heading 400");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--heading 400 is out of range; allowed [0, 360] deg"));
}

TEST(CliConfigCheck, BundledConfigsAreValid) {
  const RunResult r = RunAstrodeck(
      "config check config/sensors/a1.yaml config/sensors/a2.yaml config/site.yaml "
      "config/fusion.yaml");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("config/sensors/a1.yaml: ok (sensor)"));
  EXPECT_THAT(r.out, HasSubstr("config/fusion.yaml: ok (fusion)"));
}

TEST(CliConfigCheck, BadFileFailsWithFileLineAndKey) {
  const std::string path = ::testing::TempDir() + "astrodeck_bad_sensor.yaml";
  std::ofstream(path) << "sensor: A1\ncamera:\n  focal_length_mm: -5\n  pixel_pitch_mm: 0.013\n"
                         "  principal_point: {col_px: 512, row_px: 512}\n  width_px: 1024\n"
                         "  height_px: 1024\ndesign_installation: {azimuth_deg: 185, elevation_deg: 40}\n";
  const RunResult r = RunAstrodeck("config check " + path);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr(path + ":3:20: camera.focal_length_mm: out of range"));
}

TEST(CliGeometry, A1PointsAstern) {
  const RunResult r = RunAstrodeck("geometry --sensor config/sensors/a1.yaml --heading 46.4746");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("field of view 8.02"));
  EXPECT_THAT(r.out, HasSubstr("azimuth 185.000000 deg, elevation +40.000000 deg"));
}

TEST(CliGeometry, MissingSensorOptionIsAUsageError) {
  const RunResult r = RunAstrodeck("geometry");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--sensor"));
}

namespace observe {

const char* const kSirius =
    "observe --hip 32349 --utc 2013-03-15T13:00:00.000Z --lat 31.9 --lon 120.26 --height 5";

double JsonNumber(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\": ");
  EXPECT_NE(at, std::string::npos) << key << " missing in " << json;
  if (at == std::string::npos) return 0.0;
  return std::stod(json.substr(at + key.size() + 4));
}

TEST(CliObserve, JsonHasTheDocumentedKeysAndMatchesPyerfa) {
  const RunResult r = RunAstrodeck(std::string(kSirius) +
                                   " --pressure 1021.7 --temperature 11.1 --humidity 0.5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(JsonNumber(r.out, "hip"), 32349);
  // pyerfa 2.0.0.1 eraAtco13 with the same inputs (refraction by ERFA's own one-step
  // solution): azimuth 212.1349618368, elevation 34.8710380409 deg.
  EXPECT_NEAR(JsonNumber(r.out, "azimuth_deg"), 212.1349618368, 0.005 / 3600);
  EXPECT_NEAR(JsonNumber(r.out, "elevation_deg"), 34.8710380409, 0.005 / 3600);
  EXPECT_NEAR(JsonNumber(r.out, "refraction_arcsec"), 83.24, 0.01);
}

TEST(CliObserve, PressureZeroOrModelNoneTurnsRefractionOff) {
  for (const char* off : {" --pressure 0 --json", " --refraction none --json"}) {
    const RunResult r = RunAstrodeck(std::string(kSirius) + off);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(JsonNumber(r.out, "refraction_arcsec"), 0.0);
    EXPECT_DOUBLE_EQ(JsonNumber(r.out, "elevation_deg"), JsonNumber(r.out, "true_elevation_deg"));
  }
}

TEST(CliObserve, TextOutputHasSevenDecimals) {
  const RunResult r = RunAstrodeck(kSirius);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("azimuth          212.13496"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("elevation +34\\.[0-9]{7}"));
}

TEST(CliObserve, BadInputExitsTwoNamingTheArgument) {
  struct Case {
    std::string args, message;
  } cases[] = {
      {"observe --hip 1234567 --utc 2013-03-15T13:00:00Z --lat 31.9 --lon 120", "--hip"},
      // HIP 87937 is Barnard's star, V 9.5: beyond the catalog's V <= 7.5.
      {"observe --hip 87937 --utc 2013-03-15T13:00:00Z --lat 31.9 --lon 120", "not in the catalog"},
      {"observe --hip 32349 --utc 2013-03-15T25:00:00Z --lat 31.9 --lon 120", "--utc"},
      {"observe --hip 32349 --utc 2013-03-15 --lat 31.9 --lon 120", "--utc"},
      {"observe --hip 32349 --utc 2013-03-15T13:00:00Z --lat 91 --lon 120", "--lat 91 is out of range"},
      {"observe --hip 32349 --utc 2013-03-15T13:00:00Z --lon 120", "--lat"},
      {"observe --hip 32349 --utc 2013-03-15T13:00:00Z --lat 31.9 --lon 120 --refraction magic",
       "--refraction"},
  };
  for (const Case& c : cases) {
    const RunResult r = RunAstrodeck(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
  }
}

TEST(CliObserve, DubiousYearIsAWarningNotAnError) {
  const RunResult r =
      RunAstrodeck("observe --hip 32349 --utc 2031-01-01T13:00:00Z --lat 31.9 --lon 120.26 --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("dubious year"));
}

}  // namespace observe

}  // namespace
