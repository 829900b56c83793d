// The CSV files the tools write as results, read back for `astrodeck report`: one place for
// their columns. Each reader finds its columns by the header's names (so added columns do
// not break it), refuses a file without them, and names the file, line and column of a bad
// cell, like the other io readers.
//
//   calibrate --frames-csv   label,utc,stars,residual_rms_arcsec,azimuth_deg,elevation_deg,
//                            roll_deg,deviation_arcsec,accepted,reason
//   solve --out              file,utc,status,mode,detected,identified,residual_rms_arcsec,...
//                            [,ship_heading_deg,ship_pitch_deg,ship_roll_deg],reason
//   fuse --out               utc,status,sources,stars,heading_deg,pitch_deg,roll_deg,
//                            sigma_heading_arcsec,sigma_pitch_arcsec,sigma_roll_arcsec,...
//   fuse --alignment         utc,pair,epochs,...,sigma_roll_arcsec,sigma_y_arcsec,
//                            sigma_z_arcsec,angle_arcsec,chi2,alarm,reason
//
// Angles: installation A, E, g (R_deck_from_sensor = Ry(A) Rz(-E) Rx(-g)) and ship heading,
// pitch, roll (R_dp_from_deck = Ry(K) Rz(-P) Rx(-R)) in degrees in the files, radians here.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/time.hpp"
#include "astrodeck/io/loaded.hpp"

namespace astrodeck::io {

// One frame of a dock calibration.
struct CalibrationFrameRow {
  std::string label;
  UtcTime utc;
  int stars = 0;
  double residual_rms_arcsec = 0.0;
  std::optional<InstallationAngles> angles;  // none when the frame did not solve
  double deviation_arcsec = 0.0;             // from the joint estimate
  bool accepted = false;
  std::string reason;
};
// The per-frame table of a calibration (calibrate --frames-csv).
std::string FormatCalibrationFramesCsv(const CalibrationResult& result);
Loaded<std::vector<CalibrationFrameRow>> ReadCalibrationFramesCsv(const std::string& path);

// One frame of `astrodeck solve`.
struct SolveRow {
  UtcTime utc;
  std::string status;  // "ok", "too_few_stars", ...
  int detected = 0;
  int identified = 0;
  std::optional<double> residual_rms_arcsec;
  std::optional<ShipAttitudeAngles> ship;  // the single-head ship attitude (solve --calibration)
};
Loaded<std::vector<SolveRow>> ReadSolveCsv(const std::string& path);

// One epoch of `astrodeck fuse`.
struct FusedRow {
  UtcTime utc;
  std::string status;   // fused, single, invalid
  std::string sources;  // e.g. A1+A2
  int stars = 0;
  std::optional<ShipAttitudeAngles> ship;
  AngleTripleArcsec sigma_arcsec;  // heading, pitch, roll in the azimuth, elevation, roll fields
};
Loaded<std::vector<FusedRow>> ReadFusedCsv(const std::string& path);

// One row of `astrodeck fuse --alignment`.
struct AlignmentRow {
  UtcTime utc;
  std::string pair;  // "A1-A2"
  double angle_arcsec = 0.0;
  double sigma_arcsec = 0.0;  // root sum square of the three axes' sigmas
  bool alarm = false;
};
Loaded<std::vector<AlignmentRow>> ReadAlignmentCsv(const std::string& path);

}  // namespace astrodeck::io
