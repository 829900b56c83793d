// Earth orientation series: interpolation by date, the leap-second jump of UT1 - UTC, and the
// age of a prediction (warn, then degrade).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "astrodeck/core/earth_orientation.hpp"

namespace astrodeck {
namespace {

std::vector<EarthOrientationDay> Days(double first_mjd, int count, int observed, double dut1_per_day = -0.0005) {
  std::vector<EarthOrientationDay> days;
  for (int k = 0; k < count; ++k) {
    EarthOrientationDay day;
    day.mjd_utc = first_mjd + k;
    day.values = {0.2 + dut1_per_day * k, 0.04 + 0.001 * k, 0.35 - 0.002 * k};
    day.predicted = k >= observed;
    days.push_back(day);
  }
  return days;
}

TEST(EarthOrientationSeries, InterpolatesLinearlyBetweenDays) {
  std::string why;
  const EarthOrientationSeries series = EarthOrientationSeries::Make(Days(56361, 10, 10), &why);
  ASSERT_TRUE(why.empty()) << why;
  const EarthOrientationLookup at_day = series.At(56363.0, {});
  EXPECT_EQ(at_day.quality, EarthOrientationQuality::kObserved);
  EXPECT_DOUBLE_EQ(at_day.values.dut1_s, 0.2 - 0.001);
  const EarthOrientationLookup quarter = series.At(56363.25, {});
  EXPECT_NEAR(quarter.values.dut1_s, 0.2 - 0.0005 * 2.25, 1e-12);
  EXPECT_NEAR(quarter.values.xp_arcsec, 0.04 + 0.001 * 2.25, 1e-12);
  EXPECT_NEAR(quarter.values.yp_arcsec, 0.35 - 0.002 * 2.25, 1e-12);
  EXPECT_TRUE(quarter.reason.empty());
  // The last day itself is inside; a moment later is not.
  EXPECT_TRUE(series.At(56370.0, {}).usable());
  const EarthOrientationLookup after = series.At(56370.01, {});
  EXPECT_EQ(after.quality, EarthOrientationQuality::kOutOfRange);
  EXPECT_NE(after.reason.find("outside the series"), std::string::npos) << after.reason;
  EXPECT_FALSE(series.At(56360.99, {}).usable());
}

TEST(EarthOrientationSeries, UT1MinusUtcIsContinuousThroughTheDayOfALeapSecond) {
  // 2012-06-30 (MJD 56108) ended with a leap second: UT1 - UTC is -0.4094 s at its start and
  // +0.5908 s at the next day's (it grew 0.2 ms a day).
  std::vector<EarthOrientationDay> days = Days(56107, 3, 3, 0.0002);
  days[0].values.dut1_s = -0.4096;
  days[1].values.dut1_s = -0.4094;
  days[2].values.dut1_s = 0.5908;
  std::string why;
  const EarthOrientationSeries series = EarthOrientationSeries::Make(days, &why);
  ASSERT_TRUE(why.empty()) << why;
  EXPECT_NEAR(series.At(56108.5, {}).values.dut1_s, -0.4093, 1e-12);  // not +0.09
  EXPECT_NEAR(series.At(56109.0, {}).values.dut1_s, 0.5908, 1e-12);
}

TEST(EarthOrientationSeries, APredictionWarnsThenDegradesWithItsAge) {
  std::string why;
  // 200 days, the first 10 observed (the last observed day is MJD 56009).
  const EarthOrientationSeries series = EarthOrientationSeries::Make(Days(56000, 200, 10, 0.0), &why);
  ASSERT_TRUE(why.empty()) << why;
  EXPECT_DOUBLE_EQ(series.last_observed_mjd(), 56009.0);
  const EarthOrientationAgeLimits limits{30.0, 90.0};
  EXPECT_EQ(series.At(56009.0, limits).quality, EarthOrientationQuality::kObserved);
  const EarthOrientationLookup week = series.At(56016.0, limits);
  EXPECT_EQ(week.quality, EarthOrientationQuality::kPredicted);
  EXPECT_DOUBLE_EQ(week.days_past_observed, 7.0);
  const EarthOrientationLookup aging = series.At(56049.5, limits);
  EXPECT_EQ(aging.quality, EarthOrientationQuality::kAging);
  EXPECT_NE(aging.reason.find("40.5 days past the last observed day (MJD 56009)"), std::string::npos) << aging.reason;
  const EarthOrientationLookup stale = series.At(56100.0, limits);
  EXPECT_EQ(stale.quality, EarthOrientationQuality::kStale);
  EXPECT_TRUE(stale.usable());
  EXPECT_NE(stale.reason.find("stale"), std::string::npos) << stale.reason;
}

TEST(EarthOrientationSeries, GapsAndBadValuesAreRefusedWithTheDay) {
  std::string why;
  std::vector<EarthOrientationDay> gap = Days(56000, 5, 5);
  gap.erase(gap.begin() + 2);
  EXPECT_TRUE(EarthOrientationSeries::Make(gap, &why).empty());
  EXPECT_NE(why.find("MJD 56003.00 does not follow MJD 56001.00"), std::string::npos) << why;
  std::vector<EarthOrientationDay> bad = Days(56000, 5, 5);
  bad[3].values.dut1_s = 1.2;
  EXPECT_TRUE(EarthOrientationSeries::Make(bad, &why).empty());
  EXPECT_NE(why.find("MJD 56003.00: dut1_s"), std::string::npos) << why;
  EXPECT_TRUE(EarthOrientationSeries::Make({}, &why).empty());
  EXPECT_FALSE((EarthOrientationAgeLimits{50.0, 20.0}.Validate().empty()));
  EXPECT_TRUE(EarthOrientationAgeLimits{}.Validate().empty());
}

TEST(EarthOrientationTime, MjdOfPosixInstants) {
  EXPECT_DOUBLE_EQ(MjdUtcFromUnixNs(0), 40587.0);
  // 2013-03-15T12:00:00Z
  EXPECT_DOUBLE_EQ(MjdUtcFromUnixNs(1363348800LL * 1'000'000'000LL), 56366.5);
  EXPECT_DOUBLE_EQ(MjdUtcFromUnixNs(-86'400LL * 1'000'000'000LL / 2), 40586.5);
}

}  // namespace
}  // namespace astrodeck
