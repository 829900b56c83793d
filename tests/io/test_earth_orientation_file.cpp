// The IERS finals2000A reader on files in the published fixed-column format
// (tests/data/eop: synthetic values, real layout).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/earth_orientation_file.hpp"

namespace astrodeck::io {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "astrodeck_eop_" + name + "_" + std::to_string(::getpid()) + ".txt";
  std::ofstream(path) << text;
  return path;
}

TEST(Finals2000AFile, ReadsObservedAndPredictedDaysUpToTheEmptyTail) {
  const auto loaded = ReadFinals2000A("tests/data/eop/finals2000A-2013-03.txt");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  const EarthOrientationSeries& series = loaded.value;
  EXPECT_EQ(series.size(), 15u);  // the three days without values are not part of it
  EXPECT_DOUBLE_EQ(series.first_mjd(), 56361.0);
  EXPECT_DOUBLE_EQ(series.last_mjd(), 56375.0);
  EXPECT_DOUBLE_EQ(series.last_observed_mjd(), 56368.0);
  // 2013-03-15T18:00Z: a quarter of the way from 56366 to 56367.
  const EarthOrientationLookup at = series.At(56366.75, {});
  EXPECT_EQ(at.quality, EarthOrientationQuality::kObserved);
  EXPECT_NEAR(at.values.dut1_s, 0.1860000 - 0.75 * 0.0005, 1e-9);
  EXPECT_NEAR(at.values.xp_arcsec, 0.040000 + 0.75 * 0.000092, 1e-9);
  EXPECT_NEAR(at.values.yp_arcsec, 0.355000 + 0.75 * 0.000630, 1e-9);
  EXPECT_EQ(series.At(56370.0, {}).quality, EarthOrientationQuality::kPredicted);
}

TEST(Finals2000AFile, ALeapSecondInTheFileIsInterpolatedThrough) {
  const auto loaded = ReadFinals2000A("tests/data/eop/finals2000A-leap-2012.txt");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  EXPECT_NEAR(loaded.value.At(56108.5, {}).values.dut1_s, -0.4093, 1e-9);
  EXPECT_NEAR(loaded.value.At(56109.5, {}).values.dut1_s, 0.5909, 1e-9);
}

TEST(Finals2000AFile, BadLinesAreNamedWithLineColumnsAndValue) {
  std::ifstream in("tests/data/eop/finals2000A-2013-03.txt");
  std::string line1, line2, line3;
  std::getline(in, line1);
  std::getline(in, line2);
  std::getline(in, line3);
  std::string bad_flag = line2;
  bad_flag[16] = 'X';
  std::string bad_dut1 = line3;
  bad_dut1.replace(58, 10, " 1.2000000");
  const auto loaded = ReadFinals2000A(Write("bad", line1 + "\n" + bad_flag + "\n" + bad_dut1 + "\n"));
  ASSERT_EQ(loaded.errors.size(), 2u) << loaded.ErrorText();
  EXPECT_EQ(loaded.errors[0].line, 2);
  EXPECT_EQ(loaded.errors[0].column, 17);
  EXPECT_NE(loaded.errors[0].ToString().find("polar motion flag (column 17)"), std::string::npos) << loaded.ErrorText();
  EXPECT_EQ(loaded.errors[1].line, 3);
  EXPECT_NE(loaded.errors[1].ToString().find("UT1-UTC (columns 59-68)"), std::string::npos) << loaded.ErrorText();
  EXPECT_NE(loaded.errors[1].ToString().find("out of range"), std::string::npos) << loaded.ErrorText();

  const auto gap = ReadFinals2000A(Write("gap", line1 + "\n" + line3 + "\n"));
  ASSERT_FALSE(gap.ok());
  EXPECT_NE(gap.ErrorText().find("not the day after the previous line's (MJD 56361)"), std::string::npos) << gap.ErrorText();

  EXPECT_FALSE(ReadFinals2000A(Write("empty", "\n")).ok());
  EXPECT_NE(ReadFinals2000A("/nonexistent/finals2000A.all").ErrorText().find("/nonexistent/finals2000A.all"),
            std::string::npos);
  EXPECT_NE(ReadFinals2000A("/dev/zero").ErrorText().find("regular file"), std::string::npos);
}

}  // namespace
}  // namespace astrodeck::io

