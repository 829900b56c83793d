#include "astrodeck/io/earth_orientation_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "csv_util.hpp"
#include "yaml_reader.hpp"

namespace astrodeck::io {
namespace {

using detail::CsvError;

// A fixed-width field, columns first..last (1-based, inclusive), without its blanks.
std::string Field(const std::string& line, std::size_t first, std::size_t last) {
  if (line.size() < first) return "";
  std::string text = line.substr(first - 1, last - first + 1);
  const auto begin = text.find_first_not_of(' ');
  if (begin == std::string::npos) return "";
  const auto end = text.find_last_not_of(' ');
  return text.substr(begin, end - begin + 1);
}

struct Column {
  std::size_t first, last;
  const char* name;
  const char* allowed;
};
constexpr Column kMjd{8, 15, "MJD (columns 8-15)", "a date as MJD, e.g. 56366.00"};
constexpr Column kPmFlag{17, 17, "polar motion flag (column 17)", "I or P"};
constexpr Column kXp{19, 27, "PM-x (columns 19-27)", "arcsec, |x| <= 1"};
constexpr Column kYp{38, 46, "PM-y (columns 38-46)", "arcsec, |y| <= 1"};
constexpr Column kUtFlag{58, 58, "UT1 flag (column 58)", "I or P"};
constexpr Column kDut1{59, 68, "UT1-UTC (columns 59-68)", "seconds, |UT1-UTC| < 0.9"};

}  // namespace

Loaded<EarthOrientationSeries> ReadFinals2000A(const std::string& path) {
  Loaded<EarthOrientationSeries> result;
  constexpr std::uintmax_t kMaxBytes = std::uintmax_t{16} << 20;
  std::string why;
  std::uintmax_t bytes = 0;
  if (!detail::RegularFileSize(path, &bytes, &why)) {
    result.errors.push_back(CsvError(path, 0, "", "", why, "a regular file"));
    return result;
  }
  if (bytes > kMaxBytes) {
    result.errors.push_back(CsvError(path, 0, "", std::to_string(bytes) + " bytes", "file too large",
                                     "at most " + std::to_string(kMaxBytes) + " bytes"));
    return result;
  }
  std::ifstream in(path);
  if (!in) {
    result.errors.push_back(CsvError(path, 0, "", "", std::string("cannot open: ") + std::strerror(errno), ""));
    return result;
  }
  std::vector<EarthOrientationDay> days;
  std::string line;
  int number = 0;
  bool ended = false;  // past the last day with values
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(' ') == std::string::npos) continue;
    auto error = [&](const Column& column, const std::string& value, const std::string& problem) {
      ConfigError e = CsvError(path, number, column.name, value.empty() ? "(blank)" : "\"" + value + "\"", problem,
                               column.allowed);
      e.column = static_cast<int>(column.first);
      result.errors.push_back(e);
    };
    const std::string mjd_text = Field(line, kMjd.first, kMjd.last);
    double mjd = 0.0;
    if (!detail::ParseDouble(mjd_text, &mjd) || mjd < 40000.0 || mjd > 100000.0 || mjd != static_cast<long>(mjd)) {
      error(kMjd, mjd_text, "not a whole-day MJD");
      continue;
    }
    const std::string dut1_text = Field(line, kDut1.first, kDut1.last);
    if (dut1_text.empty()) {
      ended = true;  // the file's future days: no values yet
      continue;
    }
    if (ended) {
      error(kDut1, dut1_text, "a value after days without values");
      continue;
    }
    EarthOrientationDay day;
    day.mjd_utc = mjd;
    const std::string pm_flag = Field(line, kPmFlag.first, kPmFlag.last);
    const std::string ut_flag = Field(line, kUtFlag.first, kUtFlag.last);
    bool ok = true;
    for (const auto& [flag, column] : {std::pair{pm_flag, kPmFlag}, std::pair{ut_flag, kUtFlag}}) {
      if (flag != "I" && flag != "P") {
        error(column, flag, "not a flag");
        ok = false;
      }
    }
    day.predicted = pm_flag == "P" || ut_flag == "P";
    const std::pair<const Column*, double*> values[] = {
        {&kXp, &day.values.xp_arcsec}, {&kYp, &day.values.yp_arcsec}, {&kDut1, &day.values.dut1_s}};
    for (const auto& [column, out] : values) {
      const std::string text = Field(line, column->first, column->last);
      if (!detail::ParseDouble(text, out)) {
        error(*column, text, "not a number");
        ok = false;
      }
    }
    if (!ok) continue;
    if (const ConfigIssues issues = day.values.Validate(); !issues.empty()) {
      const std::string& key = issues.front().key;
      const Column& column = key == "dut1_s" ? kDut1 : key == "xp_arcsec" ? kXp : kYp;
      error(column, issues.front().value, "out of range");
      continue;
    }
    if (!days.empty() && mjd != days.back().mjd_utc + 1.0) {
      error(kMjd, mjd_text, "not the day after the previous line's (MJD " + std::to_string(static_cast<long>(days.back().mjd_utc)) + ")");
      continue;
    }
    days.push_back(day);
  }
  if (!result.errors.empty()) return result;
  if (days.empty()) {
    result.errors.push_back(CsvError(path, 0, "", "", "no day with UT1-UTC values", "the IERS finals2000A format"));
    return result;
  }
  result.value = EarthOrientationSeries::Make(std::move(days), &why);
  if (!why.empty()) result.errors.push_back(CsvError(path, 0, "", "", why, ""));
  return result;
}

