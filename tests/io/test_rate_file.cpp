// rates.csv (io/rate_file.hpp): round trip, and bad rows named by file, line and column.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "astrodeck/core/time.hpp"
#include "astrodeck/io/rate_file.hpp"

namespace astrodeck::io {
namespace {

using ::testing::HasSubstr;

std::string TempFile(const std::string& name) {
  return ::testing::TempDir() + "astrodeck_rates_" + name + "_" + std::to_string(::getpid()) + ".csv";
}

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = TempFile(name);
  std::ofstream(path) << text;
  return path;
}

TEST(RateFile, RoundTripsTheRatesAndTheirSigma) {
  std::vector<AngularRateSample> samples(2);
  samples[0].utc_unix_ns = UnixNsFromUtc(ParseIso8601Utc("2024-11-20T14:00:00.000Z").utc);
  samples[0].omega_deck = Vec3(0.01, -0.002, 0.05);  // rad/s
  samples[0].covariance_deck = std::pow(1.2 * kArcsecToRad, 2) * Mat3::Identity();
  samples[1] = samples[0];
  samples[1].utc_unix_ns += 10'000'000;
  const std::string path = TempFile("round");
  std::string error;
  ASSERT_TRUE(WriteRateFile(path, samples, &error)) << error;
  const Loaded<std::vector<AngularRateSample>> read = ReadRateFile(path);
  ASSERT_TRUE(read.ok()) << read.ErrorText();
  ASSERT_EQ(read.value.size(), 2u);
  EXPECT_EQ(read.value[1].utc_unix_ns, samples[1].utc_unix_ns);
  EXPECT_NEAR((read.value[0].omega_deck - samples[0].omega_deck).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::sqrt(read.value[0].covariance_deck(2, 2)) / kArcsecToRad, 1.2, 1e-4);
}

TEST(RateFile, BadRowsAreNamedWithLineColumnAndRange) {
  const std::string path = Write("bad",
                                 "utc,omega_x_deg_s,omega_y_deg_s,omega_z_deg_s,sigma_deg_s\n"
                                 "2024-11-20T14:00:00.000Z,0.1,0.2,0.3,0.001\n"
                                 "2024-11-20T14:00:00.010Z,0.1,abc,0.3,0.001\n"
                                 "2024-11-20T14:00:00.020Z,0.1,0.2,0.3,0\n"
                                 "2024-11-20T13:59:59.990Z,0.1,0.2,0.3,0.001\n"
                                 "2024-11-20T14:00:00.030Z,0.1,0.2\n");
  const Loaded<std::vector<AngularRateSample>> read = ReadRateFile(path);
  ASSERT_FALSE(read.ok());
  const std::string text = read.ErrorText();
  EXPECT_THAT(text, HasSubstr(path + ":3"));
  EXPECT_THAT(text, HasSubstr("omega_y_deg_s"));
  EXPECT_THAT(text, HasSubstr(path + ":4"));
  EXPECT_THAT(text, HasSubstr("(0, 10] deg/s"));
  EXPECT_THAT(text, HasSubstr("rows in time order"));
  EXPECT_THAT(text, HasSubstr("wrong number of columns"));
}

TEST(RateFile, AWrongHeaderIsRefused) {
  const Loaded<std::vector<AngularRateSample>> read = ReadRateFile(Write("header", "utc,wx,wy,wz\n"));
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(read.ErrorText(), HasSubstr("unexpected header"));
}

}  // namespace
}  // namespace astrodeck::io
