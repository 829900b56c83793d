// Helpers for the end-to-end tests of `astrodeck solve` and `astrodeck calibrate`: the
// simulated folders made by the solve_data ctest fixture, CSV rows, and errors against truth.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "astrodeck/core/frames.hpp"
#include "astrodeck/io/truth_file.hpp"

namespace astrodeck::testing {

// Made by the solve_data fixture (tests/cli/CMakeLists.txt): dock/ and sea/ runs.
inline std::string SolveDataDir() { return ASTRODECK_SOLVE_DATA; }
inline std::string CacheOption() { return " --cache-dir " + SolveDataDir() + "/cache"; }

using CsvRow = std::map<std::string, std::string>;

// Simple CSV (fields without embedded commas, except a quoted last column).
inline std::vector<CsvRow> ParseCsv(const std::string& text) {
  std::vector<CsvRow> rows;
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& l) {
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (char c : l) {
      if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        fields.push_back(field);
        field.clear();
      } else {
        field += c;
      }
    }
    fields.push_back(field);
    return fields;
  };
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> fields = split(line);
    if (header.empty()) {
      header = fields;
      continue;
    }
    CsvRow row;
    for (std::size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

inline double Num(const CsvRow& row, const std::string& key) { return std::stod(row.at(key)); }

struct PointingError {
  double boresight_arcsec = 0.0;
  double roll_arcsec = 0.0;  // signed, about the boresight
};

// The sensor's actual attitude (mount motion included).
inline Mat3 TruthDpFromSensor(const io::TruthSensorRecord& sensor, const io::TruthFrameRecord& frame) {
  return io::ActualDpFromSensor(sensor, frame);
}

inline PointingError ErrorOf(const Mat3& R_true, const Mat3& R_est) {
  PointingError error;
  const double c = std::clamp(R_true.col(0).dot(R_est.col(0)), -1.0, 1.0);
  error.boresight_arcsec = std::acos(c) / kArcsecToRad;
  const Eigen::AngleAxisd delta(Mat3(R_true.transpose() * R_est));
  error.roll_arcsec = (delta.axis() * delta.angle()).x() / kArcsecToRad;
  return error;
}

inline Mat3 EstimateOf(const CsvRow& row) {
  return DpFromSensor({Num(row, "azimuth_deg") * kDegToRad, Num(row, "elevation_deg") * kDegToRad,
                       Num(row, "roll_deg") * kDegToRad});
}

inline const io::TruthSensorRecord& TruthSensor(const io::TruthRun& run, SensorId id) {
  for (const auto& sensor : run.sensors) {
    if (sensor.sensor == id) return sensor;
  }
  throw std::runtime_error("no such sensor in truth");
}

inline const io::TruthFrameRecord* TruthFrame(const io::TruthSensorRecord& sensor, const std::string& file) {
  for (const auto& frame : sensor.frames) {
    if (frame.file == file) return &frame;
  }
  return nullptr;
}

}  // namespace astrodeck::testing
