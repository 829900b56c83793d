// astrodeck report: the calibration and sea-trial report, one self-contained HTML file, from
// the tools' own outputs (calibration files and their per-frame CSVs, solve and fuse CSVs,
// the alignment CSV) and, for the star-field snapshots, a frame folder per head run through
// the pipeline. The page itself is astrodeck::report's (services/report); this file only
// gathers the inputs.
#include <chrono>
#include <cstdio>
#include <ctime>

#include "astrodeck/app/head_values.hpp"
#include "astrodeck/core/format.hpp"
#include "astrodeck/io/atomic_file.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/result_files.hpp"
#include "astrodeck/report/report.hpp"
#include "commands.hpp"
#include "folder_run.hpp"
#include "recording_results.hpp"

namespace astrodeck::cli {
namespace {

const std::vector<SensorId> kAllHeads = {SensorId::kA1, SensorId::kA2, SensorId::kA3, SensorId::kA4,
                                         SensorId::kA5, SensorId::kA6, SensorId::kA7, SensorId::kA8};

std::vector<OptionSpec> Options() {
  std::vector<OptionSpec> options;
  for (const OptionSpec& spec : kPipelineOptions) {
    if (spec.name != "sensor") options.push_back(spec);  // one per head here (--sensor HEAD=FILE)
  }
  options.push_back({"calibration", "FILE", "a head's calibration file (repeat per head)", true});
  options.push_back({"calibration-frames", "HEAD=CSV", "its per-frame table (astrodeck calibrate --frames-csv)", true});
  options.push_back({"solve", "HEAD=CSV", "a head's astrodeck solve output (with --calibration: its ship attitude)", true});
  options.push_back({"fused", "CSV", "the astrodeck fuse output"});
  options.push_back({"alignment", "CSV", "the astrodeck fuse --alignment output"});
  options.push_back({"recording", "FILE.mcap",
                     "an astrodeck record file: its fused, single-head, alignment and calibration topics (instead of the CSVs)"});
  options.push_back({"snapshot", "HEAD=DIR", "a frame folder: its first solved frame, with the identified stars", true});
  options.push_back({"sensor", "HEAD=FILE", "the sensor file of a --snapshot head (required with it)", true});
  options.push_back({"accept-sigma", "A,E,ROLL", "acceptance: installation 1-sigma per angle, arcsec, default 1,1,10"});
  options.push_back({"accept-fused", "ARCSEC", "acceptance: fused 1-sigma per axis (median), default 10"});
  options.push_back({"accept-frames", "N", "acceptance: calibration frames used per head, default 20"});
  options.push_back({"title", "TEXT", "the report's title"});
  options.push_back({"out", "FILE.html", "where to write the report (atomically); required"});
  return options;
}

AngleTripleArcsec ParseTriple(const std::string& option, const std::string& text) {
  double v[3];
  char extra = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &extra) != 3) {
    throw UsageError("report: --" + option + " '" + text + "': expected three numbers A,E,ROLL");
  }
  for (double x : v) {
    if (!(x > 0.0 && x <= 3600.0)) throw UsageError("report: --" + option + " '" + text + "': each in (0, 3600] arcsec");
  }
  return {v[0], v[1], v[2]};
}

// The first solved frame of the folder's first ten; the folder's session (site, weather, Earth
// orientation) goes to the report's inputs.
report::Snapshot TakeSnapshot(const ParsedArgs& args, SensorId head, const std::string& dir, const std::string& sensor,
                              std::vector<std::pair<std::string, std::string>>* inputs) {
  FolderRunner runner = OpenFolderRun(args, dir, sensor, {});
  if (runner.folder.frames.size() > 10) runner.folder.frames.resize(10);  // the first solved of the first ten
  report::Snapshot snapshot;
  snapshot.head = head;
  bool taken = false;
  RunFrames(runner, true, std::string("snapshot ") + SensorIdName(head), [&](const FrameOutcome& outcome) {
    if (taken || !outcome.solution.ok()) return;
    const io::FrameImage image = io::LoadFrameImage(runner.folder, *outcome.record);
    if (!image.ok) return;
    taken = true;
    snapshot.image = image.image;
    snapshot.frame = dir + "/" + outcome.record->file + ", " + FormatIso8601Utc(outcome.record->utc, 3);
    snapshot.detected = outcome.solution.detected;
    for (const ObservedStar& star : outcome.solution.stars) {
      snapshot.stars.push_back({star.centroid.col_px, star.centroid.row_px, star.hip, star.v_mag, star.rejected});
    }
  });
  if (!taken) throw Failure("--snapshot " + std::string(SensorIdName(head)) + "=" + dir + ": none of its first frames solved");
  const io::SessionInfo& s = runner.folder.session;
  const std::string name = SensorIdName(head);
  inputs->push_back({name + " site", "latitude " + FormatFixed(s.site.latitude_deg, 6) + " deg, longitude " +
                                         FormatFixed(s.site.longitude_deg, 6) + " deg, height " +
                                         FormatFixed(s.site.height_m, 1) + " m (" + dir + "/session.yaml)"});
  inputs->push_back({name + " weather", FormatFixed(s.weather.temperature_c, 1) + " C, " +
                                            FormatFixed(s.weather.pressure_hpa, 1) + " hPa, humidity " +
                                            FormatFixed(s.weather.relative_humidity, 2)});
  inputs->push_back({name + " Earth orientation", "UT1-UTC " + FormatFixed(s.earth_orientation.dut1_s, 5) + " s, xp " +
                                                      FormatFixed(s.earth_orientation.xp_arcsec, 5) + "\", yp " +
                                                      FormatFixed(s.earth_orientation.yp_arcsec, 5) + "\""});
  return snapshot;
}