namespace {

std::int64_t ModificationTimeNs(const std::string& path) {
  std::error_code ec;
  const auto time = std::filesystem::last_write_time(path, ec);
  if (ec) return 0;
  return static_cast<std::int64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(time.time_since_epoch()).count());
}

}  // namespace

bool EarthOrientationSource::Open(const std::string& path, const EarthOrientationConfig& fallback,
                                  const EarthOrientationAgeLimits& limits, std::string* error) {
  path_ = path;
  origin_ = path;
  fallback_ = fallback;
  limits_ = limits;
  series_ = {};
  if (path.empty()) return true;
  mtime_ns_ = ModificationTimeNs(path);
  Loaded<EarthOrientationSeries> loaded = ReadFinals2000A(path);
  if (!loaded.ok()) {
    if (error != nullptr) *error = "Earth orientation file refused:\n" + loaded.ErrorText();
    return false;
  }
  series_ = std::move(loaded.value);
  return true;
}

bool EarthOrientationSource::UseServed(EarthOrientationSeries series, const std::string& origin) {
  if (has_file() || series.empty()) return false;
  series_ = std::move(series);
  origin_ = origin;
  return true;
}

std::string EarthOrientationSource::Summary() const {
  if (origin_.empty()) return "fixed values (no earth_orientation_file, none served)";
  if (series_.empty()) return origin_ + ": no series read";
  return origin_ + ": " + std::to_string(series_.size()) + " days, MJD " + std::to_string(static_cast<long>(series_.first_mjd())) +
         " to " + std::to_string(static_cast<long>(series_.last_mjd())) + ", observed to MJD " +
         std::to_string(static_cast<long>(series_.last_observed_mjd()));
}

EarthOrientationLookup EarthOrientationSource::At(std::int64_t utc_unix_ns) const {
  EarthOrientationLookup lookup;
  if (origin_.empty()) {
    lookup.quality = EarthOrientationQuality::kConfigured;
    lookup.values = fallback_;
    return lookup;
  }
  lookup = series_.At(MjdUtcFromUnixNs(utc_unix_ns), limits_);
  if (!lookup.usable()) {
    lookup.values = fallback_;
    lookup.reason = "Earth orientation: " + lookup.reason + " of " + origin_ + "; the configured values are used";
  }
  return lookup;
}

EarthOrientationSource::Reload EarthOrientationSource::ReloadIfChanged() {
  Reload reload;
  if (path_.empty()) return reload;
  const std::int64_t mtime = ModificationTimeNs(path_);
  if (mtime == mtime_ns_) return reload;
  mtime_ns_ = mtime;
  reload.changed = true;
  Loaded<EarthOrientationSeries> loaded = ReadFinals2000A(path_);
  if (!loaded.ok()) {
    reload.ok = false;
    reload.message = "Earth orientation file changed but was refused (the previous series stays): " + loaded.ErrorText();
    return reload;
  }
  series_ = std::move(loaded.value);
  reload.message = "Earth orientation reloaded: " + Summary();
  return reload;
}

}  // namespace astrodeck::io
