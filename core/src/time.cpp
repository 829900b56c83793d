#include "astrodeck/core/time.hpp"

#include <erfa.h>

#include <cmath>
#include <cstdio>
#include <cctype>

namespace astrodeck {
namespace {

constexpr std::int64_t kMjdOfUnixEpoch = 40587;  // 1970-01-01

// Days since 1970-01-01 (proleptic Gregorian) through ERFA's calendar conversions.
std::int64_t DaysFromCivil(int y, int m, int d) {
  double djm0 = 0.0, mjd = 0.0;
  eraCal2jd(y, m, d, &djm0, &mjd);
  return static_cast<std::int64_t>(mjd) - kMjdOfUnixEpoch;
}

void CivilFromDays(std::int64_t days, int* y, int* m, int* d) {
  double fraction = 0.0;
  eraJd2cal(2400000.5, static_cast<double>(days + kMjdOfUnixEpoch), y, m, d, &fraction);
}

}  // namespace

TimeStatus ToErfaUtc(const UtcTime& utc, ErfaUtc* out) {
  const int status = eraDtf2d("UTC", utc.year, utc.month, utc.day, utc.hour, utc.minute,
                              utc.second, &out->utc1, &out->utc2);
  // +2 (time past the end of the day: second 60 outside a leap second) and negative
  // statuses are errors; +1 is ERFA's "dubious year" warning.
  if (status < 0 || status >= 2) return TimeStatus::kInvalid;
  return status == 1 ? TimeStatus::kDubiousYear : TimeStatus::kOk;
}

namespace {

// Reads exactly `width` digits at text[*pos].
bool ReadDigits(const std::string& text, std::size_t* pos, int width, int* out) {
  int value = 0;
  for (int i = 0; i < width; ++i, ++*pos) {
    if (*pos >= text.size() || !std::isdigit(static_cast<unsigned char>(text[*pos]))) return false;
    value = value * 10 + (text[*pos] - '0');
  }
  *out = value;
  return true;
}

bool Expect(const std::string& text, std::size_t* pos, char c) {
  if (*pos >= text.size() || text[*pos] != c) return false;
  ++*pos;
  return true;
}

// YYYY-MM-DDTHH:MM:SS[.f{1,9}]Z, nothing else.
bool ParseFields(const std::string& text, UtcTime* utc) {
  std::size_t pos = 0;
  int whole_seconds = 0;
  if (!ReadDigits(text, &pos, 4, &utc->year) || !Expect(text, &pos, '-') ||
      !ReadDigits(text, &pos, 2, &utc->month) || !Expect(text, &pos, '-') ||
      !ReadDigits(text, &pos, 2, &utc->day) || !Expect(text, &pos, 'T') ||
      !ReadDigits(text, &pos, 2, &utc->hour) || !Expect(text, &pos, ':') ||
      !ReadDigits(text, &pos, 2, &utc->minute) || !Expect(text, &pos, ':') ||
      !ReadDigits(text, &pos, 2, &whole_seconds)) {
    return false;
  }
  double fraction = 0.0;
  if (pos < text.size() && text[pos] == '.') {
    ++pos;
    double scale = 0.1;
    int digits = 0;
    while (pos < text.size() && std::isdigit(static_cast<unsigned char>(text[pos])) && digits < 9) {
      fraction += scale * (text[pos] - '0');
      scale *= 0.1;
      ++pos;
      ++digits;
    }
    if (digits == 0) return false;
  }
  utc->second = whole_seconds + fraction;
  return Expect(text, &pos, 'Z') && pos == text.size();
}

}  // namespace

UtcParseResult ParseIso8601Utc(const std::string& text) {
  UtcParseResult result;
  if (!ParseFields(text, &result.utc)) {
    result.error = "'" + text + "' is not an ISO 8601 UTC time like 2013-03-15T13:00:00.000Z";
    return result;
  }
  const UtcTime& utc = result.utc;
  if (utc.month < 1 || utc.month > 12 || utc.day < 1 || utc.day > 31 || utc.hour > 23 ||
      utc.minute > 59 || utc.second >= 61.0) {
    result.error = "'" + text + "' has a field out of range";
    return result;
  }
  ErfaUtc erfa;
  result.status = ToErfaUtc(utc, &erfa);
  if (result.status == TimeStatus::kInvalid) {
    result.error = "'" + text + "' is not a valid UTC instant (bad day, or second 60 outside a leap second)";
  }
  return result;
}

std::string FormatIso8601Utc(const UtcTime& utc, int decimals) {
  decimals = decimals < 0 ? 0 : (decimals > 9 ? 9 : decimals);
  char second[32];
  std::snprintf(second, sizeof second, "%0*.*f", decimals > 0 ? decimals + 3 : 2, decimals,
                utc.second);
  char out[64];
  std::snprintf(out, sizeof out, "%04d-%02d-%02dT%02d:%02d:%sZ", utc.year, utc.month, utc.day,
                utc.hour, utc.minute, second);
  return out;
}

std::int64_t UnixNsFromUtc(const UtcTime& utc) {
  const std::int64_t days = DaysFromCivil(utc.year, utc.month, utc.day);
  const std::int64_t whole_seconds = days * 86400 + utc.hour * 3600 + utc.minute * 60;
  return whole_seconds * 1000000000LL + std::llround(utc.second * 1e9);
}

UtcTime UtcFromUnixNs(std::int64_t unix_ns) {
  std::int64_t seconds = unix_ns / 1000000000LL;
  std::int64_t ns = unix_ns % 1000000000LL;
  if (ns < 0) {
    ns += 1000000000LL;
    seconds -= 1;
  }
  std::int64_t days = seconds / 86400;
  std::int64_t in_day = seconds % 86400;
  if (in_day < 0) {
    in_day += 86400;
    days -= 1;
  }
  UtcTime utc;
  CivilFromDays(days, &utc.year, &utc.month, &utc.day);
  utc.hour = static_cast<int>(in_day / 3600);
  utc.minute = static_cast<int>((in_day % 3600) / 60);
  utc.second = static_cast<double>(in_day % 60) + static_cast<double>(ns) * 1e-9;
  return utc;
}

double SecondsBetween(std::int64_t earlier_unix_ns, std::int64_t later_unix_ns) {
  return static_cast<double>(later_unix_ns - earlier_unix_ns) * 1e-9;
}

double SecondsBetween(const UtcTime& earlier, const UtcTime& later) {
  return SecondsBetween(UnixNsFromUtc(earlier), UnixNsFromUtc(later));
}

}  // namespace astrodeck
