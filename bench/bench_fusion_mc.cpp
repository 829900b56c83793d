// Monte Carlo of the fused ship attitude against the Cramer-Rao bound (issue 17 part 3,
// docs/results.md). Each run is one ship: both heads installed near their design angles,
// calibrated on a dock night at a random site and time, then a sea run at another random
// site, time, heading and sea state, every frame rendered and through the real pipelines,
// calibration and fusion engine, as bench_fusion does for the bundled scenarios.
//
// The bound (core/cramer_rao.hpp) comes from what the simulator rendered: every star's pixel
// information from its noise-free image (shot, read, ADC noise, the PSF and the trail), the
// seeing per star, each head's motion in its mount, the calibration's own bound (from the
// dock night's frames the same way, with the mount motion's correlation), and the gyro's
// noise over the heads' exposure offset. At each fused epoch, per axis: the fused error
// against truth, the bound's sigma, the sigma the fusion reported. The bound is given over all
// rendered stars and over the stars the pipeline identified and used.
//
// Usage: astrodeck_bench_fusion_mc [--runs N=50] [--noise bundled|paper] [--frames N=100]
//          [--dock-frames N=100] [--seed S=1] [--truth-refraction paper|erfa]
//          [--csv FILE] [--svg FILE] [--markdown FILE (appended)] [--run K]
//          [--mount-motion known|unknown]   (the fusion config is told each head's mount motion,
//          as characterised in dock, or not)
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "astrodeck/core/cramer_rao.hpp"
#include "astrodeck/io/catalog_file.hpp"
#include "astrodeck/report/svg_plot.hpp"
#include "fusion_run.hpp"

namespace astrodeck {
namespace {

struct Options {
  int runs = 50;
  std::string noise = "bundled";
  int frames = 100;
  int dock_frames = 100;
  std::uint64_t seed = 1;
  std::string truth_refraction;  // empty: the scenario's
  std::string csv, svg, markdown;
  int only_run = -1;  // --run K: that run alone (the draws of the others are still made)
  bool mount_unknown = false;  // --mount-motion unknown: fusion not told the heads' mount motion
};

[[noreturn]] void Usage(int code) {
  std::fprintf(code == 0 ? stdout : stderr,
               "usage: astrodeck_bench_fusion_mc [--runs N=50 (1-10000)] [--noise bundled|paper] [--frames N=100 (10-10000)]\n"
               "         [--dock-frames N=100 (10-10000)] [--seed S=1] [--truth-refraction paper|erfa]\n"
               "         [--csv FILE] [--svg FILE] [--markdown FILE (appended)] [--run K (that run alone)]\n"
               "         [--mount-motion known|unknown (fusion told each head's motion in its mount, default known)]\n"
               "  bundled: paper-dock.yaml and at-sea.yaml's noise; paper: paper-dock-real.yaml and at-sea-real.yaml's\n"
               "  (3\" seeing, 10 %% scintillation, the heads moving in their mounts)\n");
  std::exit(code);
}

int IntArg(const char* name, const char* text, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < lo || v > hi) {
    std::fprintf(stderr, "%s: '%s' is not an integer in [%d, %d]\n", name, text, lo, hi);
    std::exit(2);
  }
  return static_cast<int>(v);
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") Usage(0);
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s: needs a value\n", a.c_str());
      Usage(2);
    }
    const char* v = argv[++i];
    if (a == "--runs") o.runs = IntArg("--runs", v, 1, 10000);
    else if (a == "--frames") o.frames = IntArg("--frames", v, 10, 10000);
    else if (a == "--dock-frames") o.dock_frames = IntArg("--dock-frames", v, 10, 10000);
    else if (a == "--seed") o.seed = static_cast<std::uint64_t>(IntArg("--seed", v, 0, 1 << 30));
    else if (a == "--noise") o.noise = v;
    else if (a == "--run") o.only_run = IntArg("--run", v, 0, 9999);
    else if (a == "--mount-motion") {
      if (std::string(v) != "known" && std::string(v) != "unknown") {
        std::fprintf(stderr, "--mount-motion: '%s' is not known or unknown\n", v);
        std::exit(2);
      }
      o.mount_unknown = std::string(v) == "unknown";
    }
    else if (a == "--truth-refraction") o.truth_refraction = v;
    else if (a == "--csv") o.csv = v;
    else if (a == "--svg") o.svg = v;
    else if (a == "--markdown") o.markdown = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      Usage(2);
    }
  }
  if (o.noise != "bundled" && o.noise != "paper") {
    std::fprintf(stderr, "--noise: '%s' is not bundled or paper\n", o.noise.c_str());
    std::exit(2);
  }
  return o;
}

