#include "folder_run.hpp"

#include <chrono>
#include <cstdio>

#include "astrodeck/io/atomic_file.hpp"
#include "astrodeck/io/frame_prefetch.hpp"
#include "astrodeck/io/identification_cache.hpp"
#include "astrodeck/app/program.hpp"
#include "progress.hpp"

namespace astrodeck::cli {

const std::vector<OptionSpec> kPipelineOptions = {
    {"sensor", "FILE", "the sensor file (camera, design installation, pipeline settings); required"},
    {"catalog", "FILE", "catalog file, default $ASTRODECK_CATALOG or the bundled one"},
    {"cache-dir", "DIR", "identification database cache, default $ASTRODECK_CACHE_DIR or ~/.cache/astrodeck"},
    {"no-cache", "", "build the identification database in memory, never touch the cache"},
    {"no-tracking", "", "identify every frame lost-in-space"},
};

FolderRunner OpenFolderRun(const ParsedArgs& args, const std::string& dir, const OutputOptions& outputs) {
  return OpenFolderRun(args, dir, args.Required("sensor"), outputs);
}

namespace {

void CheckOutputs(const ParsedArgs& args, const OutputOptions& outputs, std::vector<std::string> inputs) {
  for (const std::string& option : outputs) {
    const auto path = args.Value(option);
    if (!path) continue;
    std::string error;
    if (!io::CheckOutputPath(*path, inputs, &error)) throw Failure("--" + option + " " + error);
    inputs.push_back(*path);  // two outputs must not be one file either
  }
}

}  // namespace

FolderRunner OpenFolderRun(const ParsedArgs& args, const std::string& dir, const std::string& sensor_path,
                           const OutputOptions& outputs, const std::vector<std::string>& other_inputs) {
  std::vector<std::string> inputs = {dir + "/frames.csv", dir + "/session.yaml", sensor_path,
                                     args.Value("catalog").value_or(app::DefaultCatalogPath())};
  inputs.insert(inputs.end(), other_inputs.begin(), other_inputs.end());
  CheckOutputs(args, outputs, inputs);
  FolderRunner runner;
  io::Loaded<io::FrameFolder> folder = io::ReadFrameFolder(dir);
  if (!folder.ok()) throw Failure("frame folder " + dir + ":\n" + folder.ErrorText());
  runner.folder = std::move(folder.value);
  for (const io::FrameRecord& frame : runner.folder.frames) inputs.push_back(dir + "/" + frame.file);
  CheckOutputs(args, outputs, inputs);
  const std::string cache_dir = args.Flag("no-cache") ? "" : args.Value("cache-dir").value_or(io::DefaultCacheDir());
  std::string error;
  runner.resources =
      io::LoadSensorResources(sensor_path, args.Value("catalog").value_or(app::DefaultCatalogPath()), cache_dir, &error);
  if (!runner.resources) throw Failure(error);
  const SensorId sensor = runner.resources->setup.sensor.id;
  if (runner.folder.session.sensor != sensor) {
    throw Failure(dir + "/session.yaml: sensor " + SensorIdName(runner.folder.session.sensor) + " but " + sensor_path +
                  " is sensor " + SensorIdName(sensor));
  }
  const io::CachedDatabase& db = runner.resources->database;
  if (!db.note.empty()) std::fprintf(stderr, "note: %s\n", db.note.c_str());
  std::fprintf(stderr, "identification database: %zu stars, %zu pairs, %s in %.0f ms%s%s\n", db.database.stars.size(),
               db.database.pairs.size(), db.from_cache ? "loaded" : "built", db.elapsed_ms,
               db.path.empty() ? "" : " (", db.path.empty() ? "" : (db.path + ")").c_str());
  return runner;
}

void RunFrames(FolderRunner& runner, bool tracking, const std::string& label,
               const std::function<void(const FrameOutcome&)>& on_frame) {
  io::SensorResources& resources = *runner.resources;
  SensorRun run(*resources.pipeline, DeckFromSensor(InstallationAnglesFromDeg(resources.setup.sensor.design_installation)),
                tracking);
  if (const auto& reference = runner.folder.session.reference_attitude) {
    run.SetShipAttitude(DpFromDeck(ShipAttitudeAnglesFromDeg(*reference)));
  }
  ProgressBar progress(label, static_cast<long>(runner.folder.frames.size()));
  long done = 0;
  const CameraConfig& camera = runner.resources->setup.sensor.camera;
  const int workers = io::FramePrefetcher::DefaultWorkers();
  io::FramePrefetcher prefetch(runner.folder, io::ImageShape{camera.width_px, camera.height_px}, workers, 2 * workers);
  for (std::size_t i = 0; i < runner.folder.frames.size(); ++i) {
    const io::FrameRecord& record = runner.folder.frames[i];
    FrameOutcome outcome;
    outcome.record = &record;
    const io::PrefetchedImage image = prefetch.Take(i);
    const auto start = std::chrono::steady_clock::now();
    if (!image.image.ok) {
      outcome.solution.status = FrameStatus::kBadImage;
      outcome.solution.reason = image.image.error;
    } else {
      outcome.solution = run.Process(image.image.image, io::ConditionsOf(runner.folder, record));
    }
    outcome.decode_ms = image.decode_ms;
    outcome.total_ms =
        image.decode_ms + std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    on_frame(outcome);
    progress.Update(++done);
  }
  progress.Finish();
}

}  // namespace astrodeck::cli
