// astrodeck solve DIR --sensor FILE [--calibration CAL.yaml] [--out FILE.csv]: the sensor's
// attitude relative to DP for every frame of a folder, one CSV row per frame.
#include <algorithm>
#include <cstdio>
#include <chrono>
#include <map>
#include <sstream>

#include "astrodeck/core/format.hpp"
#include "astrodeck/io/atomic_file.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/frame_prefetch.hpp"
#include "commands.hpp"
#include "folder_run.hpp"
#include "astrodeck/report/svg_plot.hpp"
#include "text_util.hpp"

namespace astrodeck::cli {
namespace {

std::vector<OptionSpec> Options() {
  std::vector<OptionSpec> options = kPipelineOptions;
  options.push_back({"calibration", "FILE", "installation calibration: adds the single-sensor ship attitude columns"});
  options.push_back({"out", "FILE", "write the CSV here (atomically) instead of stdout"});
  options.push_back({"plot", "FILE.svg", "picture of the solved angles over time (ship attitude with --calibration)"});
  options.push_back({"timings", "FILE.csv", "per-frame stage times: file,decode_ms,extract_ms,identify_ms,attitude_ms,total_ms"});
  return options;
}

// Each series about its median (a heading of 120 deg and a roll of 5 deg share no scale).
std::string AnglePlot(const std::string& title, const std::vector<std::string>& names, const std::vector<double>& t,
                      const std::vector<std::vector<double>>& series) {
  std::vector<report::SvgPanel> panels;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const double median = Median(series[k]);
    report::SvgPanel panel;
    char label[96];
    std::snprintf(label, sizeof label, "%s about its median %.6f deg (deg)", names[k].c_str(), median);
    panel.title = label;
    panel.x = t;
    for (double v : series[k]) panel.y.push_back(v - median);
    panels.push_back(std::move(panel));
  }
  return report::SvgStripChart(title, "seconds since the first frame", panels);
}

}  // namespace

