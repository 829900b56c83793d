// Internal: the range checks behind every Validate() in core, so that all of them word
// their issues the same way ("[lo, hi] unit", "(0, hi] unit", ...). NaN fails every check.
#pragma once

#include <sstream>
#include <string>

#include "astrodeck/core/config.hpp"

namespace astrodeck::detail {

inline std::string Text(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

inline void CheckClosed(ConfigIssues& issues, const std::string& key, double value, double lo, double hi,
                        const std::string& unit = "") {
  if (!(value >= lo && value <= hi)) {
    issues.push_back({key, Text(value), "[" + Text(lo) + ", " + Text(hi) + "]" + unit});
  }
}

inline void CheckPositive(ConfigIssues& issues, const std::string& key, double value, double hi,
                          const std::string& unit = "") {
  if (!(value > 0.0 && value <= hi)) {
    issues.push_back({key, Text(value), "(0, " + Text(hi) + "]" + unit});
  }
}

inline void CheckHalfOpen(ConfigIssues& issues, const std::string& key, double value, double lo, double hi,
                          const std::string& unit = "") {
  if (!(value >= lo && value < hi)) {
    issues.push_back({key, Text(value), "[" + Text(lo) + ", " + Text(hi) + ")" + unit});
  }
}

inline void CheckOpenClosed(ConfigIssues& issues, const std::string& key, double value, double lo,
                            double hi, const std::string& unit = "") {
  if (!(value > lo && value <= hi)) {
    issues.push_back({key, Text(value), "(" + Text(lo) + ", " + Text(hi) + "]" + unit});
  }
}

}  // namespace astrodeck::detail
