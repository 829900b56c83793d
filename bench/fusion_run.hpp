// Shared by the fusion benchmarks (bench_fusion, bench_fusion_mc): every head of a dock
// scenario calibrated through the real pipeline, a sea scenario's heads through their
// pipelines, and the fusion engine run at the first head's epochs as `astrodeck fuse` runs it.
// Truth is handed to the callers for comparison only.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/fusion_engine.hpp"
#include "astrodeck/core/ship_motion.hpp"
#include "scenario_run.hpp"

namespace astrodeck::bench {

using FrameCallback = std::function<void(std::size_t sensor, const SimulatedFrame&, const FrameSolution&)>;

// The heads' specs as the ship's engineers would configure them from the scenario's truth: the
// clock's jitter (timestamp_sigma_s) and, when `mount_motion`, each head's motion in its mount
// (FusionHeadConfig mount_motion; characterised in dock). Heads beyond the config's are left.
inline void ConfigureHeadsAsCharacterised(const ScenarioConfig& sea, bool mount_motion, FusionConfig* config) {
  for (std::size_t s = 0; s < sea.sensors.size() && s < config->heads.size(); ++s) {
    FusionHeadConfig& head = config->heads[s];
    head.timestamp_sigma_s = sea.sensors[s].timestamp_jitter_s;
    if (!mount_motion) continue;
    head.mount_sigma_roll_arcsec = sea.sensors[s].mount_motion.sigma_roll_arcsec;
    head.mount_sigma_y_arcsec = sea.sensors[s].mount_motion.sigma_y_arcsec;
    head.mount_sigma_z_arcsec = sea.sensors[s].mount_motion.sigma_z_arcsec;
  }
}

// Calibrates every head of `dock` from all its frames against the scenario's attitude (the
// dock reference) and sets the calibrations in `engine` (when given). Returns them by head;
// false with the reason in *error when a calibration fails.
inline bool CalibrateDockHeads(const ScenarioConfig& dock, const StarCatalog& catalog, int frames, FusionEngine* engine,
                               std::map<SensorId, InstallationCalibration>* calibrations,
                               std::map<SensorId, CalibrationResult>* results, std::string* error,
                               const FrameCallback& on_frame = {}) {
  const ShipAttitudeAngles reference = ShipAttitudeAnglesFromDeg(dock.attitude);
  for (std::size_t s = 0; s < dock.sensors.size(); ++s) {
    std::vector<CalibrationFrame> input;
    int solved = 0;
    std::string first_failure;
    RunSensorFrames(dock, s, catalog, frames, [&](const SimulatedFrame& truth, const FrameSolution& solution) {
      input.push_back(CalibrationFrameFrom(solution, "frame " + std::to_string(truth.index), truth.stamp_utc));
      solved += solution.ok() ? 1 : 0;
      if (!solution.ok() && first_failure.empty()) first_failure = "frame " + std::to_string(truth.index) + ": " + solution.reason;
      if (on_frame) on_frame(s, truth, solution);
    });
    const CalibrationResult result = CalibrateInstallation(input, DpFromDeck(reference));
    const SensorId id = dock.sensors[s].sensor.id;
    if (!result.ok()) {
      *error = std::string("calibration of ") + SensorIdName(id) + " failed: " + result.reason + " (" +
               std::to_string(solved) + " of " + std::to_string(input.size()) + " frames solved" +
               (first_failure.empty() ? "" : "; first failure: " + first_failure) + ")";
      return false;
    }
    (*calibrations)[id] = MakeCalibration(id, result, reference, dock.sensors[s].sensor.refraction_model);
    if (results != nullptr) (*results)[id] = result;
    if (engine != nullptr) engine->SetCalibration((*calibrations)[id]);
  }
  return true;
}

// A sea scenario's heads through their pipelines: what fusion gets, and the truth.
struct SeaRun {
  std::vector<SensorId> heads;                     // scenario order
  std::vector<std::vector<HeadFrame>> frames;      // per head, every frame (no stars: not solved)
  // The true ship attitude at each frame's stamp (what a consumer of an attitude stamped so
  // should get: the true mid-exposure without the stamp's jitter).
  std::vector<std::vector<Mat3>> truth_R_dp_from_deck;
  std::vector<AngularRateSample> rates;            // the scenario's gyro, empty without one
};

inline SeaRun RunSeaHeads(const ScenarioConfig& sea, const StarCatalog& catalog, int frames, bool use_gyro,
                          const FrameCallback& on_frame = {}) {
  const ShipMotion motion(sea.attitude, sea.track);
  SeaRun run;
  run.frames.resize(sea.sensors.size());
  run.truth_R_dp_from_deck.resize(sea.sensors.size());
  for (std::size_t s = 0; s < sea.sensors.size(); ++s) {
    const SensorId id = sea.sensors[s].sensor.id;
    run.heads.push_back(id);
    RunSensorFrames(sea, s, catalog, frames, [&](const SimulatedFrame& t, const FrameSolution& solution) {
      run.truth_R_dp_from_deck[s].push_back(
          motion.DpFromDeckAt(t.t_s + static_cast<double>(t.stamp_unix_ns - t.utc_unix_ns) * 1e-9));
      run.frames[s].push_back(solution.ok() ? HeadFrameFrom(id, t.stamp_unix_ns, sea.exposure_s, solution)
                                            : HeadFrame{id, t.stamp_unix_ns, sea.exposure_s, {}});
      if (on_frame) on_frame(s, t, solution);
    });
  }
  if (use_gyro) {
    double duration_s = 0.0;
    for (const SimulatedSensorConfig& sensor : sea.sensors) {
      duration_s = std::max(duration_s, sensor.time_offset_s + sensor.frames / sea.frame_rate_hz);
    }
    for (const GyroSample& g : SimulateGyro(sea, duration_s + 0.5)) {
      run.rates.push_back({g.utc_unix_ns, g.omega_deck, g.sigma_rad_per_s * g.sigma_rad_per_s * Mat3::Identity()});
    }
  }
  return run;
}

// The engine at each of the first head's frames, with the other heads' nearest frames and the
// gyro fed as it would arrive live (up to 1 s ahead, as `fuse --rates`). on_epoch(e, input,
// epoch): e indexes the first head's frames; input[k] is the frame used for head k (input[0]
// the first head's; the others may be missing); engine_us the Fuse call's wall time.
inline void FuseAtFirstHeadEpochs(FusionEngine& engine, const SeaRun& run,
                                  const std::function<void(std::size_t e, const std::vector<HeadFrame>& input,
                                                           const FusionEpoch& epoch, double engine_us)>& on_epoch) {
  std::size_t next_rate = 0;
  for (std::size_t e = 0; e < run.frames[0].size(); ++e) {
    const std::int64_t epoch = run.frames[0][e].utc_unix_ns;
    std::vector<HeadFrame> input{run.frames[0][e]};
    for (std::size_t s = 1; s < run.frames.size(); ++s) {
      const long k = NearestFrameIndex(run.frames[s], epoch);
      if (k >= 0) input.push_back(run.frames[s][static_cast<std::size_t>(k)]);
    }
    while (next_rate < run.rates.size() && run.rates[next_rate].utc_unix_ns <= epoch + 1'000'000'000) {
      engine.AddAngularRate(run.rates[next_rate++]);
    }
    const auto start = std::chrono::steady_clock::now();
    const FusionEpoch fused = engine.Fuse(input);
    on_epoch(e, input, fused, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
  }
}

// Heading, pitch, roll of an attitude, and the difference of two such triples (wrapped).
inline Vec3 EulerTriple(const Mat3& R_dp_from_deck) {
  const ShipAttitudeAngles a = ShipAttitudeFromMatrix(R_dp_from_deck);
  return Vec3(a.heading_rad, a.pitch_rad, a.roll_rad);
}
inline Vec3 EulerDifference(const Vec3& a, const Vec3& b) {
  return Vec3(WrapPi(a.x() - b.x()), a.y() - b.y(), WrapPi(a.z() - b.z()));
}

// Median engine time per epoch (us) for `heads` heads (1-4: A1 astern, A2 to port, A3 ahead,
// A4 to starboard) with `stars` stars each, on synthetic exact geometry: the ship rolling,
// each head 50 ms after the previous one.
inline double SyntheticFusionMicroseconds(int heads, int stars) {
  FusionConfig config;
  config.heads.clear();
  const InstallationAngles installations[4] = {{185.1 * kDegToRad, 39.4 * kDegToRad, 0.0},
                                               {274.9 * kDegToRad, 35.1 * kDegToRad, 0.0},
                                               {5.0 * kDegToRad, 40.0 * kDegToRad, 0.0},
                                               {95.0 * kDegToRad, 35.0 * kDegToRad, 0.0}};
  for (int h = 0; h < heads; ++h) config.heads.push_back({static_cast<SensorId>(h + 1), ""});
  FusionEngine engine(config);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> offset(-4.0 * kDegToRad, 4.0 * kDegToRad);
  for (int h = 0; h < heads; ++h) {
    InstallationCalibration c;
    c.sensor = static_cast<SensorId>(h + 1);
    c.R_deck_from_sensor = DeckFromSensor(installations[h]);
    c.angles = installations[h];
    c.covariance_sensor = 1e-12 * Mat3::Identity();
    engine.SetCalibration(c);
  }
  std::vector<double> us;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.1 * k;
    std::vector<HeadFrame> frames;
    for (int h = 0; h < heads; ++h) {
      const double th = t - 0.05 * h / std::max(1, heads - 1);
      const Mat3 R_ship = DpFromDeck({0.5 + 0.001 * th, 0.01 * std::sin(th), 0.08 * std::cos(0.57 * th)});
      HeadFrame frame{static_cast<SensorId>(h + 1), static_cast<std::int64_t>(std::llround(th * 1e9)), 0.05, {}};
      const Mat3 R_dp_from_sensor = R_ship * DeckFromSensor(installations[h]);
      for (int i = 0; i < stars; ++i) {
        const Vec3 w = Vec3(1.0, offset(rng), offset(rng)).normalized();
        frame.stars.push_back({static_cast<std::uint32_t>(i), w, R_dp_from_sensor * w, 5e-6});
      }
      frames.push_back(std::move(frame));
    }
    const auto start = std::chrono::steady_clock::now();
    const FusionEpoch epoch = engine.Fuse(frames);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
    if (!epoch.ship.valid()) std::fprintf(stderr, "synthetic epoch %d: %s\n", k, epoch.ship.reason.c_str());
  }
  std::sort(us.begin() + 20, us.end());  // the first epochs fill the motion history
  return us[20 + (us.size() - 20) / 2];
}

}  // namespace astrodeck::bench