int RunSolve(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> options = Options();
  const ParsedArgs args("solve", options, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck solve DIR --sensor FILE [--calibration CAL.yaml] [--out FILE.csv]\n\n"
        "Extracts, identifies (tracking, else lost-in-space) and solves every frame of a frame\n"
        "folder. Columns: file, utc, status, mode, detected, identified, residual_rms_arcsec,\n"
        "azimuth_deg, elevation_deg, roll_deg (R_dp_from_sensor = Ry(A) Rz(-E) Rx(-g)),\n"
        "sigma_cross_arcsec, sigma_roll_arcsec, [ship_heading_deg, ship_pitch_deg,\n"
        "ship_roll_deg with --calibration], reason. A frame that fails keeps its row with the\n"
        "status (bad_image, too_few_stars, no_match, ...) and empty numbers.\n\n%s",
        FormatOptions(options).c_str());
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("solve: expected one frame folder DIR");
  args.Required("sensor");

  std::optional<InstallationCalibration> calibration;
  if (const auto path = args.Value("calibration")) {
    io::Loaded<InstallationCalibration> loaded = io::ReadCalibrationFile(*path);
    if (!loaded.ok()) throw Failure("calibration:\n" + loaded.ErrorText());
    calibration = loaded.value;
  }
  FolderRunner runner = OpenFolderRun(args, args.positionals()[0], OutputOptions{"out", "plot", "timings"});
  if (calibration && calibration->sensor != runner.resources->setup.sensor.id) {
    throw Failure(*args.Value("calibration") + ": calibration of sensor " + SensorIdName(calibration->sensor) +
                  ", not of " + SensorIdName(runner.resources->setup.sensor.id));
  }

  std::ostringstream csv;
  csv << "file,utc,status,mode,detected,identified,residual_rms_arcsec,azimuth_deg,elevation_deg,roll_deg,"
         "sigma_cross_arcsec,sigma_roll_arcsec";
  if (calibration) csv << ",ship_heading_deg,ship_pitch_deg,ship_roll_deg";
  csv << ",reason\n";

  std::map<std::string, int> by_status;
  std::vector<double> plot_t;
  std::vector<std::vector<double>> plot_series(3);
  const std::int64_t t0 = runner.folder.frames.empty() ? 0 : UnixNsFromUtc(runner.folder.frames.front().utc);
  int tracked = 0, lost_in_space = 0;
  std::vector<double> track_ms, lis_ms;
  // Wall time per stage (ms): decode the PNG, extraction, identification (tracking and/or
  // lost-in-space, with the reference vectors), attitude, and the whole frame.
  std::ostringstream timings;
  timings << "file,decode_ms,extract_ms,identify_ms,attitude_ms,total_ms\n";
  std::vector<double> stage_ms[5];
  const auto run_start = std::chrono::steady_clock::now();
  RunFrames(runner, !args.Flag("no-tracking"), "solve", [&](const FrameOutcome& outcome) {
    const FrameSolution& s = outcome.solution;
    const double stages[5] = {outcome.decode_ms, s.extraction_ms, s.identification_ms, s.attitude_ms, outcome.total_ms};
    timings << CsvField(outcome.record->file);
    for (int k = 0; k < 5; ++k) {
      timings << "," << FormatFixed(stages[k], 3);
      stage_ms[k].push_back(stages[k]);
    }
    timings << "\n";
    ++by_status[FrameStatusName(s.status)];
    csv << CsvField(outcome.record->file) << "," << FormatIso8601Utc(outcome.record->utc, 3) << ","
        << FrameStatusName(s.status) << "," << IdentificationModeName(s.mode) << "," << s.detected << ","
        << s.identified << ",";
    if (s.ok()) {
      const AttitudeEstimate& estimate = *s.attitude.estimate;
      const SensorPointingAngles pointing = SensorPointingFromMatrix(estimate.R_ref_from_sensor);
      plot_t.push_back(SecondsBetween(t0, UnixNsFromUtc(outcome.record->utc)));
      double plotted[3] = {pointing.azimuth_rad, pointing.elevation_rad, WrapPi(pointing.roll_rad)};
      csv << FormatFixed(s.attitude.diagnostics.residual_rms_arcsec, 3) << "," << FormatFixed(pointing.azimuth_rad * kRadToDeg, 8)
          << "," << FormatFixed(pointing.elevation_rad * kRadToDeg, 8) << "," << FormatFixed(pointing.roll_rad * kRadToDeg, 8)
          << "," << FormatFixed(estimate.sigma_cross_arcsec, 3) << "," << FormatFixed(estimate.sigma_roll_arcsec, 3);
      if (calibration) {
        const ShipAttitudeAngles ship =
            ShipAttitudeFromMatrix(DeckAttitudeFromSensor(estimate, *calibration).R_dp_from_deck);
        csv << "," << FormatFixed(ship.heading_rad * kRadToDeg, 8) << "," << FormatFixed(ship.pitch_rad * kRadToDeg, 8) << ","
            << FormatFixed(ship.roll_rad * kRadToDeg, 8);
        plotted[0] = ship.heading_rad;
        plotted[1] = ship.pitch_rad;
        plotted[2] = WrapPi(ship.roll_rad);
      }
      for (int k = 0; k < 3; ++k) plot_series[static_cast<std::size_t>(k)].push_back(plotted[k] * kRadToDeg);
      const double ms = s.identification_ms + s.attitude_ms;
      if (s.mode == IdentificationMode::kTracking) {
        ++tracked;
        track_ms.push_back(ms);
      } else {
        ++lost_in_space;
        lis_ms.push_back(ms);
      }
    } else {
      csv << ",,,,,";
      if (calibration) csv << ",,,";
    }
    csv << "," << CsvField(s.reason) << "\n";
  });
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();

  if (const auto out = args.Value("out")) {
    std::string error;
    if (!io::WriteFileAtomic(*out, csv.str(), &error)) throw Failure(error);
  } else {
    std::fputs(csv.str().c_str(), stdout);
  }
  if (const auto plot = args.Value("plot")) {
    const std::string sensor = SensorIdName(runner.resources->setup.sensor.id);
    const std::string svg =
        calibration ? AnglePlot("single-sensor ship attitude from " + sensor, {"heading", "pitch", "roll"}, plot_t, plot_series)
                    : AnglePlot("attitude of " + sensor + " relative to DP", {"azimuth", "elevation", "roll"}, plot_t,
                                plot_series);
    std::string error;
    if (!io::WriteFileAtomic(*plot, svg, &error)) throw Failure(error);
  }
  if (const auto path = args.Value("timings")) {
    std::string error;
    if (!io::WriteFileAtomic(*path, timings.str(), &error)) throw Failure(error);
  }
  std::fprintf(stderr, "median per frame: decode %.2f ms, extract %.2f ms, identify %.2f ms, attitude %.2f ms, total %.2f ms\n",
               Median(stage_ms[0]), Median(stage_ms[1]), Median(stage_ms[2]), Median(stage_ms[3]), Median(stage_ms[4]));
  // The run's own wall time (the catalog and database loads before it excluded): decodes
  // overlap the solving, so this is less than the frames' totals added up.
  std::fprintf(stderr, "throughput: %zu frames in %.2f s, %.0f frames/s (images decoded ahead in %d threads)\n",
               runner.folder.frames.size(), run_s, run_s > 0.0 ? static_cast<double>(runner.folder.frames.size()) / run_s : 0.0,
               io::FramePrefetcher::DefaultWorkers());
  std::string summary;
  for (const auto& [status, count] : by_status) summary += " " + status + " " + std::to_string(count);
  std::fprintf(stderr, "%zu frames:%s; ok by tracking %d (median %.2f ms), lost-in-space %d (median %.2f ms)\n",
               runner.folder.frames.size(), summary.c_str(), tracked, Median(track_ms), lost_in_space, Median(lis_ms));
  return 0;
}

}  // namespace astrodeck::cli