// Per-axis sums over epochs (heading, pitch, roll; radians in, arcsec out).
struct AxisStats {
  Vec3 error2 = Vec3::Zero(), bound2 = Vec3::Zero(), used2 = Vec3::Zero(), weighted2 = Vec3::Zero(),
       sigma2 = Vec3::Zero(), z2 = Vec3::Zero();
  int beyond3 = 0, n = 0;
  void Add(const Vec3& error, const Vec3& bound, const Vec3& used, const Vec3& weighted, const Vec3& sigma) {
    error2 += error.cwiseProduct(error);
    bound2 += bound.cwiseProduct(bound);
    used2 += used.cwiseProduct(used);
    weighted2 += weighted.cwiseProduct(weighted);
    sigma2 += sigma.cwiseProduct(sigma);
    const Vec3 z = error.cwiseQuotient(sigma);
    z2 += z.cwiseProduct(z);
    beyond3 += static_cast<int>((z.cwiseAbs().array() > 3.0).count());
    ++n;
  }
  static Vec3 Rms(const Vec3& sum2, int count) { return (sum2 / std::max(count, 1)).cwiseSqrt() * kRadToArcsec; }
  Vec3 Error() const { return Rms(error2, n); }
  Vec3 Bound() const { return Rms(bound2, n); }
  Vec3 Used() const { return Rms(used2, n); }
  Vec3 Weighted() const { return Rms(weighted2, n); }
  Vec3 Sigma() const { return Rms(sigma2, n); }
  Vec3 Z() const { return (z2 / std::max(n, 1)).cwiseSqrt(); }
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min(q * static_cast<double>(v.size()), static_cast<double>(v.size() - 1)))];
}

// One frame's stars as the bound sees them: each truth star's information about the sensor
// attitude (sensor axes), by HIP number.
struct FrameBound {
  std::vector<std::pair<std::uint32_t, Mat3>> stars;
  std::vector<Mat2> position;  // per star: its pixel position's information (px^-2)
  Mat3 All() const {
    Mat3 sum = Mat3::Zero();
    for (const auto& star : stars) sum += star.second;
    return sum;
  }
  Mat3 Used(const HeadFrame& frame) const {
    Mat3 sum = Mat3::Zero();
    for (const FusionStar& used : frame.stars) {
      for (const auto& star : stars) {
        if (star.first == used.hip) sum += star.second;
      }
    }
    return sum;
  }
};

FrameBound BoundOfFrame(const ScenarioConfig& scenario, std::size_t s, const SimulatedFrame& frame) {
  const SensorConfig& sensor = scenario.sensors[s].sensor;
  const PinholeCamera camera(sensor.camera);
  FrameBound out;
  for (const TruthStar& star : frame.stars) {
    const Mat2 position = StarPositionInformation(&frame.render.stars[star.first_track], star.track_count,
                                                  frame.render.transparency, scenario.imaging, scenario.exposure_s,
                                                  sensor.camera.width_px, sensor.camera.height_px);
    out.position.push_back(position);
    out.stars.emplace_back(star.hip, StarAttitudeInformation(camera, star.pixel, position,
                                                             scenario.seeing_sigma_arcsec * kArcsecToRad));
  }
  return out;
}

