// Monte Carlo of the dock calibration at the paper's noise level (docs/calibration.md,
// "Honest sigmas"): N simulated dock nights, each with a random site, time, heading and
// installation, 3" seeing, 10 % scintillation and the sensor moving in its mount (paper-dock-real.yaml's A1:
// 63" roll, 7.1" and 5.9" cross, 2 s correlation time), 20 s at 10 Hz through the
// real renderer, pipeline and calibration. Reports, per angle, the calibration error
// normalised by the reported sigma (RMS and the share beyond 3 sigma), the same for the
// per-frame sigmas, the rejected frames, and how the error shrinks with the session length
// against the reported sigma.
//
// Usage: astrodeck_bench_calibration_mc [nights=50] [frames=200] [seed=1] [truth_refraction] [nights.csv]
//   truth_refraction: the simulator's refraction model (default paper's, as the scenario;
//   erfa = the estimator's, which removes the model difference from the errors)
//   nights.csv: one row per night (site, installation, the full session's error, sigma and
//   effective frames per angle, and the session means of the per-frame attitude error and of
//   the mount motion in sensor axes), to find what a night beyond 3 sigma has in common
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "scenario_run.hpp"

namespace astrodeck {
namespace {

struct Normalised {
  double sum2[3] = {0, 0, 0};
  int beyond3[3] = {0, 0, 0};
  int n = 0;
  void Add(const double error[3], const double sigma[3]) {
    for (int a = 0; a < 3; ++a) {
      const double z = error[a] / sigma[a];
      sum2[a] += z * z;
      if (std::abs(z) > 3.0) ++beyond3[a];
    }
    ++n;
  }
  double Rms(int a) const { return n > 0 ? std::sqrt(sum2[a] / n) : 0.0; }
  double Beyond(int a) const { return n > 0 ? 100.0 * beyond3[a] / n : 0.0; }
};

}  // namespace
}  // namespace astrodeck

