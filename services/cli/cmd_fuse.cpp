// astrodeck fuse --config FUSION.yaml --input A1=DIR --input A2=DIR --calibration A1=FILE ...:
// every head's frame folder through its pipeline, then the fusion of the heads at the
// reference head's epochs (core/fusion_engine.hpp), one CSV row per epoch.
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "astrodeck/app/head_values.hpp"
#include "astrodeck/core/format.hpp"
#include "astrodeck/core/fusion_engine.hpp"
#include "astrodeck/io/atomic_file.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/rate_file.hpp"
#include "commands.hpp"
#include "folder_run.hpp"
#include "astrodeck/report/svg_plot.hpp"
#include "text_util.hpp"

namespace astrodeck::cli {
namespace {

std::vector<OptionSpec> Options() {
  std::vector<OptionSpec> options;
  options.push_back({"config", "FILE", "the fusion file (heads, skew, consistency, radar mounts); required"});
  options.push_back({"input", "HEAD=DIR", "a head's frame folder, e.g. A1=out/at-sea/A1; once per head", true});
  options.push_back({"calibration", "HEAD=FILE", "a head's installation calibration; one per input head", true});
  options.push_back({"sensor", "HEAD=FILE", "a head's sensor file instead of the fusion file's", true});
  options.push_back({"rates", "FILE", "an angular-rate input (gyro, INS; rates.csv) for the time alignment"});
  for (const OptionSpec& spec : kPipelineOptions) {
    if (spec.name != "sensor") options.push_back(spec);
  }
  options.push_back({"out", "FILE", "write the CSV here (atomically) instead of stdout"});
  options.push_back({"plot", "FILE.svg", "the fused ship attitude over time beside each single head's"});
  options.push_back({"alignment", "FILE", "the head-alignment monitor per epoch and pair of heads, as CSV"});
  return options;
}

// One head's frames after its pipeline: the fusion input and the single-head ship attitude.
struct HeadRun {
  SensorId head = SensorId::kA1;
  InstallationCalibration calibration;
  std::vector<HeadFrame> frames;                  // every frame, stars empty when it failed
  std::vector<std::optional<Mat3>> single_ship;   // R_dp_from_deck from this head alone
};

HeadRun RunHead(const ParsedArgs& args, SensorId head, const std::string& dir, const std::string& sensor_path,
                const std::string& calibration_path, const std::vector<std::string>& other_inputs) {
  HeadRun run;
  run.head = head;
  io::Loaded<InstallationCalibration> calibration = io::ReadCalibrationFile(calibration_path);
  if (!calibration.ok()) throw Failure("calibration " + calibration_path + ":\n" + calibration.ErrorText());
  if (calibration.value.sensor != head) {
    throw Failure(calibration_path + ": calibration of " + SensorIdName(calibration.value.sensor) + ", given for " +
                  SensorIdName(head));
  }
  run.calibration = calibration.value;
  FolderRunner runner = OpenFolderRun(args, dir, sensor_path, OutputOptions{"out", "plot", "alignment"}, other_inputs);
  if (runner.folder.session.sensor != head) {
    throw Failure(dir + "/session.yaml: sensor " + std::string(SensorIdName(runner.folder.session.sensor)) +
                  ", given as " + SensorIdName(head));
  }
  RunFrames(runner, !args.Flag("no-tracking"), std::string("fuse ") + SensorIdName(head), [&](const FrameOutcome& outcome) {
    const std::int64_t utc_unix_ns = UnixNsFromUtc(outcome.record->utc);
    if (outcome.solution.ok()) {
      run.frames.push_back(HeadFrameFrom(head, utc_unix_ns, outcome.record->exposure_s, outcome.solution));
      run.single_ship.push_back(DpFromDeckViaSensor(*outcome.solution.R_dp_from_sensor(), run.calibration.R_deck_from_sensor));
    } else {
      run.frames.push_back({head, utc_unix_ns, outcome.record->exposure_s, {}});
      run.single_ship.push_back(std::nullopt);
    }
  });
  return run;
}

std::string Degrees(double rad) { return FormatFixed(rad * kRadToDeg, 8); }
std::string Arcsec(double rad) { return FormatFixed(rad * kRadToArcsec, 3); }

Vec3 AnglesOf(const Mat3& R_dp_from_deck) {
  const ShipAttitudeAngles a = ShipAttitudeFromMatrix(R_dp_from_deck);
  return Vec3(a.heading_rad, a.pitch_rad, a.roll_rad);
}

// a - b per axis, heading and roll wrapped, radians.
Vec3 AngleDifference(const Vec3& a, const Vec3& b) {
  return Vec3(WrapPi(a.x() - b.x()), a.y() - b.y(), WrapPi(a.z() - b.z()));
}

const char* const kAxisNames[3] = {"heading", "pitch", "roll"};
const char* const kHeadColors[] = {"#e67e22", "#27ae60", "#8e44ad", "#c0392b", "#16a085", "#7f8c8d", "#d35400", "#2c3e50"};

}  // namespace

int RunFuse(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> options = Options();
  const ParsedArgs args("fuse", options, argv);
  if (args.help()) {
    std::printf(
        "usage: astrodeck fuse --config FUSION.yaml --input A1=DIR --input A2=DIR --calibration A1=FILE\n"
        "                      --calibration A2=FILE [--sensor A1=FILE ...] [--rates rates.csv] [--out fused.csv]\n"
        "                      [--plot fused.svg]\n\n"
        "Runs each head's frame folder through its pipeline, then fuses the heads at the reference head's\n"
        "epochs (the first head of the fusion file; the next one when it has no folder): for each other\n"
        "head the frame nearest in time (the earlier on a tie), brought to the epoch with the ship's\n"
        "angular motion (the --rates gyro, else the recent attitudes), one joint solve over all stars\n"
        "(docs/fusion.md). Columns: utc, status (fused,\n"
        "single, invalid), sources (e.g. A1+A2), stars, heading_deg, pitch_deg, roll_deg (R_dp_from_deck =\n"
        "Ry(K) Rz(-P) Rx(-R)), sigma_heading_arcsec, sigma_pitch_arcsec, sigma_roll_arcsec, per radar mount\n"
        "mount<ID>_heading_deg, mount<ID>_pitch_deg, mount<ID>_roll_deg, and reason. An invalid epoch keeps\n"
        "its row with empty numbers.\n\n%s",
        FormatOptions(options).c_str());
    return 0;
  }
  if (!args.positionals().empty()) throw UsageError("fuse: unexpected argument '" + args.positionals()[0] + "'");
  const std::string config_path = args.Required("config");
  const io::Loaded<FusionConfig> config = io::LoadFusionConfig(config_path);
  if (!config.ok()) throw Failure(config.ErrorText());
  const std::vector<SensorId> heads = config.value.HeadIds();
  const std::map<SensorId, std::string> inputs = app::HeadValues(args, "input", heads, "fuse");
  const std::map<SensorId, std::string> calibrations = app::HeadValues(args, "calibration", heads, "fuse");
  const std::map<SensorId, std::string> sensors = app::HeadValues(args, "sensor", heads, "fuse");
  if (inputs.empty()) throw UsageError("fuse: no --input HEAD=DIR given");
  for (const auto& [head, dir] : inputs) {
    if (calibrations.count(head) == 0) {
      throw UsageError(std::string("fuse: --input ") + SensorIdName(head) + " needs --calibration " + SensorIdName(head) +
                       "=FILE");
    }
  }

  // No output may be any input: every head's calibration (an --out calibration-a1.yaml would
  // destroy it), the fusion file, the rates, the other heads' folders and sensor files.
  std::vector<std::string> all_inputs = {config_path};
  if (const auto rates_path = args.Value("rates")) all_inputs.push_back(*rates_path);
  for (const auto& [head, path] : calibrations) all_inputs.push_back(path);
  for (const auto& [head, path] : sensors) all_inputs.push_back(path);
  for (const FusionHeadConfig& head : config.value.heads) all_inputs.push_back(head.sensor_file);
  for (const auto& [head, dir] : inputs) {
    all_inputs.push_back(dir + "/frames.csv");
    all_inputs.push_back(dir + "/session.yaml");
  }

  // Every head through its pipeline, in configuration order.
  std::vector<HeadRun> runs;
  FusionEngine engine(config.value);
  for (const FusionHeadConfig& head : config.value.heads) {
    const auto input = inputs.find(head.id);
    if (input == inputs.end()) continue;
    const auto sensor = sensors.find(head.id);
    runs.push_back(RunHead(args, head.id, input->second, sensor != sensors.end() ? sensor->second : head.sensor_file,
                           calibrations.at(head.id), all_inputs));
    if (!engine.SetCalibration(runs.back().calibration)) {
      throw Failure(calibrations.at(head.id) + ": " + runs.back().calibration.Check());
    }
  }

  std::vector<AngularRateSample> rates;
  if (const auto path = args.Value("rates")) {
    io::Loaded<std::vector<AngularRateSample>> loaded = io::ReadRateFile(*path);
    if (!loaded.ok()) throw Failure(loaded.ErrorText());
    rates = std::move(loaded.value);
    std::fprintf(stderr, "angular rate: %zu samples from %s\n", rates.size(), path->c_str());
  }
  std::size_t next_rate = 0;

  std::ostringstream csv;
  csv << "utc,status,sources,stars,heading_deg,pitch_deg,roll_deg,sigma_heading_arcsec,sigma_pitch_arcsec,"
         "sigma_roll_arcsec";
  for (const RadarMountConfig& mount : config.value.radar_mounts) {
    csv << ",mount" << mount.id << "_heading_deg,mount" << mount.id << "_pitch_deg,mount" << mount.id << "_roll_deg";
  }
  csv << ",reason\n";
  // The head-alignment monitor (core/head_alignment.hpp): one row per epoch and pair updated.
  // delta: this epoch's misalignment; mean, sigma: the windowed estimate; sensor axes of the
  // pair's second head (roll about its boresight, y, z), arcsec.
  std::ostringstream alignment_csv;
  alignment_csv << "utc,pair,epochs,delta_roll_arcsec,delta_y_arcsec,delta_z_arcsec,mean_roll_arcsec,mean_y_arcsec,"
                   "mean_z_arcsec,sigma_roll_arcsec,sigma_y_arcsec,sigma_z_arcsec,angle_arcsec,chi2,alarm,reason\n";

  // The epochs: the reference head's frames (the first head with a folder).
  const HeadRun& reference = runs.front();
  std::map<std::string, int> by_status;
  std::vector<double> t_fused;
  std::vector<Vec3> fused_angles;
  std::vector<std::vector<double>> t_single(runs.size());
  std::vector<std::vector<Vec3>> single_angles(runs.size());
  std::vector<Vec3> single_minus_fused2(runs.size(), Vec3::Zero());
  std::vector<int> single_count(runs.size(), 0);
  std::vector<std::vector<double>> sigmas(3);
  FusionEpoch last;
  const std::int64_t t0 = reference.frames.empty() ? 0 : reference.frames.front().utc_unix_ns;
  for (std::size_t e = 0; e < reference.frames.size(); ++e) {
    const std::int64_t epoch = reference.frames[e].utc_unix_ns;
    std::vector<HeadFrame> frames;
    std::vector<long> chosen(runs.size(), -1);
    for (std::size_t h = 0; h < runs.size(); ++h) {
      chosen[h] = h == 0 ? static_cast<long>(e) : NearestFrameIndex(runs[h].frames, epoch);
      if (chosen[h] >= 0) frames.push_back(runs[h].frames[static_cast<std::size_t>(chosen[h])]);
    }
    // The rates up to a second past the epoch, as they would have arrived live.
    while (next_rate < rates.size() && rates[next_rate].utc_unix_ns <= epoch + 1'000'000'000) {
      engine.AddAngularRate(rates[next_rate++]);
    }
    last = engine.Fuse(frames);
    const FusedAttitude& ship = last.ship;
    ++by_status[FusionStatusName(ship.status)];
    csv << FormatIso8601Utc(UtcFromUnixNs(epoch), 3) << "," << FusionStatusName(ship.status) << ","
        << ship.HeadsUsedText() << "," << ship.stars_used;
    if (ship.valid()) {
      csv << "," << Degrees(ship.angles.heading_rad) << "," << Degrees(ship.angles.pitch_rad) << ","
          << Degrees(ship.angles.roll_rad) << "," << Arcsec(ship.sigma_rad.x()) << "," << Arcsec(ship.sigma_rad.y()) << ","
          << Arcsec(ship.sigma_rad.z());
      for (const MountAttitude& mount : last.mounts) {
        csv << "," << Degrees(mount.angles.heading_rad) << "," << Degrees(mount.angles.pitch_rad) << ","
            << Degrees(mount.angles.roll_rad);
      }
      const Vec3 angles = AnglesOf(ship.R_dp_from_deck);
      t_fused.push_back(SecondsBetween(t0, epoch));
      fused_angles.push_back(angles);
      for (int k = 0; k < 3; ++k) sigmas[static_cast<std::size_t>(k)].push_back(ship.sigma_rad[k]);
      // Each head alone at its own frame (the plot's lines), and its difference from the fused
      // attitude once brought to the epoch with the ship's motion.
      for (std::size_t h = 0; h < runs.size(); ++h) {
        if (chosen[h] < 0 || !runs[h].single_ship[static_cast<std::size_t>(chosen[h])]) continue;
        const std::int64_t t_head = runs[h].frames[static_cast<std::size_t>(chosen[h])].utc_unix_ns;
        const Mat3& R_single = *runs[h].single_ship[static_cast<std::size_t>(chosen[h])];
        t_single[h].push_back(SecondsBetween(t0, t_head));
        single_angles[h].push_back(AnglesOf(R_single));
        const std::optional<DeckMotion> motion = engine.Motion(t_head, epoch);
        if (ship.status == FusionStatus::kFused && (t_head == epoch || motion)) {
          const Mat3 R_at_epoch =
              t_head == epoch ? R_single : Mat3(R_single * motion->R_deckto_from_deckfrom.transpose());
          const Vec3 d = AngleDifference(AnglesOf(R_at_epoch), angles);
          single_minus_fused2[h] += d.cwiseProduct(d);
          ++single_count[h];
        }
      }
    } else {
      csv << ",,,,,,";
      for (std::size_t m = 0; m < config.value.radar_mounts.size(); ++m) csv << ",,,";
    }
    csv << "," << CsvField(ship.reason) << "\n";
    for (const HeadPairAlignment& pair : last.alignment) {
      if (pair.updated_unix_ns != epoch) continue;
      alignment_csv << FormatIso8601Utc(UtcFromUnixNs(epoch), 3) << "," << SensorIdName(pair.first) << "-"
                    << SensorIdName(pair.second) << "," << pair.epochs;
      for (const Vec3* v : {&pair.latest_rad, &pair.mean_rad, &pair.sigma_rad}) {
        for (int k = 0; k < 3; ++k) alignment_csv << "," << Arcsec((*v)[k]);
      }
      alignment_csv << "," << Arcsec(pair.angle_arcsec * kArcsecToRad) << "," << pair.chi2 << ","
                    << (pair.alarm ? "true" : "false") << "," << CsvField(pair.reason) << "\n";
    }
  }
  if (const auto path = args.Value("alignment")) {
    std::string error;
    if (!io::WriteFileAtomic(*path, alignment_csv.str(), &error)) throw Failure(error);
  }

  if (const auto out = args.Value("out")) {
    std::string error;
    if (!io::WriteFileAtomic(*out, csv.str(), &error)) throw Failure(error);
  } else {
    std::fputs(csv.str().c_str(), stdout);
  }
  if (const auto plot = args.Value("plot")) {
    std::vector<report::SvgPanel> panels;
    for (int k = 0; k < 3; ++k) {
      std::vector<double> values;
      for (const Vec3& a : fused_angles) values.push_back(a[k]);
      const double median = Median(values);
      report::SvgPanel panel;
      char title[128];
      std::snprintf(title, sizeof title, "%s about the fused median %.6f deg (arcsec)", kAxisNames[k], median * kRadToDeg);
      panel.title = title;
      panel.name = "fused";
      panel.x = t_fused;
      for (double v : values) panel.y.push_back(WrapPi(v - median) * kRadToArcsec);
      for (std::size_t h = 0; h < runs.size(); ++h) {
        report::SvgSeries series;
        series.name = std::string(SensorIdName(runs[h].head)) + " alone";
        series.color = kHeadColors[static_cast<std::size_t>(runs[h].head) - 1];
        series.x = t_single[h];
        for (const Vec3& a : single_angles[h]) series.y.push_back(WrapPi(a[k] - median) * kRadToArcsec);
        panel.series.push_back(series);
      }
      panels.push_back(panel);
    }
    std::string error;
    if (!io::WriteFileAtomic(*plot, report::SvgStripChart("ship attitude: fused and each head alone", "seconds since the first epoch", panels),
                             &error)) {
      throw Failure(error);
    }
  }

  std::string summary;
  for (const auto& [status, count] : by_status) summary += " " + status + " " + std::to_string(count);
  std::fprintf(stderr, "%zu epochs:%s\n", reference.frames.size(), summary.c_str());
  std::fprintf(stderr, "fused median 1 sigma: heading %.2f\", pitch %.2f\", roll %.2f\"\n", Median(sigmas[0]) * kRadToArcsec,
               Median(sigmas[1]) * kRadToArcsec, Median(sigmas[2]) * kRadToArcsec);
  std::fprintf(stderr, "each head alone against the fused attitude (RMS over the fused epochs, the head's frame brought to\n"
                       "the epoch, arcsec):\n");
  std::fprintf(stderr, "  %-6s %10s %10s %10s %8s\n", "head", "heading", "pitch", "roll", "epochs");
  for (std::size_t h = 0; h < runs.size(); ++h) {
    if (single_count[h] == 0) {
      std::fprintf(stderr, "  %-6s %10s %10s %10s %8d   (no fused epoch with this head)\n", SensorIdName(runs[h].head), "-", "-",
                   "-", 0);
      continue;
    }
    const Vec3 rms = (single_minus_fused2[h] / single_count[h]).cwiseSqrt() * kRadToArcsec;
    std::fprintf(stderr, "  %-6s %10.2f %10.2f %10.2f %8d\n", SensorIdName(runs[h].head), rms.x(), rms.y(), rms.z(),
                 single_count[h]);
  }
  for (const HeadPairAlignment& pair : last.alignment) {
    std::fprintf(stderr, "head alignment %s-%s over the last %d epochs: %.2f\" (roll %.2f, y %.2f, z %.2f +- %.2f/%.2f/%.2f): %s\n",
                 SensorIdName(pair.first), SensorIdName(pair.second), pair.epochs, pair.angle_arcsec,
                 pair.mean_rad.x() * kRadToArcsec, pair.mean_rad.y() * kRadToArcsec, pair.mean_rad.z() * kRadToArcsec,
                 pair.sigma_rad.x() * kRadToArcsec, pair.sigma_rad.y() * kRadToArcsec, pair.sigma_rad.z() * kRadToArcsec,
                 pair.reason.c_str());
  }
  return 0;
}

}  // namespace astrodeck::cli