// The identified stars' centroids against truth (the seeing-displaced mid-exposure image)
// in units of their pixel Cramer-Rao sigma, by centroid method and sensor axis: where the
// pipeline loses information.
struct CentroidEfficiency {
  double z2[4][2] = {};
  std::vector<double> abs_z[4][2];  // for the robust sigma (1.4826 median |z|), which the RMS's tail hides
  double reported2[4] = {};  // (reported sigma / bound sigma)^2, across
  int n[4] = {};
  void Add(const SimulatedFrame& frame, const FrameBound& bound, const FrameSolution& solution, double plate_rad_per_px,
           double seeing_px) {
    for (const ObservedStar& star : solution.stars) {
      for (std::size_t i = 0; i < frame.stars.size(); ++i) {
        if (frame.stars[i].hip != star.hip) continue;
        const Mat2& information = bound.position[i];
        if (!(information.determinant() > 0.0)) break;
        // The bound's principal axes: across (the smaller sigma, across a trail) and along.
        const Eigen::SelfAdjointEigenSolver<Mat2> axes(information.inverse());
        const int m = static_cast<int>(solution.extraction.stars[star.detection_index].method);
        // The trail's light-weighted mean position (where an unbiased centroid lands; a curved
        // trail's differs from the mid-exposure image).
        double col = 0.0, row = 0.0, electrons = 0.0;
        for (std::size_t t = frame.stars[i].first_track; t < frame.stars[i].first_track + frame.stars[i].track_count; ++t) {
          const StarTrack& track = frame.render.stars[t];
          col += 0.5 * (track.start.col_px + track.end.col_px) * track.electrons;
          row += 0.5 * (track.start.row_px + track.end.row_px) * track.electrons;
          electrons += track.electrons;
        }
        const Eigen::Vector2d d(star.centroid.col_px - col / electrons, star.centroid.row_px - row / electrons);
        for (int a = 0; a < 2; ++a) {
          const double along_axis = axes.eigenvectors().col(a).dot(d);
          z2[m][a] += along_axis * along_axis / axes.eigenvalues()[a];
          abs_z[m][a].push_back(std::abs(along_axis) / std::sqrt(axes.eigenvalues()[a]));
        }
        const double across = std::sqrt(axes.eigenvalues()[0] + seeing_px * seeing_px);
        const double reported = star.sigma_rad / plate_rad_per_px;
        reported2[m] += reported * reported / (across * across);
        ++n[m];
        break;
      }
    }
  }
};

bool Invertible(const Mat3& information) { return information.determinant() > 0.0 && std::isfinite(information.determinant()); }

Vec3 MountVariance(const MountMotionConfig& mount) {
  const Vec3 sigma = Vec3(mount.sigma_roll_arcsec, mount.sigma_y_arcsec, mount.sigma_z_arcsec) * kArcsecToRad;
  return sigma.cwiseProduct(sigma);
}

// The run's random ship, night and sea.
void Randomise(std::mt19937_64& rng, int run, std::uint64_t seed, ScenarioConfig* dock, ScenarioConfig* sea) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto between = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  auto site = [&](ScenarioConfig* s) {
    s->track.start.latitude_deg = between(-60.0, 60.0);
    s->track.start.longitude_deg = between(-180.0, 180.0);
    // 2010-2024.
    s->start_utc = UtcFromUnixNs(1262304000000000000LL + static_cast<std::int64_t>(u(rng) * 4.7e17));
    s->attitude.heading_deg = between(0.0, 360.0);
  };
  site(dock);
  site(sea);
  dock->seed = seed * 1000003ULL + static_cast<std::uint64_t>(run);
  sea->seed = dock->seed + 500000ULL;
  sea->track.course_deg = sea->attitude.heading_deg;
  sea->track.speed_mps = between(0.0, 10.0);
  // A sea state: roll 1-8 deg at 8-14 s plus a 0-2 deg swell at 5-7 s, pitch 0.5-3 deg at
  // 6-9 s, yaw 0.1-0.8 deg at 10-20 s, random phases.
  sea->attitude.pitch_deg = between(-0.5, 0.5);
  sea->attitude.roll_deg = between(-0.5, 0.5);
  sea->attitude.roll_terms = {{between(1.0, 8.0), between(8.0, 14.0), between(0.0, 360.0)},
                              {between(0.0, 2.0), between(5.0, 7.0), between(0.0, 360.0)}};
  sea->attitude.pitch_terms = {{between(0.5, 3.0), between(6.0, 9.0), between(0.0, 360.0)}};
  sea->attitude.heading_terms = {{between(0.1, 0.8), between(10.0, 20.0), between(0.0, 360.0)}};
  // The heads: within 0.5 deg of their design azimuth and elevation, 0.3 deg in roll; the same
  // ship in dock and at sea.
  for (std::size_t s = 0; s < dock->sensors.size(); ++s) {
    const InstallationAnglesDeg& design = dock->sensors[s].sensor.design_installation;
    InstallationAnglesDeg truth{design.azimuth_deg + between(-0.5, 0.5), design.elevation_deg + between(-0.5, 0.5),
                                design.roll_deg + between(-0.3, 0.3)};
    dock->sensors[s].true_installation = truth;
    sea->sensors[s].true_installation = truth;
  }
}

}  // namespace
}  // namespace astrodeck

