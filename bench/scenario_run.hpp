// Shared by the pipeline and calibration benchmarks: one sensor of a bundled scenario,
// simulated in memory, every frame through the real pipeline in time order with the tracker
// (as astrodeck solve runs a folder). Truth is handed to the caller for comparison only.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>

#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/sensor_run.hpp"
#include "astrodeck/core/simulator.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/identification_cache.hpp"

namespace astrodeck::bench {

inline ScenarioConfig LoadScenarioOrDie(const std::string& path) {
  const io::Loaded<ScenarioConfig> scenario = io::LoadScenarioConfig(path);
  if (!scenario.ok()) {
    std::fputs(scenario.ErrorText().c_str(), stderr);
    std::exit(1);
  }
  return scenario.value;
}

// The bundled sensor file of a head (config/sensors/a1.yaml, a2.yaml).
inline io::SensorSetup LoadBundledSensorSetupOrDie(SensorId id) {
  const std::string sensor_path =
      std::string(ASTRODECK_SOURCE_DIR) + "/config/sensors/" + (id == SensorId::kA1 ? "a1.yaml" : "a2.yaml");
  const io::Loaded<io::SensorSetup> setup = io::LoadSensorSetup(sensor_path);
  if (!setup.ok()) {
    std::fputs(setup.ErrorText().c_str(), stderr);
    std::exit(1);
  }
  return setup.value;
}

// Calls on_frame(truth, solution) for the first `frames` frames (0: all) of sensor `s`, the
// estimator set up from `setup`; `tracking` false identifies every frame lost-in-space.
inline void RunSensorFramesWith(const ScenarioConfig& scenario, std::size_t s, const io::SensorSetup& setup,
                                const StarCatalog& catalog, int frames,
                                const std::function<void(const SimulatedFrame&, const FrameSolution&)>& on_frame,
                                bool tracking = true) {
  const SimulatedSensorConfig& simulated = scenario.sensors[s];
  const SensorConfig& sensor = setup.sensor;
  const io::CachedDatabase db = io::LoadOrBuildIdentificationDatabase(
      catalog,
      NavigationStarParamsFor(sensor.magnitude_limit, sensor.camera.pixel_pitch_mm, sensor.camera.focal_length_mm,
                              sensor.blend_separation_px),
      PinholeCamera(sensor.camera).FieldOfViewDiagonalRad(), io::DefaultCacheDir());
  SensorPipeline pipeline(sensor, setup.pipeline, catalog, db.database);
  // As astrodeck solve runs a folder: the design installation with the scenario's ship
  // attitude as the fallback prior in dock (the session's reference attitude).
  SensorRun run(pipeline, DeckFromSensor(InstallationAnglesFromDeg(sensor.design_installation)), tracking);
  if (scenario.dock) run.SetShipAttitude(DpFromDeck(ShipAttitudeAnglesFromDeg(scenario.attitude)));
  const SensorSimulator simulator(scenario, s, catalog);
  const int n = frames > 0 ? std::min(frames, simulated.frames) : simulated.frames;
  for (int k = 0; k < n; ++k) {
    const SimulatedFrame truth = simulator.Frame(k);
    std::mt19937_64 rng = simulator.ImageRng(k);
    const cv::Mat image = RenderFrame(truth.render, scenario.imaging, rng).image;
    const FrameConditions conditions{truth.stamp_utc, truth.position, scenario.weather, scenario.earth_orientation,
                                     scenario.exposure_s};
    const FrameSolution solution = run.Process(image, conditions);
    on_frame(truth, solution);
  }
}

// The same with the sensor's bundled file; returns its setup.
inline io::SensorSetup RunSensorFrames(const ScenarioConfig& scenario, std::size_t s, const StarCatalog& catalog,
                                       int frames,
                                       const std::function<void(const SimulatedFrame&, const FrameSolution&)>& on_frame,
                                       bool tracking = true) {
  const io::SensorSetup setup = LoadBundledSensorSetupOrDie(scenario.sensors[s].sensor.id);
  RunSensorFramesWith(scenario, s, setup, catalog, frames, on_frame, tracking);
  return setup;
}

}  // namespace astrodeck::bench