namespace astrodeck::io {
namespace {

std::int64_t UnixNsOfMjd(double mjd) { return static_cast<std::int64_t>((mjd - 40587.0) * 86400.0) * 1'000'000'000LL; }

TEST(EarthOrientationSource, UsesTheFileInsideItsDaysAndTheFixedValuesOutside) {
  const EarthOrientationConfig fixed{0.1, 0.2, 0.3};
  EarthOrientationSource source;
  std::string error;
  ASSERT_TRUE(source.Open("tests/data/eop/finals2000A-2013-03.txt", fixed, {30.0, 90.0}, &error)) << error;
  const EarthOrientationLookup inside = source.At(UnixNsOfMjd(56366.0));
  EXPECT_EQ(inside.quality, EarthOrientationQuality::kObserved);
  EXPECT_DOUBLE_EQ(inside.values.dut1_s, 0.186);
  EXPECT_FALSE(inside.degrades());
  const EarthOrientationLookup later = source.At(UnixNsOfMjd(56400.0));
  EXPECT_EQ(later.quality, EarthOrientationQuality::kOutOfRange);
  EXPECT_TRUE(later.degrades());
  EXPECT_DOUBLE_EQ(later.values.dut1_s, 0.1);
  EXPECT_NE(later.reason.find("finals2000A-2013-03.txt; the configured values are used"), std::string::npos) << later.reason;
  EXPECT_NE(source.Summary().find("15 days, MJD 56361 to 56375, observed to MJD 56368"), std::string::npos) << source.Summary();

  EarthOrientationSource none;
  ASSERT_TRUE(none.Open("", fixed, {}, &error));
  EXPECT_EQ(none.At(UnixNsOfMjd(56366.0)).quality, EarthOrientationQuality::kConfigured);
  EXPECT_FALSE(none.At(UnixNsOfMjd(56366.0)).degrades());
  EXPECT_FALSE(none.ReloadIfChanged().changed);

  EarthOrientationSource broken;
  EXPECT_FALSE(broken.Open("/nonexistent/finals2000A.all", fixed, {}, &error));
  EXPECT_NE(error.find("/nonexistent/finals2000A.all"), std::string::npos) << error;
}

TEST(EarthOrientationSource, AReplacedFileIsReadAgainAndABadOneKeepsThePrevious) {
  std::ifstream in("tests/data/eop/finals2000A-2013-03.txt");
  std::string text;
  for (std::string line; std::getline(in, line);) text += line + "\n";
  const std::string path = Write("reload", text.substr(0, text.find("13 316")));  // 5 days: 56361..56365
  EarthOrientationSource source;
  std::string error;
  ASSERT_TRUE(source.Open(path, {}, {}, &error)) << error;
  EXPECT_EQ(source.At(UnixNsOfMjd(56370.0)).quality, EarthOrientationQuality::kOutOfRange);
  EXPECT_FALSE(source.ReloadIfChanged().changed);

  std::ofstream(path) << text;  // the new file, a week longer
  std::filesystem::last_write_time(path, std::filesystem::last_write_time(path) + std::chrono::seconds(2));
  const EarthOrientationSource::Reload reload = source.ReloadIfChanged();
  EXPECT_TRUE(reload.changed);
  EXPECT_TRUE(reload.ok) << reload.message;
  EXPECT_EQ(source.At(UnixNsOfMjd(56370.0)).quality, EarthOrientationQuality::kPredicted);

  std::ofstream(path) << "garbage\n";
  std::filesystem::last_write_time(path, std::filesystem::last_write_time(path) + std::chrono::seconds(4));
  const EarthOrientationSource::Reload bad = source.ReloadIfChanged();
  EXPECT_TRUE(bad.changed);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.message.find("refused (the previous series stays)"), std::string::npos) << bad.message;
  EXPECT_EQ(source.At(UnixNsOfMjd(56370.0)).quality, EarthOrientationQuality::kPredicted);
}

TEST(EnvironmentConfigFile, TheEarthOrientationFileIsRelativeToTheSiteFileAndItsAgesChecked) {
  const auto loaded = ParseEnvironmentConfig(
      "site: {latitude_deg: 31.9, longitude_deg: 120.26}\n"
      "earth_orientation_file: {path: eop/finals2000A.all, warn_after_days: 20, degrade_after_days: 60}\n",
      "/etc/astrodeck/site.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.ErrorText();
  EXPECT_EQ(loaded.value.earth_orientation_file, "/etc/astrodeck/eop/finals2000A.all");
  EXPECT_DOUBLE_EQ(loaded.value.earth_orientation_age.warn_after_days, 20.0);
  EXPECT_DOUBLE_EQ(loaded.value.earth_orientation_age.degrade_after_days, 60.0);
  const auto absolute = ParseEnvironmentConfig(
      "site: {latitude_deg: 31.9, longitude_deg: 120.26}\nearth_orientation_file: {path: /var/lib/astrodeck/finals2000A.all}\n",
      "site.yaml");
  EXPECT_EQ(absolute.value.earth_orientation_file, "/var/lib/astrodeck/finals2000A.all");
  const auto bad = ParseEnvironmentConfig(
      "site: {latitude_deg: 31.9, longitude_deg: 120.26}\n"
      "earth_orientation_file: {path: f, warn_after_days: 50, degrade_after_days: 20, typo: 1}\n",
      "site.yaml");
  EXPECT_NE(bad.ErrorText().find("earth_orientation_file.degrade_after_days"), std::string::npos) << bad.ErrorText();
  EXPECT_NE(bad.ErrorText().find("typo"), std::string::npos) << bad.ErrorText();
}

}  // namespace
}  // namespace astrodeck::io
