// A recording (`astrodeck record`, MCAP) read back as the report's result rows: what the live
// system published is what the report shows, as the solve, fuse and alignment CSVs would.
//
//   SensorAttitude (per head)          -> SolveRow: status, stars, residual
//   ShipAttitude, source_id = a head   -> that SolveRow's single-head ship attitude (same utc)
//   ShipAttitude, SOURCE_ID_FUSED      -> FusedRow: OK fused, DEGRADED single, else invalid;
//                                         sigmas from the covariance (frames.hpp EulerAngleSigmas)
//   HeadAlignment                      -> AlignmentRow
//   InstallationCalibration            -> the last one per head (when no file is given for it)
//   ShipPosition, Weather              -> the report's inputs (first and last sample)
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/io/loaded.hpp"
#include "astrodeck/io/result_files.hpp"

namespace astrodeck::cli {

struct RecordingResults {
  std::map<SensorId, std::vector<io::SolveRow>> solves;  // time order
  std::vector<io::FusedRow> fused;                        // time order
  std::vector<io::AlignmentRow> alignment;
  std::map<SensorId, InstallationCalibration> calibrations;
  std::vector<std::pair<std::string, std::string>> inputs;  // (name, value) for the report
  std::uint64_t messages = 0;    // all messages in the file
  std::uint64_t undecoded = 0;   // messages of these topics whose CDR did not decode (named in inputs)
};

// Fails (naming the file) when it cannot be opened or read, or holds none of these topics.
io::Loaded<RecordingResults> ReadRecordingResults(const std::string& path);

}  // namespace astrodeck::cli
