// UTC instants. Calendar UTC (with leap seconds: second may be 60.x inside a leap second)
// is what ERFA takes; the wire uses utc_unix_ns (POSIX count, leap seconds not counted).
#pragma once

#include <cstdint>
#include <string>

namespace astrodeck {

struct UtcTime {
  int year = 2000;
  int month = 1;
  int day = 1;
  int hour = 0;
  int minute = 0;
  double second = 0.0;  // [0, 61)
};

enum class TimeStatus {
  kOk,
  kDubiousYear,  // ERFA status +1: outside the leap-second table's trusted span (a warning)
  kInvalid,
};

struct UtcParseResult {
  TimeStatus status = TimeStatus::kInvalid;
  UtcTime utc;
  std::string error;  // why kInvalid
};

// Strict ISO 8601 in UTC: YYYY-MM-DDTHH:MM:SS[.fraction]Z (the Z is required). Validates
// the calendar day and allows second 60 only in a real leap second.
UtcParseResult ParseIso8601Utc(const std::string& text);
// "2013-03-15T13:00:00.100Z" with `decimals` fractional digits (0..9).
std::string FormatIso8601Utc(const UtcTime& utc, int decimals = 3);

// ERFA two-part quasi Julian date, UTC scale (see eraDtf2d).
struct ErfaUtc {
  double utc1 = 0.0;
  double utc2 = 0.0;
};
TimeStatus ToErfaUtc(const UtcTime& utc, ErfaUtc* out);

// POSIX conversions; a leap second (60.x) maps onto the next second's start.
std::int64_t UnixNsFromUtc(const UtcTime& utc);
UtcTime UtcFromUnixNs(std::int64_t unix_ns);

// (later - earlier) in seconds. The difference is taken in integer nanoseconds first:
// converting each ~1.7e18 ns value to double would lose ~256 ns each. Accurate to 1 ns for
// spans below ~104 days (2^53 ns).
double SecondsBetween(std::int64_t earlier_unix_ns, std::int64_t later_unix_ns);
double SecondsBetween(const UtcTime& earlier, const UtcTime& later);

}  // namespace astrodeck
