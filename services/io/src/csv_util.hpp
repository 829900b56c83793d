// Internal: the pieces every CSV reader in io shares (frames.csv, rates.csv).
#pragma once

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>
#include <sstream>
#include <string>
#include <vector>

#include "astrodeck/io/loaded.hpp"

namespace astrodeck::io::detail {

inline ConfigError CsvError(const std::string& file, int line, const std::string& column, const std::string& value,
                            const std::string& problem, const std::string& allowed) {
  ConfigError error;
  error.file = file;
  error.line = line;
  error.key = column;
  error.value = value;
  error.problem = problem;
  error.allowed = allowed;
  return error;
}

// A whole cell as a finite decimal number: "1e-3" and "+2" yes; "1.5x", "", " 1", hexadecimal
// ("0x1p-3"), "inf" and "nan" no (from_chars' general format, which strtod is not).
inline bool ParseDouble(const std::string& text, double* out) {
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, *out, std::chars_format::general);
  return ec == std::errc() && ptr == last && std::isfinite(*out);
}

inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream fields(line);
  for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace astrodeck::io::detail
