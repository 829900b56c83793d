// Small text helpers shared by the commands' tables and CSV files.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

namespace astrodeck::cli {

// CSV field: quoted when it holds a comma, quote or newline.
inline std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return quoted + "\"";
}

// The middle element after sorting (the upper one of an even count); 0 when empty.
inline double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace astrodeck::cli
