// The whole per-frame pipeline (core/pipeline.hpp) on the bundled scenarios, frames in time
// order with the attitude tracker, as astrodeck solve runs them: per sensor, the share of
// frames solved by tracking and lost-in-space, the median and 99th-percentile times of
// extraction and of identification + attitude per mode, and the boresight / roll errors
// against the simulator's truth.
//
// Usage: astrodeck_bench_pipeline [frames=200]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/simulator.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "astrodeck/io/identification_cache.hpp"

namespace astrodeck {
namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

double Rms(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x * x;
  return v.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(v.size()));
}

void RunScenario(const std::string& path, const StarCatalog& catalog, int frames) {
  const io::Loaded<ScenarioConfig> scenario = io::LoadScenarioConfig(path);
  if (!scenario.ok()) {
    std::fputs(scenario.ErrorText().c_str(), stderr);
    std::exit(1);
  }
  for (std::size_t s = 0; s < scenario.value.sensors.size(); ++s) {
    const SimulatedSensorConfig& simulated = scenario.value.sensors[s];
    const std::string sensor_path = std::string(ASTRODECK_SOURCE_DIR) + "/config/sensors/" +
                                    (simulated.sensor.id == SensorId::kA1 ? "a1.yaml" : "a2.yaml");
    const io::Loaded<io::SensorSetup> setup = io::LoadSensorSetup(sensor_path);
    if (!setup.ok()) {
      std::fputs(setup.ErrorText().c_str(), stderr);
      std::exit(1);
    }
    const SensorConfig& sensor = setup.value.sensor;
    const io::CachedDatabase db = io::LoadOrBuildIdentificationDatabase(
        catalog, NavigationStarParamsFor(sensor.magnitude_limit, sensor.camera.pixel_pitch_mm, sensor.camera.focal_length_mm,
                                         sensor.blend_separation_px),
        PinholeCamera(sensor.camera).FieldOfViewDiagonalRad(), io::DefaultCacheDir());
    SensorPipeline pipeline(sensor, setup.value.pipeline, catalog, db.database);
    AttitudeTracker tracker(setup.value.pipeline.tracking);
    const SensorSimulator simulator(scenario.value, s, catalog);
    std::vector<double> extraction_ms, track_ms, lis_ms, boresight, roll;
    int ok = 0, tracked = 0, failed = 0, clouded = 0;
    const int n = std::min(frames, simulated.frames);
    for (int k = 0; k < n; ++k) {
      const SimulatedFrame truth = simulator.Frame(k);
      clouded += truth.clouded ? 1 : 0;
      std::mt19937_64 rng = simulator.ImageRng(k);
      const cv::Mat image = RenderFrame(truth.render, scenario.value.imaging, rng).image;
      const FrameConditions conditions{truth.utc, truth.position, scenario.value.weather, scenario.value.earth_orientation};
      const FrameSolution solution = pipeline.Process(image, conditions, tracker.Predict(truth.utc));
      extraction_ms.push_back(solution.extraction_ms);
      if (!solution.ok()) {
        ++failed;
        continue;
      }
      ++ok;
      tracker.Update(truth.utc, *solution.R_dp_from_sensor());
      const double ms = solution.identification_ms + solution.attitude_ms;
      if (solution.mode == IdentificationMode::kTracking) {
        ++tracked;
        track_ms.push_back(ms);
      } else {
        lis_ms.push_back(ms);
      }
      const Mat3 R_est = *solution.R_dp_from_sensor();
      boresight.push_back(AngleBetween(R_est.col(0), truth.R_dp_from_sensor.col(0)) / kArcsecToRad);
      const Eigen::AngleAxisd delta(Mat3(truth.R_dp_from_sensor.transpose() * R_est));
      roll.push_back((delta.axis() * delta.angle()).x() / kArcsecToRad);
      if (boresight.back() > 10.0) {
        std::printf("    frame %d: boresight error %.1f\" (%s, %d stars, residual %.1f\", sigma %.1f\")\n", k, boresight.back(),
                    IdentificationModeName(solution.mode), solution.used, solution.attitude.diagnostics.residual_rms_arcsec,
                    solution.attitude.estimate->sigma_cross_arcsec);
      }
    }
    std::printf("%-10s %s: %d frames, %d ok (%d tracking, %zu lost-in-space), %d failed (%d clouded)\n",
                scenario.value.name.c_str(), SensorIdName(sensor.id), n, ok, tracked, lis_ms.size(), failed, clouded);
    std::printf("    extraction           median %6.2f ms   p99 %6.2f ms\n", Percentile(extraction_ms, 0.5),
                Percentile(extraction_ms, 0.99));
    std::printf("    tracking id+attitude median %6.3f ms   p99 %6.3f ms\n", Percentile(track_ms, 0.5),
                Percentile(track_ms, 0.99));
    std::printf("    lost-in-space id+att median %6.3f ms   p99 %6.3f ms\n", Percentile(lis_ms, 0.5), Percentile(lis_ms, 0.99));
    std::printf("    boresight error RMS %5.2f\" (p99 %5.2f\"), roll error RMS %5.1f\"\n", Rms(boresight),
                Percentile(boresight, 0.99), Rms(roll));
  }
}

}  // namespace
}  // namespace astrodeck

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 200;
  const astrodeck::io::Loaded<astrodeck::StarCatalog> catalog =
      astrodeck::io::LoadCatalog(std::string(ASTRODECK_SOURCE_DIR) + "/data/hipparcos_nav_v75.csv");
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }
  for (const char* scenario : {"config/scenarios/paper-dock.yaml", "config/scenarios/at-sea.yaml"}) {
    astrodeck::RunScenario(std::string(ASTRODECK_SOURCE_DIR) + "/" + scenario, catalog.value, frames);
  }
  return 0;
}
