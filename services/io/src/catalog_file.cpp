#include "astrodeck/io/catalog_file.hpp"

#include "astrodeck/core/format.hpp"

#include "astrodeck/io/atomic_file.hpp"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

namespace astrodeck::io {
namespace {

constexpr std::size_t kColumnCount = 10;
constexpr std::array<const char*, kColumnCount> kColumns = {
    "hip",          "component", "ra_deg", "dec_deg", "pm_ra_cosdec_mas_per_yr",
    "pm_dec_mas_per_yr", "parallax_mas", "v_mag",  "b_v",     "flags"};

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

struct Field {
  std::string_view text;
  int column = 0;  // 1-based character column of the field's first character
};

// Splits a line at commas, keeping each field's position for error messages.
std::vector<Field> SplitFields(std::string_view line) {
  std::vector<Field> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::string_view raw = line.substr(start, end - start);
    std::size_t lead = 0;
    while (lead < raw.size() && (raw[lead] == ' ' || raw[lead] == '\t')) ++lead;
    fields.push_back({Trim(raw), static_cast<int>(start + lead + 1)});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

bool ParseDouble(std::string_view text, double* out) {
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;  // from_chars does not take a leading '+'
  const auto [ptr, ec] = std::from_chars(first, last, *out);
  return ec == std::errc() && ptr == last && std::isfinite(*out);
}

bool ParseUnsigned(std::string_view text, std::uint32_t* out) {
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

class Parser {
 public:
  explicit Parser(std::string name) : name_(std::move(name)) {}

  void Error(int line, int column, std::string key, std::string value, std::string problem,
             std::string allowed = "") {
    if (capped_) return;
    if (static_cast<int>(errors_.size()) >= kMaxCatalogErrors) {
      errors_.push_back(
          {name_, line, 0, "", "", "too many errors; the rest of the file was not checked", ""});
      capped_ = true;
      return;
    }
    errors_.push_back({name_, line, column, std::move(key), std::move(value), std::move(problem),
                       std::move(allowed)});
  }

  // Reads a number in [lo, hi] (or [lo, hi) when hi_open).
  bool Number(int line, const Field& field, std::size_t col, double lo, double hi, bool hi_open,
              const char* allowed, double* out) {
    if (!ParseDouble(field.text, out)) {
      Error(line, field.column, kColumns[col], std::string(field.text), "not a number", allowed);
      return false;
    }
    if (*out < lo || *out > hi || (hi_open && *out == hi)) {
      Error(line, field.column, kColumns[col], std::string(field.text), "out of range", allowed);
      return false;
    }
    return true;
  }

  bool Integer(int line, const Field& field, std::size_t col, std::uint32_t lo, std::uint32_t hi,
               const char* allowed, std::uint32_t* out) {
    if (!ParseUnsigned(field.text, out)) {
      Error(line, field.column, kColumns[col], std::string(field.text),
            "not a non-negative integer", allowed);
      return false;
    }
    if (*out < lo || *out > hi) {
      Error(line, field.column, kColumns[col], std::string(field.text), "out of range", allowed);
      return false;
    }
    return true;
  }

  void Run(std::string_view text) {
    bool have_header = false;
    int line_number = 0;
    std::vector<CatalogStar> stars;
    stars.reserve(text.size() / 72 + 1);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> first_line;  // (hip, component)
    std::size_t pos = 0;
    while (pos < text.size() && !capped_) {
      const std::size_t newline = text.find('\n', pos);
      const std::size_t end = newline == std::string_view::npos ? text.size() : newline;
      const std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      ++line_number;
      const std::string_view content = Trim(line);
      if (content.empty() || content.front() == '#') continue;
      if (!have_header) {
        have_header = true;
        CheckHeader(line_number, line);
        if (!errors_.empty()) return;  // columns unknown: reading on would only add noise
        continue;
      }
      CatalogStar star;
      if (!ParseRow(line_number, line, &star)) continue;
      const auto key = std::make_pair(star.hip, star.component);
      const auto [it, inserted] = first_line.emplace(key, line_number);
      if (!inserted) {
        Error(line_number, 1, "hip", std::to_string(star.hip) + "/" + std::to_string(star.component),
              "duplicate hip and component (first on line " + std::to_string(it->second) + ")");
        continue;
      }
      stars.push_back(star);
    }
    if (!have_header) {
      Error(0, 0, "", "", "no header line", kCatalogHeader);
    } else if (stars.empty() && errors_.empty()) {
      Error(0, 0, "", "", "no stars in the file");
    }
    catalog_ = StarCatalog(std::move(stars));
  }

  void CheckHeader(int line_number, std::string_view line) {
    const std::vector<Field> fields = SplitFields(line);
    for (std::size_t i = 0; i < kColumnCount; ++i) {
      if (i >= fields.size()) {
        Error(line_number, 0, kColumns[i], "", "header line lacks this column", kCatalogHeader);
        return;
      }
      if (fields[i].text != kColumns[i]) {
        Error(line_number, fields[i].column, kColumns[i], std::string(fields[i].text),
              "unexpected header column", kCatalogHeader);
        return;
      }
    }
    if (fields.size() > kColumnCount) {
      Error(line_number, fields[kColumnCount].column, "", std::string(fields[kColumnCount].text),
            "unexpected extra header column", kCatalogHeader);
    }
  }

  bool ParseRow(int line, std::string_view text, CatalogStar* star) {
    const std::vector<Field> f = SplitFields(text);
    if (f.size() != kColumnCount) {
      Error(line, 0, "", std::to_string(f.size()) + " fields",
            "wrong number of fields", std::to_string(kColumnCount) + " comma-separated fields");
      return false;
    }
    bool ok = true;
    double ra_deg = 0.0;
    double dec_deg = 0.0;
    ok &= Integer(line, f[0], 0, 1, 0xFFFFFFu, "[1, 16777215]", &star->hip);
    ok &= Integer(line, f[1], 1, 0, 255, "[0, 255]", &star->component);
    ok &= Number(line, f[2], 2, 0.0, 360.0, true, "[0, 360) deg", &ra_deg);
    ok &= Number(line, f[3], 3, -90.0, 90.0, false, "[-90, 90] deg", &dec_deg);
    ok &= Number(line, f[4], 4, -20000.0, 20000.0, false, "[-20000, 20000] mas/yr",
                 &star->pm_ra_cosdec_mas_per_yr);
    ok &= Number(line, f[5], 5, -20000.0, 20000.0, false, "[-20000, 20000] mas/yr",
                 &star->pm_dec_mas_per_yr);
    ok &= Number(line, f[6], 6, -1000.0, 1000.0, false, "[-1000, 1000] mas",
                 &star->parallax_mas);
    ok &= Number(line, f[7], 7, -2.0, 25.0, false, "[-2, 25] mag", &star->v_mag);
    ok &= Number(line, f[8], 8, -1.0, 5.0, false, "[-1, 5] mag", &star->b_v);
    if (Integer(line, f[9], 9, 0, 0xFFFFFFFFu, "bits of 31 (kStarFlag*)", &star->flags)) {
      if ((star->flags & ~kStarFlagsKnown) != 0) {
        Error(line, f[9].column, kColumns[9], std::string(f[9].text), "unknown flag bits",
              "bits of 31 (kStarFlag*)");
        ok = false;
      }
    } else {
      ok = false;
    }
    star->ra_rad = ra_deg * kDegToRad;
    star->dec_rad = dec_deg * kDegToRad;
    return ok;
  }

  Loaded<StarCatalog> Take() {
    Loaded<StarCatalog> loaded;
    loaded.value = std::move(catalog_);
    loaded.errors = std::move(errors_);
    return loaded;
  }

 private:
  std::string name_;
  std::vector<ConfigError> errors_;
  bool capped_ = false;
  StarCatalog catalog_;
};

void AppendFixed(std::string* out, double value, int decimals) {
  // Avoid "-0.00" for values that round to zero.
  if (std::fabs(value) < 0.5 * std::pow(10.0, -decimals)) value = 0.0;
  out->append(FormatFixed(value, decimals));
}

}  // namespace

Loaded<StarCatalog> ParseCatalog(const std::string& text, const std::string& name) {
  Parser parser(name);
  parser.Run(text);
  return parser.Take();
}

Loaded<StarCatalog> LoadCatalog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Loaded<StarCatalog> loaded;
    loaded.errors.push_back(
        {path, 0, 0, "", "", std::string("cannot open: ") + std::strerror(errno), ""});
    return loaded;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return ParseCatalog(buffer.str(), path);
}

std::string FormatCatalog(const StarCatalog& catalog, const std::string& header_comment) {
  std::string out;
  out.reserve(catalog.size() * 80 + header_comment.size() + 256);
  std::istringstream comment(header_comment);
  std::string line;
  while (std::getline(comment, line)) {
    out += line.empty() ? "#" : "# " + line;
    out += '\n';
  }
  out += kCatalogHeader;
  out += '\n';
  for (const CatalogStar& star : catalog) {
    out += std::to_string(star.hip);
    out += ',';
    out += std::to_string(star.component);
    out += ',';
    double ra_deg = WrapTwoPi(star.ra_rad) * kRadToDeg;
    if (ra_deg >= 360.0 - 0.5e-10) ra_deg = 0.0;  // would print as 360.0000000000
    AppendFixed(&out, ra_deg, 10);
    out += ',';
    AppendFixed(&out, star.dec_rad * kRadToDeg, 10);
    out += ',';
    AppendFixed(&out, star.pm_ra_cosdec_mas_per_yr, 2);
    out += ',';
    AppendFixed(&out, star.pm_dec_mas_per_yr, 2);
    out += ',';
    AppendFixed(&out, star.parallax_mas, 2);
    out += ',';
    AppendFixed(&out, star.v_mag, 2);
    out += ',';
    AppendFixed(&out, star.b_v, 3);
    out += ',';
    out += std::to_string(star.flags);
    out += '\n';
  }
  return out;
}

bool WriteCatalog(const std::string& path, const StarCatalog& catalog,
                  const std::string& header_comment, std::string* error) {
  return WriteFileAtomic(path, FormatCatalog(catalog, header_comment), error);
}

}  // namespace astrodeck::io
