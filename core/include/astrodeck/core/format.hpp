// Numbers as text, the same way everywhere (files, CSV, tables). printf's conversions:
// FormatFixed is "%.*f" (a fixed number of decimals), FormatSignificant is "%.*g" (at most
// `digits` significant digits, shortest form), as std::ostream prints with precision(n).
#pragma once

#include <cstdio>
#include <string>

namespace astrodeck {

inline std::string FormatFixed(double value, int decimals) {
  char text[512];  // enough for any double with up to ~150 decimals
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

inline std::string FormatSignificant(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", digits, value);
  return text;
}

}  // namespace astrodeck
