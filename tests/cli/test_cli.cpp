// The astrodeck executable, run as a real process: exit codes, stdout and stderr.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

RunResult RunAstrodeck(const std::string& args) {
  const std::string base = ::testing::TempDir() + "astrodeck_cli_" + std::to_string(::getpid());
  const std::string command =
      std::string(ASTRODECK_EXE) + " " + args + " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(command.c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = Slurp(base + ".out");
  result.err = Slurp(base + ".err");
  return result;
}

TEST(CliHelp, ListsTheSubcommandsAndExitsZero) {
  const RunResult r = RunAstrodeck("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("config"));
  EXPECT_THAT(r.out, HasSubstr("geometry"));
  EXPECT_THAT(r.out, HasSubstr("observe"));  // planned commands are listed as such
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

}  // namespace
