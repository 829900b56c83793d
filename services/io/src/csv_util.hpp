// Internal: the pieces every CSV reader in io shares (frames.csv, rates.csv).
#pragma once

#include <cerrno>
#include <cstdlib>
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

// A whole cell as a number (strtod: "1e-3" yes, "1.5x" and "" no).
inline bool ParseDouble(const std::string& text, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *out = std::strtod(text.c_str(), &end);
  return errno == 0 && end != nullptr && *end == '\0';
}

inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream fields(line);
  for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace astrodeck::io::detail