std::string NowUtc() {
  const std::int64_t now_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  return FormatIso8601Utc(UtcFromUnixNs(now_ns), 0);
}

}  // namespace

int RunReport(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> options = Options();
  const ParsedArgs args("report", options, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck report --calibration cal-a1.yaml [--calibration cal-a2.yaml ...]\n"
        "                        [--calibration-frames A1=frames.csv ...] [--solve A1=solve.csv ...]\n"
        "                        [--fused fused.csv] [--alignment alignment.csv] [--recording run.mcap]\n"
        "                        [--snapshot A1=DIR --sensor A1=FILE ...] --out report.html\n\n"
        "Writes one self-contained HTML file (inline CSS and SVG, no script, nothing fetched when it\n"
        "is opened): the verdict against the acceptance limits, the installation angles with their std\n"
        "and sigma, the per-frame angles (as the paper's Figs. 6-8), the single-head and fused ship\n"
        "attitude, residual histograms, star counts and residuals over time, the head-alignment\n"
        "monitor, a star field per head with the identified stars, and the inputs (docs/report.md).\n\n%s",
        FormatOptions(options).c_str());
    return 0;
  }
  if (!args.positionals().empty()) throw UsageError("report: unexpected argument '" + args.positionals()[0] + "'");
  const std::string out = args.Required("out");
  report::ReportInputs in;
  if (const auto title = args.Value("title")) in.title = *title;
  if (const auto text = args.Value("accept-sigma")) in.limits.installation_sigma_arcsec = ParseTriple("accept-sigma", *text);
  if (const auto x = args.Number("accept-fused", 0.001, 3600, " arcsec")) in.limits.fused_sigma_arcsec = *x;
  if (const auto n = args.Integer("accept-frames", 1, 1000000)) in.limits.min_frames_used = static_cast<int>(*n);

  // Every input is read before anything is written; --out may be none of them.
  std::vector<std::string> inputs = args.Values("calibration");
  const auto frames = app::HeadValues(args, "calibration-frames", kAllHeads, "report");
  const auto solves = app::HeadValues(args, "solve", kAllHeads, "report");
  const auto snapshots = app::HeadValues(args, "snapshot", kAllHeads, "report");
  const auto sensors = app::HeadValues(args, "sensor", kAllHeads, "report");
  for (const auto* m : {&frames, &solves, &sensors}) {
    for (const auto& [head, path] : *m) inputs.push_back(path);
  }
  for (const char* option : {"fused", "alignment", "recording"}) {
    if (const auto path = args.Value(option)) inputs.push_back(*path);
  }
  std::string error;
  if (!io::CheckOutputPath(out, inputs, &error)) throw Failure("--out " + error);
  if (args.Values("calibration").empty() && solves.empty() && !args.Value("fused") && !args.Value("recording")) {
    throw UsageError("report: nothing to report: give --calibration, --solve, --fused or --recording");
  }
  // A recording stands in for the CSVs, so it cannot be given with them.
  std::optional<RecordingResults> recording;
  if (const auto path = args.Value("recording")) {
    for (const char* option : {"fused", "alignment"}) {
      if (args.Value(option)) throw UsageError(std::string("report: --recording and --") + option + ": give one or the other");
    }
    if (!solves.empty()) throw UsageError("report: --recording and --solve: give one or the other");
    io::Loaded<RecordingResults> read = ReadRecordingResults(*path);
    if (!read.ok()) throw Failure("--recording " + read.ErrorText());
    recording = std::move(read.value);
  }

  for (const std::string& path : args.Values("calibration")) {
    io::Loaded<InstallationCalibration> loaded = io::ReadCalibrationFile(path);
    if (!loaded.ok()) throw Failure("calibration " + path + ":\n" + loaded.ErrorText());
    report::HeadCalibration head{path, loaded.value, {}};
    for (const report::HeadCalibration& other : in.calibrations) {
      if (other.calibration.sensor == head.calibration.sensor) {
        throw UsageError("report: two calibrations of " + std::string(SensorIdName(head.calibration.sensor)) + ": " +
                         other.file + " and " + path);
      }
    }
    const auto rows = frames.find(head.calibration.sensor);
    if (rows != frames.end()) {
      io::Loaded<std::vector<io::CalibrationFrameRow>> table = io::ReadCalibrationFramesCsv(rows->second);
      if (!table.ok()) throw Failure(table.ErrorText());
      head.frames = std::move(table.value);
    }
    in.calibrations.push_back(std::move(head));
  }
  for (const auto& [head, path] : frames) {
    bool found = false;
    for (const report::HeadCalibration& c : in.calibrations) found = found || c.calibration.sensor == head;
    if (!found) throw UsageError("report: --calibration-frames " + std::string(SensorIdName(head)) + " without its --calibration");
  }
  for (const auto& [head, path] : solves) {
    io::Loaded<std::vector<io::SolveRow>> table = io::ReadSolveCsv(path);
    if (!table.ok()) throw Failure(table.ErrorText());
    in.solves.push_back({head, path, std::move(table.value)});
  }
  if (const auto path = args.Value("fused")) {
    io::Loaded<std::vector<io::FusedRow>> table = io::ReadFusedCsv(*path);
    if (!table.ok()) throw Failure(table.ErrorText());
    in.fused = std::move(table.value);
    in.fused_file = *path;
  }
  if (const auto path = args.Value("alignment")) {
    io::Loaded<std::vector<io::AlignmentRow>> table = io::ReadAlignmentCsv(*path);
    if (!table.ok()) throw Failure(table.ErrorText());
    in.alignment = std::move(table.value);
    in.alignment_file = *path;
  }
  if (recording) {
    const std::string path = *args.Value("recording");
    for (auto& [head, rows] : recording->solves) in.solves.push_back({head, path + " (" + SensorIdName(head) + ")", rows});
    in.fused = recording->fused;
    in.fused_file = path;
    in.alignment = recording->alignment;
    in.alignment_file = path;
    // The recorded calibrations of heads without a --calibration file.
    for (const auto& [head, calibration] : recording->calibrations) {
      bool given = false;
      for (const report::HeadCalibration& c : in.calibrations) given = given || c.calibration.sensor == head;
      if (!given) in.calibrations.push_back({path + " (recorded InstallationCalibration)", calibration, {}});
    }
    in.inputs.insert(in.inputs.end(), recording->inputs.begin(), recording->inputs.end());
  }
  for (const auto& [head, dir] : snapshots) {
    const auto sensor = sensors.find(head);
    if (sensor == sensors.end()) {
      throw UsageError("report: --snapshot " + std::string(SensorIdName(head)) + " needs --sensor " + SensorIdName(head) +
                       "=FILE");
    }
    in.snapshots.push_back(TakeSnapshot(args, head, dir, sensor->second, &in.inputs));
    in.inputs.push_back({std::string(SensorIdName(head)) + " snapshot folder", dir + " (sensor " + sensor->second + ")"});
  }

  in.inputs.insert(in.inputs.begin(), {"software", std::string("astrodeck ") + ASTRODECK_VERSION + ", git " +
                                                       ASTRODECK_GIT_REVISION + " (at configure)"});
  in.inputs.insert(in.inputs.begin(), {"generated", NowUtc()});
  std::string command = "astrodeck report";
  for (const std::string& a : argv) command += " " + a;
  in.inputs.push_back({"command", command});
  in.inputs.push_back({"acceptance limits", "installation sigma " + FormatFixed(in.limits.installation_sigma_arcsec.azimuth, 2) +
                                                " / " + FormatFixed(in.limits.installation_sigma_arcsec.elevation, 2) + " / " +
                                                FormatFixed(in.limits.installation_sigma_arcsec.roll, 2) +
                                                "\" (A / E / roll); fused sigma " +
                                                FormatFixed(in.limits.fused_sigma_arcsec, 2) + "\"; frames used >= " +
                                                std::to_string(in.limits.min_frames_used)});
  const std::string html = report::RenderReportHtml(in);
  if (!io::WriteFileAtomic(out, html, &error)) throw Failure(error);
  int failed = 0;
  const std::vector<report::Verdict> verdicts = report::Judge(in);
  for (const report::Verdict& v : verdicts) failed += v.pass ? 0 : 1;
  std::fprintf(stderr, "wrote %s (%zu KiB): %zu checks, %d failed\n", out.c_str(), html.size() / 1024, verdicts.size(),
               failed);
  return 0;
}

}  // namespace astrodeck::cli
