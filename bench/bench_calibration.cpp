// Dock calibration on the bundled paper scenario (config/scenarios/paper-dock.yaml: A1 160
// frames, A2 120 frames): every frame simulated, through the real pipeline, then the joint
// calibration (core/calibration.hpp) with the scenario's reference attitude, against the
// scenario's true installation. Targets (issue 6): |azimuth error| cos(E) <= 1",
// |elevation error| <= 1", |roll error| <= 10" (for the noise of the paper scenario; a
// noisier scenario such as paper-dock-real.yaml is judged by its errors against its sigmas).
//
// Usage: astrodeck_bench_calibration [frames=all] [scenario.yaml=config/scenarios/paper-dock.yaml]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "scenario_run.hpp"

int main(int argc, char** argv) {
  using namespace astrodeck;
  const int frames = argc > 1 ? std::atoi(argv[1]) : 0;
  const io::Loaded<StarCatalog> catalog = io::LoadCatalog(std::string(ASTRODECK_SOURCE_DIR) + "/data/hipparcos_nav_v75.csv");
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }
  const ScenarioConfig scenario = bench::LoadScenarioOrDie(
      argc > 2 ? std::string(argv[2]) : std::string(ASTRODECK_SOURCE_DIR) + "/config/scenarios/paper-dock.yaml");
  const ShipAttitudeAngles reference = ShipAttitudeAnglesFromDeg(scenario.attitude);
  bool all_met = true;
  std::printf("%-4s %6s %6s | %12s %12s %12s | %9s %9s %9s | %s\n", "", "frames", "stars", "dA cosE \"", "dE \"", "dg \"",
              "sigA cosE", "sigE", "sigg", "targets");
  for (std::size_t s = 0; s < scenario.sensors.size(); ++s) {
    std::vector<CalibrationFrame> input;
    bench::RunSensorFrames(scenario, s, catalog.value, frames, [&](const SimulatedFrame& truth, const FrameSolution& solution) {
      input.push_back(CalibrationFrameFrom(solution, "frame " + std::to_string(truth.index), truth.stamp_utc));
    });
    const CalibrationResult result = CalibrateInstallation(input, DpFromDeck(reference));
    const InstallationAnglesDeg& truth = scenario.sensors[s].true_installation;
    if (!result.ok()) {
      std::printf("%s: calibration failed: %s\n", SensorIdName(scenario.sensors[s].sensor.id), result.reason.c_str());
      all_met = false;
      continue;
    }
    const double cos_e = std::cos(result.angles.elevation_rad);
    const AngleTripleArcsec error = InstallationDifferenceArcsec(result.angles, InstallationAnglesFromDeg(truth));
    const double d_az = error.azimuth, d_el = error.elevation, d_roll = error.roll;
    const bool met = std::abs(d_az) <= 1.0 && std::abs(d_el) <= 1.0 && std::abs(d_roll) <= 10.0;
    all_met = all_met && met;
    std::printf("%-4s %6d %6d | %12.3f %12.3f %12.3f | %9.3f %9.3f %9.3f | %s\n", SensorIdName(scenario.sensors[s].sensor.id),
                result.frames_used, result.stars_used, d_az, d_el, d_roll, result.sigma_arcsec.azimuth * cos_e,
                result.sigma_arcsec.elevation, result.sigma_arcsec.roll, met ? "met" : "NOT MET");
    std::printf("     per-frame std: azimuth %.2f\", elevation %.2f\", roll %.2f\"; frames rejected %d; "
                "effective frames %.1f / %.1f / %.1f; error / sigma %.2f / %.2f / %.2f\n",
                result.std_arcsec.azimuth, result.std_arcsec.elevation, result.std_arcsec.roll, result.frames_rejected,
                result.effective_frames.azimuth, result.effective_frames.elevation, result.effective_frames.roll,
                d_az / (result.sigma_arcsec.azimuth * cos_e), d_el / result.sigma_arcsec.elevation,
                d_roll / result.sigma_arcsec.roll);
  }
  return all_met ? 0 : 1;
}
