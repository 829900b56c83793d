#include <gtest/gtest.h>

#include "astrodeck/core/time.hpp"

namespace astrodeck {
namespace {

TEST(Iso8601Utc, ParsesThePaperInstant) {
  const UtcParseResult parsed = ParseIso8601Utc("2013-03-15T13:00:00.100Z");
  ASSERT_EQ(parsed.status, TimeStatus::kOk) << parsed.error;
  EXPECT_EQ(parsed.utc.year, 2013);
  EXPECT_EQ(parsed.utc.month, 3);
  EXPECT_EQ(parsed.utc.day, 15);
  EXPECT_EQ(parsed.utc.hour, 13);
  EXPECT_DOUBLE_EQ(parsed.utc.second, 0.1);
  EXPECT_EQ(FormatIso8601Utc(parsed.utc), "2013-03-15T13:00:00.100Z");
}

TEST(Iso8601Utc, RejectsMalformedTextWithTheText) {
  for (const char* bad : {"2013-03-15 13:00:00Z", "2013-03-15T13:00:00", "2013-3-15T13:00:00Z",
                          "2013-02-30T00:00:00Z", "2013-03-15T24:00:00Z", "yesterday"}) {
    const UtcParseResult parsed = ParseIso8601Utc(bad);
    EXPECT_EQ(parsed.status, TimeStatus::kInvalid) << bad;
    EXPECT_NE(parsed.error.find(bad), std::string::npos) << parsed.error;
  }
}

TEST(Iso8601Utc, AcceptsSecond60OnlyInARealLeapSecond) {
  EXPECT_EQ(ParseIso8601Utc("2016-12-31T23:59:60.500Z").status, TimeStatus::kOk);
  EXPECT_EQ(ParseIso8601Utc("2016-12-30T23:59:60.500Z").status, TimeStatus::kInvalid);
}

TEST(Iso8601Utc, YearsPastTheLeapSecondTableAreAWarningNotAnError) {
  const UtcParseResult parsed = ParseIso8601Utc("2031-06-01T00:00:00Z");
  EXPECT_EQ(parsed.status, TimeStatus::kDubiousYear);
}

TEST(UnixNs, RoundTripsAndKnowsTheEpoch) {
  EXPECT_EQ(UnixNsFromUtc(UtcTime{1970, 1, 1, 0, 0, 0.0}), 0);
  // 2013-03-15T13:00:00Z = 1363352400 s (POSIX).
  EXPECT_EQ(UnixNsFromUtc(UtcTime{2013, 3, 15, 13, 0, 0.25}), 1363352400250000000LL);
  const UtcTime back = UtcFromUnixNs(1363352400250000000LL);
  EXPECT_EQ(FormatIso8601Utc(back, 3), "2013-03-15T13:00:00.250Z");
  EXPECT_EQ(FormatIso8601Utc(UtcFromUnixNs(-1), 9), "1969-12-31T23:59:59.999999999Z");
}

TEST(UnixTime, SecondsBetweenResolvesOneNanosecondAtPresentDayTimes) {
  // Converting each ~1.7e18 ns timestamp to double first would give 0 or 256 ns here.
  const std::int64_t earlier = 1'700'000'000'000'000'000LL;
  EXPECT_DOUBLE_EQ(SecondsBetween(earlier, earlier + 1), 1e-9);
  EXPECT_DOUBLE_EQ(SecondsBetween(earlier, earlier - 2'500'000'000LL), -2.5);
}

TEST(UnixTime, SecondsBetweenUtcTimesCountsAcrossMidnight) {
  const UtcTime before{2013, 3, 15, 23, 59, 59.75};
  const UtcTime after{2013, 3, 16, 0, 0, 0.25};
  EXPECT_NEAR(SecondsBetween(before, after), 0.5, 1e-9);
  EXPECT_NEAR(SecondsBetween(after, before), -0.5, 1e-9);
}

}  // namespace
}  // namespace astrodeck
