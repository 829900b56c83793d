// The whole per-frame pipeline (core/pipeline.hpp) on the bundled scenarios, frames in time
// order with the attitude tracker, as astrodeck solve runs them: per sensor, the share of
// frames solved by tracking and lost-in-space, the median and 99th-percentile times of
// extraction and of identification + attitude per mode, and the boresight / roll errors
// against the simulator's truth (the sensor's actual attitude, mount motion included), and
// whether the reported sigmas are honest: per sensor axis (roll about the boresight, cross Y,
// cross Z), RMS(actual error) / RMS(reported sigma).
//
// Usage: astrodeck_bench_pipeline [--lost-in-space] [frames=200] [scenario.yaml ...]
//        (default: the bundled paper-dock, at-sea, paper-dock-real and at-sea-real)
//        --lost-in-space: no tracking, every frame a whole frame identified lost-in-space
//        (issue 12's full-frame target: the "whole frame" line).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "astrodeck/io/catalog_file.hpp"
#include "scenario_run.hpp"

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

void RunScenario(const std::string& path, const StarCatalog& catalog, int frames, bool tracking) {
  const ScenarioConfig scenario = bench::LoadScenarioOrDie(path);
  for (std::size_t s = 0; s < scenario.sensors.size(); ++s) {
    std::vector<double> extraction_ms, track_ms, lis_ms, boresight, roll, variance_factor;
    std::vector<double> axis_error[3], axis_sigma[3], exposure_offset;
    int n = 0, ok = 0, tracked = 0, failed = 0, clouded = 0, stars_identified = 0, stars_rejected = 0;
    int windowed = 0, window_fallbacks = 0;
    std::vector<double> windowed_ms, whole_ms, window_share, frame_ms;
    const io::SensorSetup setup =
        bench::RunSensorFrames(scenario, s, catalog, frames, [&](const SimulatedFrame& truth, const FrameSolution& solution) {
          ++n;
          clouded += truth.clouded ? 1 : 0;
          extraction_ms.push_back(solution.extraction_ms);
          frame_ms.push_back(solution.extraction_ms + solution.identification_ms + solution.attitude_ms);
          window_fallbacks += solution.window_fallback ? 1 : 0;
          if (solution.windowed) {
            ++windowed;
            windowed_ms.push_back(solution.extraction_ms);
            window_share.push_back(static_cast<double>(solution.extraction.windows_px) /
                                   (static_cast<double>(solution.extraction.width_px) * solution.extraction.height_px));
          } else {
            whole_ms.push_back(solution.extraction_ms);
          }
          if (!solution.ok()) {
            ++failed;
            return;
          }
          ++ok;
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
          const Vec3 d = delta.axis() * delta.angle();  // sensor axes
          const Mat3& P = solution.attitude.estimate->covariance_sensor;
          for (int a = 0; a < 3; ++a) {
            axis_error[a].push_back(d[a] / kArcsecToRad);
            axis_sigma[a].push_back(std::sqrt(P(a, a)) / kArcsecToRad);
          }
          exposure_offset.push_back(solution.exposure_mean_offset_rad.norm() / kArcsecToRad);
          variance_factor.push_back(solution.variance_factor);
          stars_identified += solution.identified;
          stars_rejected += solution.identified - solution.used;
          if (boresight.back() > 10.0) {
            std::printf("    frame %d: boresight error %.1f\" (%s, %d stars, residual %.1f\", sigma %.1f\")\n", truth.index,
                        boresight.back(), IdentificationModeName(solution.mode), solution.used,
                        solution.attitude.diagnostics.residual_rms_arcsec, solution.attitude.estimate->sigma_cross_arcsec);
          }
        },
        tracking);
    std::printf("%-10s %s: %d frames, %d ok (%d tracking, %zu lost-in-space), %d failed (%d clouded)\n",
                scenario.name.c_str(), SensorIdName(setup.sensor.id), n, ok, tracked, lis_ms.size(), failed, clouded);
    std::printf("    extraction           median %6.2f ms   p99 %6.2f ms\n", Percentile(extraction_ms, 0.5),
                Percentile(extraction_ms, 0.99));
    std::printf("    windowed frames %d (median %.1f %% of the image searched), extraction median %6.2f ms; whole "
                "frames %zu, median %6.2f ms; window fallbacks %d\n",
                windowed, 100.0 * Percentile(window_share, 0.5), Percentile(windowed_ms, 0.5), whole_ms.size(),
                Percentile(whole_ms, 0.5), window_fallbacks);
    std::printf("    whole frame (extraction + identification + attitude) median %6.2f ms   p99 %6.2f ms\n",
                Percentile(frame_ms, 0.5), Percentile(frame_ms, 0.99));
    std::printf("    tracking id+attitude median %6.3f ms   p99 %6.3f ms\n", Percentile(track_ms, 0.5),
                Percentile(track_ms, 0.99));
    std::printf("    lost-in-space id+att median %6.3f ms   p99 %6.3f ms\n", Percentile(lis_ms, 0.5), Percentile(lis_ms, 0.99));
    std::printf("    boresight error RMS %5.2f\" (p99 %5.2f\"), roll error RMS %5.1f\"\n", Rms(boresight),
                Percentile(boresight, 0.99), Rms(roll));
    std::printf("    RMS error / RMS sigma: roll %.2f (%.2f\" / %.2f\"), cross Y %.2f (%.2f\" / %.2f\"), cross Z %.2f "
                "(%.2f\" / %.2f\"); variance factor median %.2f\n",
                Rms(axis_error[0]) / Rms(axis_sigma[0]), Rms(axis_error[0]), Rms(axis_sigma[0]),
                Rms(axis_error[1]) / Rms(axis_sigma[1]), Rms(axis_error[1]), Rms(axis_sigma[1]),
                Rms(axis_error[2]) / Rms(axis_sigma[2]), Rms(axis_error[2]), Rms(axis_sigma[2]),
                Percentile(variance_factor, 0.5));
    std::printf("    exposure-mean correction (sensor_run.hpp) median %.3f\", p99 %.3f\"\n", Percentile(exposure_offset, 0.5),
                Percentile(exposure_offset, 0.99));
    std::printf("    stars rejected by their frame's outlier test: %d of %d (%.2f %%)\n", stars_rejected, stars_identified,
                stars_identified > 0 ? 100.0 * stars_rejected / stars_identified : 0.0);
  }
}

}  // namespace
}  // namespace astrodeck

