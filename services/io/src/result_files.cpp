#include "astrodeck/io/result_files.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "astrodeck/core/format.hpp"
#include "csv_util.hpp"
#include "yaml_reader.hpp"

namespace astrodeck::io {
namespace {

using detail::CsvError;
using detail::ParseDouble;

constexpr std::uintmax_t kMaxResultBytes = std::uintmax_t{256} << 20;  // ~ a million rows

// A CSV line split into cells, "..." quoting as the tools write it (CsvField: "" inside).
std::vector<std::string> SplitQuoted(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cells.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

// A table read by column name. Cells are fetched with the row's line for messages.
class Table {
 public:
  Table(const std::string& path, const std::vector<std::string>& required, std::vector<ConfigError>* errors)
      : path_(path), errors_(errors) {
    std::uintmax_t bytes = 0;
    std::string why;
    if (!detail::RegularFileSize(path, &bytes, &why)) {
      errors->push_back(CsvError(path, 0, "", "", why, ""));
      return;
    }
    if (bytes > kMaxResultBytes) {
      errors->push_back(CsvError(path, 0, "", std::to_string(bytes) + " bytes", "file too large", "at most 256 MiB"));
      return;
    }
    std::ifstream in(path);
    std::string line;
    if (!std::getline(in, line)) {
      errors->push_back(CsvError(path, 1, "header", "", "empty file", ""));
      return;
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> header = SplitQuoted(line);
    for (std::size_t i = 0; i < header.size(); ++i) columns_[header[i]] = i;
    std::string all;
    for (const std::string& name : required) all += (all.empty() ? "" : ",") + name;
    for (const std::string& name : required) {
      if (columns_.count(name) == 0) {
        errors->push_back(CsvError(path, 1, "header", line, "missing column " + name, "columns " + all));
      }
    }
    if (!errors->empty()) return;
    int number = 1;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) continue;
      rows_.push_back({number, SplitQuoted(line)});
    }
  }

  bool Has(const std::string& column) const { return columns_.count(column) != 0; }
  std::size_t size() const { return rows_.size(); }
  int line(std::size_t row) const { return rows_[row].first; }

  std::string Text(std::size_t row, const std::string& column) const {
    const auto found = columns_.find(column);
    if (found == columns_.end() || found->second >= rows_[row].second.size()) return "";
    return rows_[row].second[found->second];
  }
  // A number; nullopt for an empty cell when `optional`, else an error.
  std::optional<double> Number(std::size_t row, const std::string& column, bool optional = false) const {
    const std::string text = Text(row, column);
    if (text.empty() && optional) return std::nullopt;
    double value = 0.0;
    if (!ParseDouble(text, &value)) {
      errors_->push_back(CsvError(path_, line(row), column, text, "not a number", "a finite decimal number"));
      return std::nullopt;
    }
    return value;
  }
  UtcTime Utc(std::size_t row, const std::string& column) const {
    const std::string text = Text(row, column);
    const UtcParseResult parsed = ParseIso8601Utc(text);
    if (parsed.status == TimeStatus::kInvalid) {
      errors_->push_back(CsvError(path_, line(row), column, text, "not a UTC time", "ISO 8601, e.g. 2013-03-15T13:00:00.000Z"));
    }
    return parsed.utc;
  }
  bool Flag(std::size_t row, const std::string& column) const {
    const std::string text = Text(row, column);
    if (text != "true" && text != "false") {
      errors_->push_back(CsvError(path_, line(row), column, text, "not a flag", "true or false"));
    }
    return text == "true";
  }

 private:
  std::string path_;
  std::vector<ConfigError>* errors_;
  std::map<std::string, std::size_t> columns_;
  std::vector<std::pair<int, std::vector<std::string>>> rows_;
};

std::optional<ShipAttitudeAngles> ShipAngles(const Table& table, std::size_t row, const std::string& prefix) {
  const auto heading = table.Number(row, prefix + "heading_deg", true);
  const auto pitch = table.Number(row, prefix + "pitch_deg", true);
  const auto roll = table.Number(row, prefix + "roll_deg", true);
  if (!heading || !pitch || !roll) return std::nullopt;
  ShipAttitudeAngles angles;
  angles.heading_rad = *heading * kDegToRad;
  angles.pitch_rad = *pitch * kDegToRad;
  angles.roll_rad = *roll * kDegToRad;
  return angles;
}

int Count(const Table& table, std::size_t row, const std::string& column) {
  const auto value = table.Number(row, column);
  return value ? static_cast<int>(*value) : 0;
}

}  // namespace

std::string FormatCalibrationFramesCsv(const CalibrationResult& result) {
  std::ostringstream csv;
  csv << "label,utc,stars,residual_rms_arcsec,azimuth_deg,elevation_deg,roll_deg,deviation_arcsec,accepted,reason\n";
  for (const CalibrationFrameReport& f : result.frames) {
    const bool solved = f.stars > 0;
    std::string reason = f.reason;
    for (char& c : reason) c = (c == '"' || c == '\n') ? '\'' : c;
    csv << f.label << "," << FormatIso8601Utc(f.utc, 3) << "," << f.stars << ","
        << (solved ? FormatFixed(f.residual_rms_arcsec, 3) : "") << ","
        << (solved ? FormatFixed(f.angles.azimuth_rad * kRadToDeg, 9) : "") << ","
        << (solved ? FormatFixed(f.angles.elevation_rad * kRadToDeg, 9) : "") << ","
        << (solved ? FormatFixed(WrapPi(f.angles.roll_rad) * kRadToDeg, 9) : "") << ","
        << (solved ? FormatFixed(f.deviation_arcsec, 3) : "") << "," << (f.accepted ? "true" : "false") << ",\""
        << reason << "\"\n";
  }
  return csv.str();
}

Loaded<std::vector<CalibrationFrameRow>> ReadCalibrationFramesCsv(const std::string& path) {
  Loaded<std::vector<CalibrationFrameRow>> loaded;
  const Table table(path, {"label", "utc", "stars", "residual_rms_arcsec", "azimuth_deg", "elevation_deg", "roll_deg",
                           "accepted", "reason"},
                    &loaded.errors);
  for (std::size_t r = 0; r < table.size() && loaded.errors.empty(); ++r) {
    CalibrationFrameRow row;
    row.label = table.Text(r, "label");
    row.utc = table.Utc(r, "utc");
    row.stars = Count(table, r, "stars");
    row.residual_rms_arcsec = table.Number(r, "residual_rms_arcsec", true).value_or(0.0);
    const auto a = table.Number(r, "azimuth_deg", true);
    const auto e = table.Number(r, "elevation_deg", true);
    const auto g = table.Number(r, "roll_deg", true);
    if (a && e && g) row.angles = InstallationAngles{*a * kDegToRad, *e * kDegToRad, *g * kDegToRad};
    if (table.Has("deviation_arcsec")) row.deviation_arcsec = table.Number(r, "deviation_arcsec", true).value_or(0.0);
    row.accepted = table.Flag(r, "accepted");
    row.reason = table.Text(r, "reason");
    loaded.value.push_back(std::move(row));
  }
  return loaded;
}

Loaded<std::vector<SolveRow>> ReadSolveCsv(const std::string& path) {
  Loaded<std::vector<SolveRow>> loaded;
  const Table table(path, {"utc", "status", "detected", "identified", "residual_rms_arcsec"}, &loaded.errors);
  for (std::size_t r = 0; r < table.size() && loaded.errors.empty(); ++r) {
    SolveRow row;
    row.utc = table.Utc(r, "utc");
    row.status = table.Text(r, "status");
    row.detected = Count(table, r, "detected");
    row.identified = Count(table, r, "identified");
    row.residual_rms_arcsec = table.Number(r, "residual_rms_arcsec", true);
    if (table.Has("ship_heading_deg")) row.ship = ShipAngles(table, r, "ship_");
    loaded.value.push_back(std::move(row));
  }
  return loaded;
}

Loaded<std::vector<FusedRow>> ReadFusedCsv(const std::string& path) {
  Loaded<std::vector<FusedRow>> loaded;
  const Table table(path, {"utc", "status", "sources", "stars", "heading_deg", "pitch_deg", "roll_deg",
                           "sigma_heading_arcsec", "sigma_pitch_arcsec", "sigma_roll_arcsec"},
                    &loaded.errors);
  for (std::size_t r = 0; r < table.size() && loaded.errors.empty(); ++r) {
    FusedRow row;
    row.utc = table.Utc(r, "utc");
    row.status = table.Text(r, "status");
    row.sources = table.Text(r, "sources");
    row.stars = static_cast<int>(table.Number(r, "stars", true).value_or(0.0));
    row.ship = ShipAngles(table, r, "");
    row.sigma_arcsec.azimuth = table.Number(r, "sigma_heading_arcsec", true).value_or(0.0);
    row.sigma_arcsec.elevation = table.Number(r, "sigma_pitch_arcsec", true).value_or(0.0);
    row.sigma_arcsec.roll = table.Number(r, "sigma_roll_arcsec", true).value_or(0.0);
    loaded.value.push_back(std::move(row));
  }
  return loaded;
}

Loaded<std::vector<AlignmentRow>> ReadAlignmentCsv(const std::string& path) {
  Loaded<std::vector<AlignmentRow>> loaded;
  const Table table(path, {"utc", "pair", "sigma_roll_arcsec", "sigma_y_arcsec", "sigma_z_arcsec", "angle_arcsec", "alarm"},
                    &loaded.errors);
  for (std::size_t r = 0; r < table.size() && loaded.errors.empty(); ++r) {
    AlignmentRow row;
    row.utc = table.Utc(r, "utc");
    row.pair = table.Text(r, "pair");
    row.angle_arcsec = table.Number(r, "angle_arcsec").value_or(0.0);
    double sum = 0.0;
    for (const char* axis : {"sigma_roll_arcsec", "sigma_y_arcsec", "sigma_z_arcsec"}) {
      const double s = table.Number(r, axis).value_or(0.0);
      sum += s * s;
    }
    row.sigma_arcsec = std::sqrt(sum);
    row.alarm = table.Flag(r, "alarm");
    loaded.value.push_back(std::move(row));
  }
  return loaded;
}

}  // namespace astrodeck::io
