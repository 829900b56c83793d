// What every io reader returns: the value it read and every error found, each naming the
// file, line, key, bad value and allowed range. Readers never throw. A small header of its
// own so that the file readers (catalog, calibration, frame folder) need not include the
// YAML config loader.
#pragma once

#include <string>
#include <vector>

namespace astrodeck::io {

struct ConfigError {
  std::string file;
  int line = 0;    // 1-based; 0 when the error concerns the whole file
  int column = 0;  // 1-based; 0 when unknown
  std::string key;      // dotted path, e.g. "camera.focal_length_mm"
  std::string value;    // offending value as text, empty when missing
  std::string problem;  // e.g. "out of range", "missing required key", "not a number"
  std::string allowed;  // allowed range or set, may be empty
  // "FILE:LINE:COL: KEY: PROBLEM (value V; allowed A)"
  std::string ToString() const;
};

template <typename T>
struct Loaded {
  T value{};
  std::vector<ConfigError> errors;
  bool ok() const { return errors.empty(); }
  // All errors, one per line.
  std::string ErrorText() const {
    std::string text;
    for (const ConfigError& error : errors) text += error.ToString() + "\n";
    return text;
  }
};

}  // namespace astrodeck::io