int main(int argc, char** argv) {
  bool tracking = true;
  if (argc > 1 && std::string(argv[1]) == "--lost-in-space") {
    tracking = false;
    --argc;
    ++argv;
  }
  if (argc > 1 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::printf("usage: astrodeck_bench_pipeline [--lost-in-space] [FRAMES] [SCENARIO.yaml ...]\n"
                "  --lost-in-space  no tracking: every frame whole, identified lost-in-space\n"
                "  FRAMES     frames per sensor, default 200\n"
                "  SCENARIO   default: the bundled paper-dock, at-sea, paper-dock-real and at-sea-real\n"
                "Per sensor: tracking / lost-in-space shares, extraction times (windowed and whole frames),\n"
                "identification times, errors against truth and RMS(error) / RMS(sigma) per axis.\n");
    return 0;
  }
  // One core per sensor, as the services run it (astrodeck-sensor --opencv-threads 0): the
  // timings are one core's. ASTRODECK_BENCH_CV_THREADS=N gives OpenCV N threads instead.
  const char* threads = std::getenv("ASTRODECK_BENCH_CV_THREADS");
  cv::setNumThreads(threads != nullptr ? std::atoi(threads) : 0);
  const int frames = argc > 1 ? std::atoi(argv[1]) : 200;
  if (frames <= 0) {
    std::fprintf(stderr, "astrodeck_bench_pipeline: FRAMES must be a positive integer, not '%s' (see --help)\n", argv[1]);
    return 2;
  }
  const astrodeck::io::Loaded<astrodeck::StarCatalog> catalog =
      astrodeck::io::LoadCatalog(std::string(ASTRODECK_SOURCE_DIR) + "/data/hipparcos_nav_v75.csv");
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }
  std::vector<std::string> scenarios;
  for (int i = 2; i < argc; ++i) scenarios.push_back(argv[i]);
  if (scenarios.empty()) {
    for (const char* name : {"paper-dock", "at-sea", "paper-dock-real", "at-sea-real"}) {
      scenarios.push_back(std::string(ASTRODECK_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
    }
  }
  for (const std::string& scenario : scenarios) astrodeck::RunScenario(scenario, catalog.value, frames, tracking);
  return 0;
}
