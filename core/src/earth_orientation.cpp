#include "astrodeck/core/earth_orientation.hpp"

#include <cassert>
#include <cmath>
#include <algorithm>

#include "astrodeck/core/format.hpp"
#include "validation.hpp"

namespace astrodeck {

double MjdUtcFromUnixNs(std::int64_t unix_ns) {
  constexpr std::int64_t kNsPerDay = 86'400'000'000'000;
  const std::int64_t days = unix_ns >= 0 ? unix_ns / kNsPerDay : -((-unix_ns + kNsPerDay - 1) / kNsPerDay);
  const std::int64_t rest_ns = unix_ns - days * kNsPerDay;
  return 40587.0 + static_cast<double>(days) + static_cast<double>(rest_ns) / static_cast<double>(kNsPerDay);
}

ConfigIssues EarthOrientationAgeLimits::Validate() const {
  ConfigIssues issues;
  detail::CheckClosed(issues, "warn_after_days", warn_after_days, 0.0, 366.0, " days");
  detail::CheckClosed(issues, "degrade_after_days", degrade_after_days, 0.0, 366.0, " days");
  if (issues.empty() && degrade_after_days < warn_after_days) {
    issues.push_back({"degrade_after_days", FormatFixed(degrade_after_days, 1),
                      ">= warn_after_days (" + FormatFixed(warn_after_days, 1) + " days)"});
  }
  return issues;
}

const char* EarthOrientationQualityName(EarthOrientationQuality quality) {
  switch (quality) {
    case EarthOrientationQuality::kObserved: return "observed";
    case EarthOrientationQuality::kPredicted: return "predicted";
    case EarthOrientationQuality::kAging: return "aging prediction";
    case EarthOrientationQuality::kStale: return "stale prediction";
    case EarthOrientationQuality::kOutOfRange: return "out of range";
    case EarthOrientationQuality::kConfigured: return "configured";
  }
  return "?";
}

EarthOrientationSeries EarthOrientationSeries::Make(std::vector<EarthOrientationDay> days, std::string* why) {
  assert(why != nullptr);
  why->clear();
  EarthOrientationSeries series;
  if (days.empty()) {
    *why = "no days";
    return series;
  }
  for (std::size_t i = 0; i < days.size(); ++i) {
    const EarthOrientationDay& day = days[i];
    if (const ConfigIssues issues = day.values.Validate(); !issues.empty()) {
      *why = "MJD " + FormatFixed(day.mjd_utc, 2) + ": " + DescribeIssue(issues.front());
      return series;
    }
    if (i > 0 && std::fabs(day.mjd_utc - days[i - 1].mjd_utc - 1.0) > 1e-6) {
      *why = "MJD " + FormatFixed(day.mjd_utc, 2) + " does not follow MJD " + FormatFixed(days[i - 1].mjd_utc, 2) +
             " by one day";
      return series;
    }
  }
  series.last_observed_mjd_ = days.front().mjd_utc - 1.0;
  for (const EarthOrientationDay& day : days) {
    if (!day.predicted) series.last_observed_mjd_ = day.mjd_utc;
  }
  series.days_ = std::move(days);
  return series;
}

EarthOrientationLookup EarthOrientationSeries::At(double mjd_utc, const EarthOrientationAgeLimits& limits) const {
  EarthOrientationLookup out;
  if (days_.empty() || !(mjd_utc >= first_mjd()) || !(mjd_utc <= last_mjd())) {
    out.reason = days_.empty() ? "no Earth orientation series"
                               : "MJD " + FormatFixed(mjd_utc, 3) + " outside the series (MJD " + FormatFixed(first_mjd(), 0) +
                                     " to " + FormatFixed(last_mjd(), 0) + ")";
    return out;
  }
  const auto i = std::min(static_cast<std::size_t>(mjd_utc - first_mjd()), days_.size() - 1);
  const EarthOrientationDay& a = days_[i];
  const EarthOrientationDay& b = days_[std::min(i + 1, days_.size() - 1)];
  const double f = mjd_utc - a.mjd_utc;  // [0, 1]
  double dut1_b = b.values.dut1_s;
  // A leap second at the end of day a: UT1 - UTC jumps by +1 s (or -1 s) at 0h of day b.
  if (dut1_b - a.values.dut1_s > 0.5) dut1_b -= 1.0;
  if (dut1_b - a.values.dut1_s < -0.5) dut1_b += 1.0;
  out.values.xp_arcsec = a.values.xp_arcsec + f * (b.values.xp_arcsec - a.values.xp_arcsec);
  out.values.yp_arcsec = a.values.yp_arcsec + f * (b.values.yp_arcsec - a.values.yp_arcsec);
  out.values.dut1_s = a.values.dut1_s + f * (dut1_b - a.values.dut1_s);
  out.days_past_observed = mjd_utc - last_observed_mjd_;
  const std::string age = FormatFixed(out.days_past_observed, 1) + " days past the last observed day (MJD " +
                          FormatFixed(last_observed_mjd_, 0) + ")";
  if (out.days_past_observed <= 0.0) {
    out.quality = EarthOrientationQuality::kObserved;
  } else if (out.days_past_observed <= limits.warn_after_days) {
    out.quality = EarthOrientationQuality::kPredicted;
  } else if (out.days_past_observed <= limits.degrade_after_days) {
    out.quality = EarthOrientationQuality::kAging;
    out.reason = "Earth orientation predicted " + age + ", beyond " + FormatFixed(limits.warn_after_days, 0) +
                 " days: update the file";
  } else {
    out.quality = EarthOrientationQuality::kStale;
    out.reason = "Earth orientation stale: predicted " + age + ", beyond " + FormatFixed(limits.degrade_after_days, 0) +
                 " days";
  }
  return out;
}

}  // namespace astrodeck
