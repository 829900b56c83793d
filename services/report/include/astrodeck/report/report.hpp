// The calibration and sea-trial report: one self-contained HTML file (inline CSS and SVG, the
// star-field snapshots as data: URIs, no script and nothing fetched) that an attitude engineer
// signs. `astrodeck report` fills ReportInputs from the tools' own outputs (report_files.hpp)
// and writes RenderReportHtml(); docs/report.md lists what each section shows and where it
// comes from.
//
// Angles: installation A, E, g as in frames.hpp (R_deck_from_sensor = Ry(A) Rz(-E) Rx(-g));
// ship attitude heading K, pitch P, roll R (R_dp_from_deck = Ry(K) Rz(-P) Rx(-R)), degrees in
// the tables, arcsec about the estimate or the median in the plots.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/time.hpp"
#include "astrodeck/io/result_files.hpp"

namespace astrodeck::report {

// The tools' result rows (io/result_files.hpp).
using io::AlignmentRow;
using io::CalibrationFrameRow;
using io::FusedRow;
using io::SolveRow;

struct HeadCalibration {
  std::string file;
  InstallationCalibration calibration;
  std::vector<CalibrationFrameRow> frames;  // empty when no --calibration-frames was given
};

struct HeadSolve {
  SensorId head = SensorId::kA1;
  std::string file;
  std::vector<SolveRow> rows;
};

// One frame with its identified stars, drawn on the actual image.
struct SnapshotStar {
  double x_px = 0.0;  // centroid, pixels (x right, y down, pixel centres at integers)
  double y_px = 0.0;
  std::uint32_t hip = 0;
  double v_mag = 0.0;
  bool rejected = false;  // by the attitude's outlier rejection
};
struct Snapshot {
  SensorId head = SensorId::kA1;
  std::string frame;  // e.g. "A1/frame_0001.png, 2013-03-15T13:00:00.000Z"
  cv::Mat image;      // CV_16UC1 or CV_8UC1
  std::vector<SnapshotStar> stars;
  int detected = 0;
};

// What the report judges against. Defaults: the paper's and the mission's numbers.
struct AcceptanceLimits {
  AngleTripleArcsec installation_sigma_arcsec{1.0, 1.0, 10.0};  // 1-sigma of each calibrated angle
  double fused_sigma_arcsec = 10.0;                             // 1-sigma of heading, pitch and roll (median)
  int min_frames_used = 20;                                     // per head's calibration
};

struct ReportInputs {
  std::string title = "astrodeck calibration and sea-trial report";
  AcceptanceLimits limits;
  std::vector<HeadCalibration> calibrations;
  std::vector<HeadSolve> solves;
  std::vector<FusedRow> fused;
  std::string fused_file;
  std::vector<AlignmentRow> alignment;
  std::string alignment_file;
  std::vector<Snapshot> snapshots;
  // The inputs section: (name, value) pairs, e.g. site, weather, Earth orientation, config
  // files, software version and git revision, the command line.
  std::vector<std::pair<std::string, std::string>> inputs;
};

// A verdict line: what was checked, the measured value, the limit, and whether it passed.
struct Verdict {
  std::string what;
  std::string measured;
  std::string limit;
  bool pass = false;
};
// The checks RenderReportHtml shows at the top, in order (also for tests and the CLI).
std::vector<Verdict> Judge(const ReportInputs& inputs);

// The whole page.
std::string RenderReportHtml(const ReportInputs& inputs);

// The snapshot as an SVG element: the image (stretched between its median and 99.97th percentile,
// scaled to `width_px`) as a PNG data URI, a circle and "HIP n, V m" at each identified star.
std::string SnapshotSvg(const Snapshot& snapshot, int width_px);

}  // namespace astrodeck::report