int main(int argc, char** argv) {
  using namespace astrodeck;
  const Options options = Parse(argc, argv);
  const io::Loaded<StarCatalog> catalog = io::LoadCatalog(std::string(ASTRODECK_SOURCE_DIR) + "/data/hipparcos_nav_v75.csv");
  if (!catalog.ok()) {
    std::fputs(catalog.ErrorText().c_str(), stderr);
    return 1;
  }
  const std::string dir = std::string(ASTRODECK_SOURCE_DIR) + "/config/scenarios/";
  const bool paper = options.noise == "paper";
  ScenarioConfig dock_base = bench::LoadScenarioOrDie(dir + (paper ? "paper-dock-real.yaml" : "paper-dock.yaml"));
  ScenarioConfig sea_base = bench::LoadScenarioOrDie(dir + (paper ? "at-sea-real.yaml" : "at-sea.yaml"));
  for (ScenarioConfig* s : {&dock_base, &sea_base}) {
    if (!options.truth_refraction.empty() &&
        !ParseRefractionModel(options.truth_refraction.c_str(), &s->truth_refraction_model)) {
      std::fprintf(stderr, "--truth-refraction: %s\n", kRefractionModelAllowed);
      return 2;
    }
  }
  for (SimulatedSensorConfig& sensor : dock_base.sensors) sensor.frames = options.dock_frames;
  for (SimulatedSensorConfig& sensor : sea_base.sensors) sensor.frames = options.frames;

  std::FILE* csv = nullptr;
  if (!options.csv.empty()) {
    csv = std::fopen(options.csv.c_str(), "w");
    if (csv == nullptr) {
      std::fprintf(stderr, "--csv: cannot write %s\n", options.csv.c_str());
      return 2;
    }
    std::fprintf(csv,
                 "run,epoch,error_heading_arcsec,error_pitch_arcsec,error_roll_arcsec,bound_heading_arcsec,"
                 "bound_pitch_arcsec,bound_roll_arcsec,bound_used_heading_arcsec,bound_used_pitch_arcsec,"
                 "bound_used_roll_arcsec,sigma_heading_arcsec,sigma_pitch_arcsec,sigma_roll_arcsec\n");
  }

  std::mt19937_64 rng(options.seed);
  AxisStats all;
  std::vector<Vec3> run_ratio;      // per run: RMS error / RMS bound, per axis
  std::vector<Vec3> run_ratio_used;
  std::vector<double> plot_x[3], plot_z[3], run_x, run_line[3];
  int failed_runs = 0, epochs_total = 0, epochs_fused = 0;
  // Epochs not scored (the bound assumes both heads): a head left out as inconsistent with the
  // other (where the large errors would be), or with too few stars (clouds), or invalid.
  int left_out_inconsistent = 0, left_out_few_stars = 0, epochs_invalid = 0;
  std::string failures;  // "run K: why", one per line
  // The calibrations against their own bound (sensor axes: roll, cross Y, cross Z), per head.
  std::map<SensorId, std::pair<Vec3, Vec3>> calibration_stats;  // sum error^2, sum bound^2
  std::map<SensorId, int> calibration_count;
  CentroidEfficiency dock_centroids, sea_centroids;
  for (int run = 0; run < options.runs; ++run) {
    ScenarioConfig dock = dock_base, sea = sea_base;
    Randomise(rng, run, options.seed, &dock, &sea);
    if (options.only_run >= 0 && run != options.only_run) continue;
    const std::size_t heads = dock.sensors.size();

    // 1. The dock night: calibrations, and each calibration's bound from the same frames.
    std::vector<std::vector<double>> dock_times(heads);
    std::vector<std::vector<Mat3>> dock_informations(heads);
    FusionConfig config;
    bench::ConfigureHeadsAsCharacterised(sea, !options.mount_unknown, &config);
    FusionEngine engine(config);
    std::map<SensorId, InstallationCalibration> calibrations;
    std::string error;
    const bool calibrated = bench::CalibrateDockHeads(
        dock, catalog.value, 0, &engine, &calibrations, nullptr, &error,
        [&](std::size_t s, const SimulatedFrame& frame, const FrameSolution& solution) {
          const FrameBound bound = BoundOfFrame(dock, s, frame);
          const double plate = PinholeCamera(dock.sensors[s].sensor.camera).PlateScaleArcsecPerPx();
          dock_centroids.Add(frame, bound, solution, plate * kArcsecToRad, dock.seeing_sigma_arcsec / plate);
          const Mat3 information = bound.All();
          // A frame whose stars do not fix all three axes (clouded: under two stars) is left out;
          // the little it says across would lower the bound slightly.
          if (!Invertible(information)) return;
          dock_times[s].push_back(frame.t_s);
          dock_informations[s].push_back(information);
        });
    if (!calibrated) {
      std::fprintf(stderr, "\nrun %d: %s\n", run, error.c_str());
      failures += "  run " + std::to_string(run) + ": " + error + "\n";
      ++failed_runs;
      continue;
    }
    std::vector<Mat3> calibration_bound(heads), R_deck_from_sensor(heads);
    for (std::size_t s = 0; s < heads; ++s) {
      const MountMotionConfig& mount = dock.sensors[s].mount_motion;
      calibration_bound[s] = CalibrationBound(dock_times[s], dock_informations[s], MountVariance(mount).cwiseSqrt(),
                                              mount.correlation_time_s);
      R_deck_from_sensor[s] = DeckFromSensor(InstallationAnglesFromDeg(dock.sensors[s].true_installation));
      const SensorId id = dock.sensors[s].sensor.id;
      const Vec3 e = LogRotation(R_deck_from_sensor[s].transpose() * calibrations.at(id).R_deck_from_sensor);
      if (calibration_count[id]++ == 0) calibration_stats[id] = {Vec3::Zero(), Vec3::Zero()};
      calibration_stats[id].first += e.cwiseProduct(e);
      calibration_stats[id].second += calibration_bound[s].diagonal();
    }

    // 2. The sea run, with each frame's bound.
    std::vector<std::vector<FrameBound>> sea_bounds(heads);
    const bench::SeaRun sea_run = bench::RunSeaHeads(
        sea, catalog.value, 0, sea.gyro.enabled,
        [&](std::size_t s, const SimulatedFrame& frame, const FrameSolution& solution) {
          sea_bounds[s].push_back(BoundOfFrame(sea, s, frame));
          const double plate = PinholeCamera(sea.sensors[s].sensor.camera).PlateScaleArcsecPerPx();
          sea_centroids.Add(frame, sea_bounds[s].back(), solution, plate * kArcsecToRad, sea.seeing_sigma_arcsec / plate);
        });
    const ShipMotion motion(sea.attitude, sea.track);

    // 3. Fusion at A1's epochs, against truth and the bound.
    AxisStats this_run;
    bench::FuseAtFirstHeadEpochs(engine, sea_run, [&](std::size_t e, const std::vector<HeadFrame>& input,
                                                      const FusionEpoch& epoch, double) {
      ++epochs_total;
      if (epoch.ship.status == FusionStatus::kInvalid) ++epochs_invalid;
      for (const HeadContribution& c : epoch.ship.heads) {
        if (c.used) continue;
        if (c.reason.find("inconsistent") != std::string::npos) ++left_out_inconsistent;
        else if (c.reason.find("stars <") != std::string::npos) ++left_out_few_stars;
      }
      if (epoch.ship.status != FusionStatus::kFused) return;
      ++epochs_fused;
      const Mat3& R_true = sea_run.truth_R_dp_from_deck[0][e];
      const double t_epoch_s = static_cast<double>(input[0].utc_unix_ns - UnixNsFromUtc(sea.start_utc)) * 1e-9;
      const Vec3 omega_deck =
          LogRotation(motion.DpFromDeckAt(t_epoch_s - 1e-3).transpose() * motion.DpFromDeckAt(t_epoch_s + 1e-3)) / 2e-3;
      std::vector<HeadBoundInput> bound_heads, used_heads;
      for (std::size_t s = 0; s < heads; ++s) {
        const HeadFrame* frame = nullptr;
        long k = -1;
        for (const HeadFrame& f : input) {
          if (f.head == sea_run.heads[s]) frame = &f;
        }
        if (frame == nullptr) continue;
        k = s == 0 ? static_cast<long>(e) : NearestFrameIndex(sea_run.frames[s], input[0].utc_unix_ns);
        if (k < 0) continue;
        const FrameBound& fb = sea_bounds[s][static_cast<std::size_t>(k)];
        HeadBoundInput head;
        head.R_deck_from_sensor = R_deck_from_sensor[s];
        head.common_covariance_sensor =
            calibration_bound[s] + Mat3(MountVariance(sea.sensors[s].mount_motion).asDiagonal());
        // Time alignment: the stamp's jitter at the ship's rate, and the gyro's white noise
        // integrated over the offset to the epoch (variance sigma^2 |dt| / rate).
        const double jitter = sea.sensors[s].timestamp_jitter_s;
        head.common_covariance_deck = jitter * jitter * omega_deck * omega_deck.transpose();
        if (sea.gyro.enabled) {
          const double dt = std::abs(static_cast<double>(frame->utc_unix_ns - input[0].utc_unix_ns)) * 1e-9;
          const double g = sea.gyro.noise_arcsec_per_s * kArcsecToRad;
          head.common_covariance_deck += g * g * dt / sea.gyro.rate_hz * Mat3::Identity();
        }
        head.information_sensor = fb.All();
        bound_heads.push_back(head);
        head.information_sensor = fb.Used(*frame);
        used_heads.push_back(head);
      }
      Mat3 used_sum = Mat3::Zero();
      for (const HeadBoundInput& h : used_heads) used_sum += h.R_deck_from_sensor * h.information_sensor * h.R_deck_from_sensor.transpose();
      if (bound_heads.size() < 2 || !Invertible(used_sum)) return;
      const Vec3 bound = EulerAngleSigmas(R_true, FusedAttitudeBound(bound_heads, Mat3::Zero()));
      const Vec3 used = EulerAngleSigmas(R_true, FusedAttitudeBound(used_heads, Mat3::Zero()));
      const Vec3 weighted = EulerAngleSigmas(R_true, FusedStarWeightedCovariance(used_heads, Mat3::Zero()));
      const Vec3 err = bench::EulerDifference(bench::EulerTriple(epoch.ship.R_dp_from_deck), bench::EulerTriple(R_true));
      all.Add(err, bound, used, weighted, epoch.ship.sigma_rad);
      this_run.Add(err, bound, used, weighted, epoch.ship.sigma_rad);
      for (int a = 0; a < 3; ++a) {
        plot_x[a].push_back(run + static_cast<double>(e) / static_cast<double>(sea_run.frames[0].size()));
        plot_z[a].push_back(err[a] / bound[a]);
      }
      if (csv != nullptr) {
        const Vec3 es = err * kRadToArcsec, bs = bound * kRadToArcsec, us = used * kRadToArcsec,
                   ss = epoch.ship.sigma_rad * kRadToArcsec;
        std::fprintf(csv, "%d,%zu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", run, e, es.x(), es.y(),
                     es.z(), bs.x(), bs.y(), bs.z(), us.x(), us.y(), us.z(), ss.x(), ss.y(), ss.z());
      }
    });
    if (this_run.n > 0) {
      run_ratio.push_back(this_run.Error().cwiseQuotient(this_run.Bound()));
      run_ratio_used.push_back(this_run.Error().cwiseQuotient(this_run.Used()));
      run_x.push_back(run + 0.5);
      for (int a = 0; a < 3; ++a) run_line[a].push_back(run_ratio.back()[a]);
    }
    std::fprintf(stderr, "\rrun %d / %d: ratio %.2f %.2f %.2f   ", run + 1, options.runs,
                 run_ratio.empty() ? 0.0 : run_ratio.back().x(), run_ratio.empty() ? 0.0 : run_ratio.back().y(),
                 run_ratio.empty() ? 0.0 : run_ratio.back().z());
  }
  std::fprintf(stderr, "\n");
  if (csv != nullptr) std::fclose(csv);
  if (all.n == 0) {
    std::fprintf(stderr, "no fused epoch\n");
    return 1;
  }

  // The report.
  const Vec3 err = all.Error(), bound = all.Bound(), used = all.Used(), weighted = all.Weighted(), sigma = all.Sigma(),
             z = all.Z();
  std::vector<double> ratio_axis[3];
  for (const Vec3& r : run_ratio) {
    for (int a = 0; a < 3; ++a) ratio_axis[a].push_back(r[a]);
  }
  char text[8192];
  int at = std::snprintf(text, sizeof text,
                         "%d runs (%d failed), %s noise, truth refraction %s, mount motion %s to fusion: %d dock "
                         "frames and %d sea frames per head "
                         "each; %d of %d epochs fused and scored (not scored: a head left out as inconsistent %d, "
                         "with too few stars %d; invalid %d)\n"
                         "                                     heading    pitch     roll   (arcsec)\n",
                         options.runs, failed_runs, options.noise.c_str(), RefractionModelName(sea_base.truth_refraction_model),
                         options.mount_unknown ? "unknown" : "known", options.dock_frames, options.frames, epochs_fused, epochs_total, left_out_inconsistent,
                         left_out_few_stars, epochs_invalid);
  auto row = [&](const char* name, const Vec3& v) {
    at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at), "  %-33s", name);
    for (int a = 0; a < 3; ++a) at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at), "%9.3f", v[a]);
    at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at), "\n");
  };
  row("RMS fused error", err);
  row("RMS Cramer-Rao sigma (all stars)", bound);
  row("  ratio (goal <= 1.2)", err.cwiseQuotient(bound));
  row("RMS bound over the stars used", used);
  row("  ratio", err.cwiseQuotient(used));
  row("star-weighted, the bound's weights", weighted);
  row("RMS reported sigma", sigma);
  row("  error / reported sigma", err.cwiseQuotient(sigma));
  row("  RMS of error / sigma per epoch", z);
  Vec3 median, p90, worst;
  for (int a = 0; a < 3; ++a) {
    median[a] = Quantile(ratio_axis[a], 0.5);
    p90[a] = Quantile(ratio_axis[a], 0.9);
    worst[a] = Quantile(ratio_axis[a], 1.0);
  }
  row("per-run ratio to the bound: median", median);
  row("  90 %", p90);
  row("  largest", worst);
  at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at),
                      "  |error / reported sigma| beyond 3: %.2f %% of %d epoch-axes\n",
                      100.0 * all.beyond3 / std::max(1, 3 * all.n), 3 * all.n);
  at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at),
                      "calibration error against its bound (sensor axes roll X / cross Y / cross Z, RMS arcsec):\n");
  for (const auto& [id, sums] : calibration_stats) {
    const int n = calibration_count[id];
    const Vec3 e = (sums.first / n).cwiseSqrt() * kRadToArcsec, b = (sums.second / n).cwiseSqrt() * kRadToArcsec;
    at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at),
                        "  %s: error %.3f / %.3f / %.3f, bound %.3f / %.3f / %.3f, ratio %.2f / %.2f / %.2f\n",
                        SensorIdName(id), e.x(), e.y(), e.z(), b.x(), b.y(), b.z(), e.x() / b.x(), e.y() / b.y(),
                        e.z() / b.z());
  }
  const char* methods[4] = {"weighted", "gaussian fit", "streak fit", "moments"};
  for (const auto& [name, c] : {std::pair<const char*, const CentroidEfficiency*>{"dock", &dock_centroids}, {"sea", &sea_centroids}}) {
    at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at),
                        "centroids in %s, error / pixel Cramer-Rao sigma across / along: RMS, robust (1.4826 median |z|); "
                        "reported sigma across / bound with seeing:\n", name);
    for (int m = 0; m < 4; ++m) {
      if (c->n[m] == 0) continue;
      at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at),
                          "    %-13s %6d stars: RMS %.2f / %.2f, robust %.2f / %.2f; reported %.2f\n", methods[m], c->n[m],
                          std::sqrt(c->z2[m][0] / c->n[m]), std::sqrt(c->z2[m][1] / c->n[m]),
                          1.4826 * Quantile(c->abs_z[m][0], 0.5), 1.4826 * Quantile(c->abs_z[m][1], 0.5),
                          std::sqrt(c->reported2[m] / c->n[m]));
    }
  }
  if (!failures.empty()) {
    at += std::snprintf(text + at, sizeof text - static_cast<std::size_t>(at), "runs without a sea run:\n%s", failures.c_str());
  }
  std::fputs(text, stdout);

  if (!options.svg.empty()) {
    std::vector<report::SvgPanel> panels;
    const char* names[3] = {"heading", "pitch", "roll"};
    for (int a = 0; a < 3; ++a) {
      report::SvgPanel panel;
      panel.title = std::string(names[a]) + ": fused error / Cramer-Rao sigma, epochs (every k-th, all beyond 3; red: beyond 6, at 6)";
      // About 1000 points per panel (the file stays small): every k-th epoch and every one
      // beyond 3; the tail clipped at +-6 so the core shows.
      constexpr double kClip = 6.0;
      const std::size_t step = std::max<std::size_t>(1, plot_x[a].size() / 1000);
      for (std::size_t i = 0; i < plot_x[a].size(); ++i) {
        if (i % step != 0 && std::abs(plot_z[a][i]) <= 3.0) continue;
        panel.x.push_back(plot_x[a][i]);
        panel.y.push_back(std::clamp(plot_z[a][i], -kClip, kClip));
        panel.highlight.push_back(std::abs(plot_z[a][i]) > kClip);
      }
      panel.band = 1.0;
      panel.name = "epochs";
      panel.series.push_back({"each run's RMS ratio", "#e67e22", run_x, run_line[a]});
      panels.push_back(panel);
    }
    const std::string svg = report::SvgStripChart(
        "Fused attitude against the Cramer-Rao bound, " + options.noise + " noise, " + std::to_string(options.runs) + " runs",
        "run", panels);
    std::FILE* out = std::fopen(options.svg.c_str(), "w");
    if (out == nullptr || std::fwrite(svg.data(), 1, svg.size(), out) != svg.size() || std::fclose(out) != 0) {
      std::fprintf(stderr, "--svg: cannot write %s\n", options.svg.c_str());
      return 1;
    }
  }
  if (!options.markdown.empty()) {
    std::FILE* out = std::fopen(options.markdown.c_str(), "a");
    if (out == nullptr) {
      std::fprintf(stderr, "--markdown: cannot append to %s\n", options.markdown.c_str());
      return 1;
    }
    const Vec3 ratio = err.cwiseQuotient(bound), ratio_used = err.cwiseQuotient(used), honest = err.cwiseQuotient(sigma);
    std::fprintf(out,
                 "| %s noise, %d runs, %d fused epochs | heading | pitch | roll |\n|---|---|---|---|\n"
                 "| RMS fused error | %.3f\" | %.3f\" | %.3f\" |\n"
                 "| RMS Cramer-Rao sigma, all rendered stars | %.3f\" | %.3f\" | %.3f\" |\n"
                 "| **ratio to the bound** (goal <= 1.2) | **%.2f** | **%.2f** | **%.2f** |\n"
                 "| per-run ratio: median / 90 %% / largest | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f |\n"
                 "| bound over the stars the pipeline used | %.3f\" | %.3f\" | %.3f\" |\n"
                 "| ratio to that bound | %.2f | %.2f | %.2f |\n"
                 "| star-weighted joint solve (the bound's star weights, heads' common errors as they come) | %.3f\" | %.3f\" | %.3f\" |\n"
                 "| RMS reported sigma; error / sigma | %.3f\"; %.2f | %.3f\"; %.2f | %.3f\"; %.2f |\n\n",
                 options.noise.c_str(), options.runs - failed_runs, all.n, err.x(), err.y(), err.z(), bound.x(), bound.y(),
                 bound.z(), ratio.x(), ratio.y(), ratio.z(), median.x(), p90.x(), worst.x(), median.y(), p90.y(), worst.y(),
                 median.z(), p90.z(), worst.z(), used.x(), used.y(), used.z(), ratio_used.x(), ratio_used.y(),
                 ratio_used.z(), weighted.x(), weighted.y(), weighted.z(), sigma.x(), honest.x(), sigma.y(), honest.y(),
                 sigma.z(), honest.z());
    std::fprintf(out, "The bench's whole summary (`astrodeck_bench_fusion_mc --runs %d --noise %s`):\n\n```text\n%s```\n\n",
                 options.runs, options.noise.c_str(), text);
    std::fclose(out);
  }
  return 0;
}