int main(int argc, char** argv) {
  using namespace astrodeck;
  const int nights = argc > 1 ? std::atoi(argv[1]) : 50;
  const int frames = argc > 2 ? std::atoi(argv[2]) : 200;
  const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  const io::Loaded<StarCatalog> catalog = io::LoadCatalog(std::string(ASTRODECK_SOURCE_DIR) + "/data/hipparcos_nav_v75.csv");
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }
  ScenarioConfig base =
      bench::LoadScenarioOrDie(std::string(ASTRODECK_SOURCE_DIR) + "/config/scenarios/paper-dock-real.yaml");
  base.sensors.resize(1);  // A1's camera and mount motion
  if (argc > 4 && !ParseRefractionModel(argv[4], &base.truth_refraction_model)) {
    std::fprintf(stderr, "truth_refraction: %s\n", kRefractionModelAllowed);
    return 2;
  }
  base.sensors[0].frames = frames;
  std::FILE* nights_csv = nullptr;
  if (argc > 5) {
    nights_csv = std::fopen(argv[5], "w");
    if (nights_csv == nullptr) {
      std::fprintf(stderr, "nights.csv: cannot write %s\n", argv[5]);
      return 2;
    }
    std::fprintf(nights_csv,
                 "night,latitude_deg,heading_deg,azimuth_deg,elevation_deg,roll_deg,"
                 "error_az_cos_e_arcsec,error_el_arcsec,error_roll_arcsec,sigma_az_cos_e_arcsec,sigma_el_arcsec,"
                 "sigma_roll_arcsec,effective_az,effective_el,effective_roll,frame_error_x_arcsec,"
                 "frame_error_y_arcsec,frame_error_z_arcsec,mount_x_arcsec,mount_y_arcsec,mount_z_arcsec\n");
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int lengths[] = {frames / 4, frames / 2, frames};
  Normalised calibration[3], per_frame;
  double error2[3][3] = {}, sigma2[3][3] = {};
  int rejected = 0, total = 0, failed = 0;
  double effective[3] = {0, 0, 0};
  for (int night = 0; night < nights; ++night) {
    ScenarioConfig scenario = base;
    scenario.seed = seed * 1000003ULL + static_cast<std::uint64_t>(night);
    scenario.track.start.latitude_deg = -60.0 + 120.0 * uniform(rng);
    scenario.track.start.longitude_deg = -180.0 + 360.0 * uniform(rng);
    scenario.start_utc = UtcFromUnixNs(1262304000000000000LL + static_cast<std::int64_t>(uniform(rng) * 4.7e17));
    scenario.attitude.heading_deg = 360.0 * uniform(rng);
    InstallationAnglesDeg& truth = scenario.sensors[0].true_installation;
    truth.azimuth_deg = 360.0 * uniform(rng);
    truth.elevation_deg = 25.0 + 40.0 * uniform(rng);
    truth.roll_deg = -1.0 + 2.0 * uniform(rng);
    std::vector<FrameSolution> solutions;
    std::vector<UtcTime> times;
    Vec3 frame_error_sum = Vec3::Zero(), mount_sum = Vec3::Zero();
    int frame_count = 0;
    bench::RunSensorFrames(scenario, 0, catalog.value, frames, [&](const SimulatedFrame& frame, const FrameSolution& solution) {
      solutions.push_back(solution);
      times.push_back(frame.stamp_utc);  // what the estimator is told
      if (!solution.ok()) return;
      const Eigen::AngleAxisd delta(Mat3(frame.R_dp_from_sensor.transpose() * *solution.R_dp_from_sensor()));
      const Vec3 d = delta.axis() * delta.angle();
      const Mat3& P = solution.attitude.estimate->covariance_sensor;
      const double e[3] = {d.x(), d.y(), d.z()};
      const double s[3] = {std::sqrt(P(0, 0)), std::sqrt(P(1, 1)), std::sqrt(P(2, 2))};
      per_frame.Add(e, s);
      frame_error_sum += d;
      mount_sum += frame.mount_offset_rad;
      ++frame_count;
    });
    const InstallationAngles true_angles = InstallationAnglesFromDeg(truth);
    const Mat3 R_dp_from_deck = DpFromDeck(ShipAttitudeAnglesFromDeg(scenario.attitude));
    for (int l = 0; l < 3; ++l) {
      std::vector<CalibrationFrame> input;
      for (int k = 0; k < lengths[l] && k < static_cast<int>(solutions.size()); ++k) {
        input.push_back(CalibrationFrameFrom(solutions[static_cast<std::size_t>(k)], "frame", times[static_cast<std::size_t>(k)]));
      }
      const CalibrationResult result = CalibrateInstallation(input, R_dp_from_deck);
      if (!result.ok()) {
        ++failed;
        std::fprintf(stderr, "\nnight %d, first %d frames: calibration failed: %s (first frame: %s; latitude %.1f, "
                     "installation A %.2f E %.2f deg)\n", night, lengths[l], result.reason.c_str(),
                     solutions.empty() ? "none" : solutions.front().reason.c_str(), scenario.track.start.latitude_deg,
                     truth.azimuth_deg, truth.elevation_deg);
        continue;
      }
      const AngleTripleArcsec d = InstallationDifferenceArcsec(result.angles, true_angles);
      const double cos_e = std::cos(result.angles.elevation_rad);
      const double e[3] = {d.azimuth, d.elevation, d.roll};
      const double s[3] = {result.sigma_arcsec.azimuth * cos_e, result.sigma_arcsec.elevation, result.sigma_arcsec.roll};
      calibration[l].Add(e, s);
      for (int a = 0; a < 3; ++a) {
        error2[l][a] += e[a] * e[a];
        sigma2[l][a] += s[a] * s[a];
      }
      if (l == 2) {
        rejected += result.frames_rejected;
        total += static_cast<int>(input.size());
        effective[0] += result.effective_frames.azimuth;
        effective[1] += result.effective_frames.elevation;
        effective[2] += result.effective_frames.roll;
        if (nights_csv != nullptr) {
          const Vec3 frame_error = frame_error_sum / std::max(frame_count, 1) / kArcsecToRad;
          const Vec3 mount = mount_sum / std::max(frame_count, 1) / kArcsecToRad;
          std::fprintf(nights_csv, "%d,%.3f,%.3f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.2f,%.2f,%.2f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                       night, scenario.track.start.latitude_deg, scenario.attitude.heading_deg, truth.azimuth_deg,
                       truth.elevation_deg, truth.roll_deg, e[0], e[1], e[2], s[0], s[1], s[2],
                       result.effective_frames.azimuth, result.effective_frames.elevation, result.effective_frames.roll,
                       frame_error.x(), frame_error.y(), frame_error.z(), mount.x(), mount.y(), mount.z());
          std::fflush(nights_csv);
        }
      }
    }
    std::fprintf(stderr, "\rnight %d / %d", night + 1, nights);
  }
  std::fprintf(stderr, "\n");
  if (nights_csv != nullptr) std::fclose(nights_csv);
  const Normalised& full = calibration[2];
  std::printf("%d dock nights, %d frames each (%.0f s), paper-dock-real noise, truth refraction %s; %d calibrations "
              "failed\n",
              nights, frames, frames / base.frame_rate_hz, RefractionModelName(base.truth_refraction_model), failed);
  std::printf("calibration error / reported sigma:   RMS    beyond 3 sigma\n");
  const char* names[3] = {"azimuth cos E", "elevation", "roll"};
  for (int a = 0; a < 3; ++a) std::printf("  %-14s                       %5.2f   %5.1f %%\n", names[a], full.Rms(a), full.Beyond(a));
  std::printf("per-frame attitude error / sigma (%d frames):\n", per_frame.n);
  const char* axes[3] = {"roll", "cross Y", "cross Z"};
  for (int a = 0; a < 3; ++a) std::printf("  %-14s                       %5.2f   %5.1f %%\n", axes[a], per_frame.Rms(a), per_frame.Beyond(a));
  std::printf("frames rejected: %d of %d (%.2f %%); effective frames (mean): azimuth %.1f, elevation %.1f, roll %.1f\n",
              rejected, total, total > 0 ? 100.0 * rejected / total : 0.0, effective[0] / nights, effective[1] / nights,
              effective[2] / nights);
  std::printf("session length: RMS error against RMS reported sigma, arcsec (azimuth cos E, elevation, roll)\n");
  for (int l = 0; l < 3; ++l) {
    const int n = calibration[l].n;
    if (n == 0) continue;
    std::printf("  %5.1f s:  %6.2f / %6.2f   %6.2f / %6.2f   %6.1f / %6.1f\n", lengths[l] / base.frame_rate_hz,
                std::sqrt(error2[l][0] / n), std::sqrt(sigma2[l][0] / n), std::sqrt(error2[l][1] / n),
                std::sqrt(sigma2[l][1] / n), std::sqrt(error2[l][2] / n), std::sqrt(sigma2[l][2] / n));
  }
  return 0;
}
