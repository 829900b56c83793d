#include "astrodeck/io/rate_file.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "astrodeck/core/format.hpp"
#include "astrodeck/core/time.hpp"
#include "astrodeck/io/atomic_file.hpp"
#include "csv_util.hpp"

namespace astrodeck::io {
namespace {

using detail::CsvError;
using detail::ParseDouble;

constexpr const char* kHeader = "utc,omega_x_deg_s,omega_y_deg_s,omega_z_deg_s,sigma_deg_s";
constexpr double kMaxRateDegS = 100.0;  // a ship turns far slower; anything beyond is a unit error

}  // namespace

Loaded<std::vector<AngularRateSample>> ReadRateFile(const std::string& path) {
  Loaded<std::vector<AngularRateSample>> result;
  std::ifstream in(path);
  if (!in) {
    result.errors.push_back(CsvError(path, 0, "", "", std::string("cannot open: ") + std::strerror(errno), ""));
    return result;
  }
  std::string line;
  int number = 0;
  const char* const columns[] = {"omega_x_deg_s", "omega_y_deg_s", "omega_z_deg_s", "sigma_deg_s"};
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1) {
      if (line != kHeader) {
        result.errors.push_back(CsvError(path, 1, "header", "\"" + line + "\"", "unexpected header", kHeader));
        return result;
      }
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string> cells = detail::SplitCsvLine(line);
    if (cells.size() != 5) {
      result.errors.push_back(CsvError(path, number, "", std::to_string(cells.size()) + " columns", "wrong number of columns", "5"));
      continue;
    }
    const UtcParseResult utc = ParseIso8601Utc(cells[0]);
    if (utc.status == TimeStatus::kInvalid) {
      result.errors.push_back(CsvError(path, number, "utc", cells[0], "not a UTC time", "ISO 8601 like 2024-11-20T14:00:00.010Z"));
      continue;
    }
    double values[4];
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k) {
      const double limit = k < 3 ? kMaxRateDegS : 10.0;
      if (!ParseDouble(cells[static_cast<std::size_t>(k + 1)], &values[k]) || !std::isfinite(values[k]) ||
          std::fabs(values[k]) > limit || (k == 3 && !(values[k] > 0.0))) {
        result.errors.push_back(CsvError(path, number, columns[k], cells[static_cast<std::size_t>(k + 1)], "out of range",
                                         k < 3 ? "[-100, 100] deg/s" : "(0, 10] deg/s"));
        ok = false;
      }
    }
    if (!ok) continue;
    AngularRateSample sample;
    sample.utc_unix_ns = UnixNsFromUtc(utc.utc);
    if (!result.value.empty() && sample.utc_unix_ns <= result.value.back().utc_unix_ns) {
      result.errors.push_back(CsvError(path, number, "utc", cells[0], "not after the previous row", "rows in time order"));
      continue;
    }
    sample.omega_deck = Vec3(values[0], values[1], values[2]) * kDegToRad;
    sample.covariance_deck = std::pow(values[3] * kDegToRad, 2) * Mat3::Identity();
    result.value.push_back(sample);
  }
  return result;
}

bool WriteRateFile(const std::string& path, const std::vector<AngularRateSample>& samples, std::string* error) {
  std::ostringstream csv;
  csv << kHeader << "\n";
  for (const AngularRateSample& s : samples) {
    csv << FormatIso8601Utc(UtcFromUnixNs(s.utc_unix_ns), 3) << "," << FormatSignificant(s.omega_deck.x() * kRadToDeg, 12) << ","
        << FormatSignificant(s.omega_deck.y() * kRadToDeg, 12) << "," << FormatSignificant(s.omega_deck.z() * kRadToDeg, 12) << ","
        << FormatSignificant(std::sqrt(s.covariance_deck(0, 0)) * kRadToDeg, 6) << "\n";
  }
  return WriteFileAtomic(path, csv.str(), error);
}

}  // namespace astrodeck::io
