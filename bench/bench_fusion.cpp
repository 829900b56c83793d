// Fusion on the bundled scenarios: A1 and A2 calibrated from the paper's dock night
// (config/scenarios/paper-dock.yaml, every frame through the real pipeline and the joint
// calibration), then an at-sea scenario (default config/scenarios/at-sea.yaml: 300 frames
// per head at 10 Hz, A2 exposing 50 ms after A1, rolling 5 deg) through the pipelines and the
// fusion engine as `astrodeck fuse` runs it. Against the simulator's truth (benchmark only).
//
// Targets (issue 11): fused heading, pitch and roll RMS <= 1" each; >= 5x better than the best
// single head on its weak axis; RMS(error) / RMS(sigma) per axis in [0.67, 1.5]; fusion
// compute <= 50 us per epoch for 2 heads with 60 stars each.
//
// Usage: astrodeck_bench_fusion [frames=all] [scenario|-] [no_gyro|-] [window_s/degree]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/ship_motion.hpp"
#include "astrodeck/core/fusion_engine.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "fusion_run.hpp"

namespace {

using namespace astrodeck;

struct Accumulator {
  Vec3 error2 = Vec3::Zero();
  Vec3 sigma2 = Vec3::Zero();
  Vec3 z2 = Vec3::Zero();
  int beyond3 = 0;
  int n = 0;
  void Add(const Vec3& error, const Vec3& sigma) {
    error2 += error.cwiseProduct(error);
    sigma2 += sigma.cwiseProduct(sigma);
    const Vec3 z = error.cwiseQuotient(sigma);
    z2 += z.cwiseProduct(z);
    beyond3 += (z.cwiseAbs().array() > 3.0).count();
    ++n;
  }
  Vec3 Rms() const { return (error2 / std::max(n, 1)).cwiseSqrt() * kRadToArcsec; }
  Vec3 SigmaRms() const { return (sigma2 / std::max(n, 1)).cwiseSqrt() * kRadToArcsec; }
  Vec3 ZRms() const { return (z2 / std::max(n, 1)).cwiseSqrt(); }
};

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 0;
  const std::string sea_path =
      argc > 2 && std::string(argv[2]) != "-" ? std::string(argv[2])
                                              : std::string(ASTRODECK_SOURCE_DIR) + "/config/scenarios/at-sea.yaml";
  // no_gyro: the scenario's gyro is ignored (the motion history aligns the heads).
  const bool no_gyro = argc > 3 && std::string(argv[3]) == "no_gyro";
  // window_s/degree of the motion fit, e.g. 0.8/3 (default: the fusion defaults).
  FusionConfig config;
  if (argc > 4) std::sscanf(argv[4], "%lf/%d", &config.motion.window_s, &config.motion.polynomial_degree);
  const io::Loaded<StarCatalog> catalog = io::LoadCatalog(std::string(ASTRODECK_SOURCE_DIR) + "/data/hipparcos_nav_v75.csv");
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }

  const ScenarioConfig sea = bench::LoadScenarioOrDie(sea_path);
  bench::ConfigureHeadsAsCharacterised(sea, true, &config);

  // 1. Dock calibrations.
  const ScenarioConfig dock = bench::LoadScenarioOrDie(std::string(ASTRODECK_SOURCE_DIR) + "/config/scenarios/paper-dock.yaml");
  FusionEngine engine(config);
  std::map<SensorId, InstallationCalibration> calibrations;
  std::map<SensorId, CalibrationResult> results;
  std::string error;
  if (!bench::CalibrateDockHeads(dock, catalog.value, 0, &engine, &calibrations, &results, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  for (const auto& [id, result] : results) {
    std::printf("calibrated %s from %d dock frames: sigma %.3f / %.3f / %.3f\"\n", SensorIdName(id), result.frames_used,
                result.sigma_arcsec.azimuth, result.sigma_arcsec.elevation, result.sigma_arcsec.roll);
  }

  // 2. The sea run, both heads through their pipelines, with the scenario's gyro when it has
  // one (fed as it would arrive live, as `fuse --rates`).
  const bench::SeaRun run = bench::RunSeaHeads(sea, catalog.value, frames, !no_gyro);
  std::printf("time alignment: %s\n", run.rates.empty() ? "the motion history (no gyro, or no_gyro)" : "the scenario's gyro");

  // 3. Fusion at A1's epochs; single heads at their own frames.
  Accumulator fused;
  std::vector<Accumulator> heads(sea.sensors.size());
  int by_status[3] = {0, 0, 0};
  int reasons_shown = 0;
  int left_out[3] = {0, 0, 0};  // heads left out: inconsistent, too few stars (clouds), other
  std::vector<double> engine_us;
  FusionEpoch last;
  bench::FuseAtFirstHeadEpochs(engine, run, [&](std::size_t e, const std::vector<HeadFrame>&, const FusionEpoch& epoch,
                                                double us) {
    last = epoch;
    engine_us.push_back(us);
    ++by_status[static_cast<int>(last.ship.status)];
    for (const HeadContribution& c : last.ship.heads) {
      if (c.used) continue;
      ++left_out[c.reason.find("inconsistent") != std::string::npos ? 0 : c.reason.find("stars <") != std::string::npos ? 1 : 2];
    }
    if (last.ship.status != FusionStatus::kFused && reasons_shown < 6) {
      ++reasons_shown;
      std::string why;
      for (const HeadContribution& c : last.ship.heads) why += std::string(" ") + SensorIdName(c.head) + ": " + c.reason + ";";
      std::printf("epoch %zu %s:%s\n", e, FusionStatusName(last.ship.status), why.c_str());
    }
    if (last.ship.status == FusionStatus::kFused) {
      fused.Add(bench::EulerDifference(bench::EulerTriple(last.ship.R_dp_from_deck), bench::EulerTriple(run.truth_R_dp_from_deck[0][e])),
                last.ship.sigma_rad);
    }
  });
  // The single heads at their own frames: the head's stars alone with its calibration, the
  // covariance of eq. 16 (fusion.hpp SolveHead).
  const std::vector<std::vector<HeadFrame>>& head_frames = run.frames;
  const std::vector<SensorId>& ids = run.heads;
  for (std::size_t s = 0; s < head_frames.size(); ++s) {
    const InstallationCalibration& calibration = calibrations.at(ids[s]);
    for (std::size_t e = 0; e < head_frames[s].size(); ++e) {
      if (head_frames[s][e].stars.size() < 3) continue;
      const std::optional<HeadSolution> own = SolveHead({&head_frames[s][e], &calibration, {}});
      if (!own) continue;
      heads[s].Add(bench::EulerDifference(bench::EulerTriple(own->R_dp_from_deck), bench::EulerTriple(run.truth_R_dp_from_deck[s][e])),
                   EulerAngleSigmas(own->R_dp_from_deck, own->covariance_deck));
    }
  }
  std::printf("\n%zu epochs: fused %d, single %d, invalid %d; heads left out: %d inconsistent, %d with too few stars, %d other\n",
              head_frames[0].size(), by_status[0], by_status[1], by_status[2], left_out[0], left_out[1], left_out[2]);
  const Vec3 rms = fused.Rms();
  const Vec3 sigma = fused.SigmaRms();
  const Vec3 z = fused.ZRms();
  std::printf("%-10s %10s %10s %10s\n", "fused", "heading", "pitch", "roll");
  std::printf("%-10s %10.3f %10.3f %10.3f   arcsec\n", "RMS error", rms.x(), rms.y(), rms.z());
  std::printf("%-10s %10.3f %10.3f %10.3f   arcsec\n", "RMS sigma", sigma.x(), sigma.y(), sigma.z());
  std::printf("%-10s %10.3f %10.3f %10.3f   (target 0.67-1.5)\n", "err/sigma", rms.x() / sigma.x(), rms.y() / sigma.y(),
              rms.z() / sigma.z());
  std::printf("%-10s %10.3f %10.3f %10.3f   RMS of error/sigma; %.2f %% of |z| beyond 3\n", "z", z.x(), z.y(), z.z(),
              100.0 * fused.beyond3 / std::max(1, 3 * fused.n));
  std::printf("\n%-10s %10s %10s %10s %8s   single head at its own frames, RMS error (sigma) arcsec\n", "head", "heading",
              "pitch", "roll", "frames");
  double weak_ratio = 1e9;
  for (std::size_t s = 0; s < heads.size(); ++s) {
    const Vec3 r = heads[s].Rms();
    const Vec3 g = heads[s].SigmaRms();
    std::printf("%-10s %4.2f (%4.2f) %4.2f (%4.2f) %4.2f (%4.2f) %8d\n", SensorIdName(ids[s]), r.x(), g.x(), r.y(), g.y(), r.z(),
                g.z(), heads[s].n);
    // The head's weak axis: its largest RMS error; fused on that axis.
    int weak = 0;
    r.maxCoeff(&weak);
    weak_ratio = std::min(weak_ratio, r[weak] / rms[weak]);
  }
  std::printf("best single head's weak axis / fused on that axis: %.1fx (target >= 5)\n", weak_ratio);
  for (const HeadPairAlignment& pair : last.alignment) {
    std::printf("head alignment %s-%s: %.2f\" over %d epochs (%s)\n", SensorIdName(pair.first), SensorIdName(pair.second),
                pair.angle_arcsec, pair.epochs, pair.reason.c_str());
  }
  std::sort(engine_us.begin(), engine_us.end());
  std::printf("engine per epoch on this run: median %.1f us\n", engine_us.empty() ? 0.0 : engine_us[engine_us.size() / 2]);
  std::printf("engine per epoch, 2 heads x 60 stars (synthetic): median %.1f us (target <= 50)\n", bench::SyntheticFusionMicroseconds(2, 60));
  return 0;
}
