// Earth orientation over time: the IERS daily series of polar motion and UT1 - UTC (the
// finals2000A file: observed values, then Bulletin A predictions a year ahead), looked up at
// a UTC instant by linear interpolation between the days around it.
//
// Units and conventions: xp, yp in arcsec (the CIP in the ITRS, IERS sign convention), UT1 -
// UTC in seconds, dates as MJD in UTC (days since 1858-11-17T00:00Z; a POSIX day count, so a
// leap second moves nothing here by more than 1/86400 day). UT1 - UTC jumps by 1 s across a
// leap second: the day after one is taken back by that second before interpolating, so the
// value inside the day of the leap second is the continuous one.
//
// Why it matters: UT1 - UTC turns every star about the Earth's axis, 15"/s: 0.1 s is 1.5" of
// heading. Bulletin A predicts UT1 - UTC to ~1 ms a week ahead and ~10 ms after three
// months, so the age of the prediction (days past the last observed value) is what a
// service watches: it warns, then degrades, beyond configurable ages.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "astrodeck/core/config.hpp"

namespace astrodeck {

// MJD (UTC) of a POSIX instant: 40587 is 1970-01-01.
double MjdUtcFromUnixNs(std::int64_t unix_ns);

// One day of the series, at 0h UTC.
struct EarthOrientationDay {
  double mjd_utc = 0.0;               // whole days
  EarthOrientationConfig values;      // xp, yp, UT1 - UTC
  bool predicted = false;             // Bulletin A prediction (flag P), not an observed value
};

// How old a prediction may get before a service warns, then degrades (days past the last
// observed day). Defaults: a week's file still warns nowhere near; three months of
// prediction (~10 ms of UT1, 0.15") degrade.
struct EarthOrientationAgeLimits {
  double warn_after_days = 30.0;
  double degrade_after_days = 90.0;
  ConfigIssues Validate() const;
};

enum class EarthOrientationQuality {
  kObserved,    // inside the observed days
  kPredicted,   // a prediction younger than warn_after_days
  kAging,       // a prediction older than warn_after_days: usable, warn
  kStale,       // a prediction older than degrade_after_days: usable, degraded
  kOutOfRange,  // before the first or after the last day of the series: no values
  kConfigured,  // no series: fixed configured values (EarthOrientationSource without a file)
};
const char* EarthOrientationQualityName(EarthOrientationQuality quality);

struct EarthOrientationLookup {
  EarthOrientationQuality quality = EarthOrientationQuality::kOutOfRange;
  EarthOrientationConfig values;   // valid unless kOutOfRange
  double days_past_observed = 0.0;  // the instant minus the last observed day, days (< 0 inside them)
  std::string reason;               // for a log line or a status: empty when kObserved or kPredicted
  bool usable() const { return quality != EarthOrientationQuality::kOutOfRange; }
  // A service degrades its output on it (a stale prediction, or no day of the series).
  bool degrades() const {
    return quality == EarthOrientationQuality::kStale || quality == EarthOrientationQuality::kOutOfRange;
  }
};

// A checked series: consecutive days, increasing. Build it with Make (the file reader does).
class EarthOrientationSeries {
 public:
  EarthOrientationSeries() = default;
  // Empty `why` and the series, or why not (days not consecutive, values out of range).
  static EarthOrientationSeries Make(std::vector<EarthOrientationDay> days, std::string* why);

  bool empty() const { return days_.empty(); }
  std::size_t size() const { return days_.size(); }
  double first_mjd() const { return days_.front().mjd_utc; }
  double last_mjd() const { return days_.back().mjd_utc; }
  // The last observed day; first_mjd() - 1 when every day is a prediction.
  double last_observed_mjd() const { return last_observed_mjd_; }
  const std::vector<EarthOrientationDay>& days() const { return days_; }

  EarthOrientationLookup At(double mjd_utc, const EarthOrientationAgeLimits& limits) const;

 private:
  std::vector<EarthOrientationDay> days_;
  double last_observed_mjd_ = 0.0;
};

}  // namespace astrodeck
