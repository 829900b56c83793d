// The installation calibration file written by `astrodeck calibrate` and loaded by
// `astrodeck solve --calibration` and astrodeck-sensor. Format: docs/calibration.md.
//
// matrix (R_deck_from_sensor, 3 rows of 3) is the authority; the angles restate it. The
// reader checks that the matrix is a rotation to 1e-9 and that the angles agree with it to
// 0.01", and reports violations with the file, line and key. Writes are atomic with the
// previous file kept as FILE.bak (io/atomic_file.hpp).
#pragma once

#include <string>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/io/loaded.hpp"

namespace astrodeck::io {

std::string FormatCalibrationYaml(const InstallationCalibration& calibration);
bool WriteCalibrationFile(const std::string& path, const InstallationCalibration& calibration, std::string* error);
Loaded<InstallationCalibration> ReadCalibrationFile(const std::string& path);
Loaded<InstallationCalibration> ParseCalibrationYaml(const std::string& yaml_text, const std::string& name);

}  // namespace astrodeck::io
