// astrodeck calibrate DIR --sensor FILE --out CAL.yaml: the installation matrix
// R_deck_from_sensor of one sensor from its dock frames and the dock reference attitude.
#include <cmath>
#include <cstdio>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/dock_calibration.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/result_files.hpp"
#include "astrodeck/io/atomic_file.hpp"
#include "commands.hpp"
#include "folder_run.hpp"
#include "astrodeck/report/svg_plot.hpp"

namespace astrodeck::cli {
namespace {

std::vector<OptionSpec> Options() {
  std::vector<OptionSpec> options = kPipelineOptions;
  options.push_back({"out", "FILE", "the calibration file to write (atomically; the previous one kept as FILE.bak); required"});
  options.push_back({"min-frames", "N", "accepted frames needed (1..100000), default 3"});
  options.push_back({"min-stars", "N", "stars a frame needs to be used (2..1000), default 5"});
  options.push_back({"max-frame-residual", "ARCSEC", "reject frames with a larger RMS residual, default 10"});
  options.push_back({"summary-only", "", "print the summary without the per-frame table"});
  options.push_back({"plot", "FILE.svg", "picture of the per-frame angles about the joint estimate"});
  options.push_back({"frames-csv", "FILE", "the per-frame table as CSV (for astrodeck report --calibration-frames)"});
  return options;
}

// Degrees as D deg M' S.SS" (the paper's tables).
std::string Dms(double degrees) {
  const double sign = degrees < 0 ? -1.0 : 1.0;
  double a = std::abs(degrees);
  int d = static_cast<int>(a);
  int m = static_cast<int>((a - d) * 60.0);
  double s = ((a - d) * 60.0 - m) * 60.0;
  if (s >= 59.995) {
    s = 0.0;
    if (++m == 60) {
      m = 0;
      ++d;
    }
  }
  char text[48];
  std::snprintf(text, sizeof text, "%s%d°%02d'%05.2f\"", sign < 0 ? "-" : "", d, m, s);
  return text;
}

void PrintTable(const CalibrationResult& result, const InstallationCalibration& calibration, bool per_frame) {
  if (per_frame) {
    std::printf("%-22s %-24s %5s %8s %14s %14s %12s  %s\n", "frame", "utc", "stars", "rms\"", "azimuth", "elevation",
                "roll", "status");
    for (const CalibrationFrameReport& f : result.frames) {
      if (f.stars == 0 && !f.accepted) {
        std::printf("%-22s %-24s %5s %8s %14s %14s %12s  rejected: %s\n", f.label.c_str(),
                    FormatIso8601Utc(f.utc, 3).c_str(), "-", "-", "-", "-", "-", f.reason.c_str());
        continue;
      }
      std::printf("%-22s %-24s %5d %8.2f %14s %14s %12s  %s%s\n", f.label.c_str(), FormatIso8601Utc(f.utc, 3).c_str(),
                  f.stars, f.residual_rms_arcsec, Dms(f.angles.azimuth_rad * kRadToDeg).c_str(),
                  Dms(f.angles.elevation_rad * kRadToDeg).c_str(), Dms(WrapPi(f.angles.roll_rad) * kRadToDeg).c_str(),
                  f.accepted ? "" : "rejected: ", f.reason.c_str());
    }
    std::printf("\n");
  }
  const InstallationAngles& a = calibration.angles;
  std::printf("installation of %s (R_deck_from_sensor = Ry(A) Rz(-E) Rx(-g)), joint solve over %d frames, %d stars\n",
              SensorIdName(calibration.sensor), result.frames_used, result.stars_used);
  std::printf("  %-10s %16s %14s %12s %14s %12s\n", "", "estimate", "deg", "std\"", "sigma\"", "eff. frames");
  std::printf("  %-10s %16s %14.8f %12.2f %14.3f %12.1f\n", "azimuth", Dms(a.azimuth_rad * kRadToDeg).c_str(),
              a.azimuth_rad * kRadToDeg, result.std_arcsec.azimuth, result.sigma_arcsec.azimuth,
              result.effective_frames.azimuth);
  std::printf("  %-10s %16s %14.8f %12.2f %14.3f %12.1f\n", "elevation", Dms(a.elevation_rad * kRadToDeg).c_str(),
              a.elevation_rad * kRadToDeg, result.std_arcsec.elevation, result.sigma_arcsec.elevation,
              result.effective_frames.elevation);
  std::printf("  %-10s %16s %14.8f %12.2f %14.3f %12.1f\n", "roll", Dms(WrapPi(a.roll_rad) * kRadToDeg).c_str(),
              WrapPi(a.roll_rad) * kRadToDeg, result.std_arcsec.roll, result.sigma_arcsec.roll,
              result.effective_frames.roll);
  std::printf("  frames used %d, rejected %d, over %.1f s; stars used %d; star residual RMS %.2f\"\n", result.frames_used,
              result.frames_rejected, result.session_s, result.stars_used, result.residual_rms_arcsec);
  std::printf("  std: scatter of the per-frame angles; sigma: 1-sigma uncertainty of the estimate; eff. frames:\n"
              "  the independent frames the session is worth (frame errors correlated in time count once)\n");
  for (const std::string& warning : result.warnings) std::printf("  warning: %s\n", warning.c_str());
}

// Per-frame installation angles minus the joint estimate, arcsec, against time since the
// first frame; rejected frames in red, +-1 std shaded.
std::string CalibrationPlot(const CalibrationResult& result, SensorId sensor) {
  report::SvgPanel panels[3];
  const char* const titles[3] = {"azimuth - estimate (arcsec)", "elevation - estimate (arcsec)", "roll - estimate (arcsec)"};
  const double bands[3] = {result.std_arcsec.azimuth, result.std_arcsec.elevation, result.std_arcsec.roll};
  for (int k = 0; k < 3; ++k) {
    panels[k].title = titles[k];
    panels[k].band = bands[k];
  }
  const std::int64_t t0 = result.frames.empty() ? 0 : UnixNsFromUtc(result.frames.front().utc);
  for (const CalibrationFrameReport& f : result.frames) {
    if (f.stars == 0 && !f.accepted) continue;
    const double t = SecondsBetween(t0, UnixNsFromUtc(f.utc));
    const double d[3] = {WrapPi(f.angles.azimuth_rad - result.angles.azimuth_rad) / kArcsecToRad,
                         (f.angles.elevation_rad - result.angles.elevation_rad) / kArcsecToRad,
                         WrapPi(f.angles.roll_rad - result.angles.roll_rad) / kArcsecToRad};
    for (int k = 0; k < 3; ++k) {
      panels[k].x.push_back(t);
      panels[k].y.push_back(d[k]);
      panels[k].highlight.push_back(!f.accepted);
    }
  }
  return report::SvgStripChart(std::string("dock calibration of ") + SensorIdName(sensor) +
                           ": per-frame installation about the joint estimate (shaded: 1 std; red: rejected)",
                       "seconds since the first frame", {panels[0], panels[1], panels[2]});
}

}  // namespace

int RunCalibrate(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> options = Options();
  const ParsedArgs args("calibrate", options, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck calibrate DIR --sensor FILE --out CAL.yaml\n\n"
        "Dock calibration of one sensor's installation angles: every frame of the folder through\n"
        "the pipeline, then one joint Wahba/QUEST solve over the stars of all accepted frames,\n"
        "with the reference vectors taken into the deck frame by the session's reference\n"
        "attitude (theodolite heading, level). Prints a table like the paper's Table 2.\n\n%s",
        FormatOptions(options).c_str());
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("calibrate: expected one frame folder DIR");
  args.Required("sensor");
  const std::string out = args.Required("out");
  CalibrationConfig config;
  if (const auto n = args.Integer("min-frames", 1, 100000)) config.min_frames = static_cast<int>(*n);
  if (const auto n = args.Integer("min-stars", 2, 1000)) config.min_stars_per_frame = static_cast<int>(*n);
  if (const auto x = args.Number("max-frame-residual", 0.01, 3600, " arcsec")) config.max_frame_residual_arcsec = *x;

  const std::string dir = args.positionals()[0];
  FolderRunner runner = OpenFolderRun(args, dir, OutputOptions{"out", "plot", "frames-csv"});
  const auto& reference = runner.folder.session.reference_attitude;
  if (!reference) {
    throw Failure(dir + "/session.yaml: no reference_attitude: dock calibration needs the theodolite heading and "
                        "the level's pitch and roll");
  }
  // The same session class as the sensor service's, over every frame of the folder.
  DockCalibrationSettings settings;
  settings.sensor = runner.resources->setup.sensor.id;
  settings.refraction_model = runner.resources->setup.sensor.refraction_model;
  settings.calibration = config;
  DockCalibration dock(settings);
  dock.Start();
  RunFrames(runner, !args.Flag("no-tracking"), "calibrate", [&](const FrameOutcome& outcome) {
    dock.Add(outcome.solution, outcome.record->file, outcome.record->utc);
  });
  DockReference dock_reference(ShipAttitudeAnglesFromDeg(*reference));
  dock_reference.sigma_heading_arcsec = reference->sigma_heading_arcsec;
  dock_reference.sigma_level_arcsec = reference->sigma_level_arcsec;
  const DockCalibrationOutcome outcome = dock.Finish(dock_reference);
  if (!outcome.ok()) throw Failure(outcome.reason);
  const CalibrationResult& result = outcome.result;
  const InstallationCalibration& calibration = *outcome.calibration;
  std::string error;
  if (!io::WriteCalibrationFile(out, calibration, &error)) throw Failure(error);
  PrintTable(result, calibration, !args.Flag("summary-only"));
  if (const auto plot = args.Value("plot")) {
    if (!io::WriteFileAtomic(*plot, CalibrationPlot(result, calibration.sensor), &error)) throw Failure(error);
    std::fprintf(stderr, "wrote %s\n", plot->c_str());
  }
  if (const auto frames_csv = args.Value("frames-csv")) {
    if (!io::WriteFileAtomic(*frames_csv, io::FormatCalibrationFramesCsv(result), &error)) throw Failure(error);
    std::fprintf(stderr, "wrote %s\n", frames_csv->c_str());
  }
  std::fprintf(stderr, "wrote %s\n", out.c_str());
  return 0;
}

}  // namespace astrodeck::cli
