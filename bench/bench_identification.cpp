// Lost-in-space identification with the real catalog and the paper's A1 sensor
// (CameraConfig{} defaults), magnitude limit 6.5: random pointings, 2" centroid noise,
// with and without 5 false objects. Reports the success rate over pointings with >= 5
// catalog stars in the field, the wrong-attitude rate (ok but > 300" off or any wrong HIP) and
// the median / 99th-percentile identification time, single thread.
//
// Usage: astrodeck_bench_identification [pointings=2000] [seed=1] [max_false_match_probability]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/identification.hpp"
#include "astrodeck/io/catalog_file.hpp"

namespace astrodeck {
namespace {

Mat3 RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

void Run(const IdentificationDatabase& db, const PinholeCamera& camera, int pointings,
         int false_objects, std::uint64_t seed, const IdentificationConfig& config) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double noise_px = 2.0 / camera.PlateScaleArcsecPerPx();
  std::normal_distribution<double> noise(0.0, noise_px);
  int eligible = 0, ok = 0, wrong = 0, ok_all = 0, wrong_all = 0;
  int status_counts[4] = {0, 0, 0, 0};
  std::vector<double> times_ms;
  std::vector<double> errors;
  for (int t = 0; t < pointings; ++t) {
    const Mat3 R_icrs_from_sensor = RandomRotation(rng);
    const Mat3 R_sensor_from_icrs = R_icrs_from_sensor.transpose();
    std::vector<DetectedStar> dets;
    std::vector<std::uint32_t> truth;
    for (const IdentificationStar& s : db.stars) {
      const Vec3 w = R_sensor_from_icrs * s.u_icrs;
      if (w.x() <= 0.5) continue;
      const Projection p = camera.SensorToPixel(w);
      if (p.status != ProjectionStatus::kOk) continue;
      DetectedStar d;
      d.centroid = {p.pixel.col_px + noise(rng), p.pixel.row_px + noise(rng)};
      d.flux_adu = 1e6 * std::pow(10.0, -0.4 * s.v_mag);
      dets.push_back(d);
      truth.push_back(s.hip);
    }
    const int in_field = static_cast<int>(dets.size());
    for (int f = 0; f < false_objects; ++f) {
      DetectedStar d;
      d.centroid = {uni(rng) * (camera.config().width_px - 1), uni(rng) * (camera.config().height_px - 1)};
      d.flux_adu = 1e6 * std::pow(10.0, -0.4 * (1.0 + 5.5 * uni(rng)));
      dets.push_back(d);
      truth.push_back(0);
    }
    const IdentificationResult r = IdentifyStars(db, camera, dets, config);
    times_ms.push_back(r.elapsed_ms);
    ++status_counts[static_cast<int>(r.status)];
    bool is_wrong = false;
    if (r.ok()) {
      const double err = RotationAngleBetween(*r.R_icrs_from_sensor, R_icrs_from_sensor) * kRadToArcsec;
      errors.push_back(err);
      int wrong_hips = 0;
      for (const IdentifiedStar& m : r.matches) {
        if (truth[m.detection_index] != m.hip) ++wrong_hips;
      }
      // A misidentification is off by degrees; a correct match of a few stars near the
      // centre can have a poor roll, so the attitude threshold is 300".
      if (err > 300.0 || wrong_hips > 0) {
        is_wrong = true;
        std::printf("  WRONG: pointing %d, error %.1f\", %d matched, %d wrong HIPs, p_false %.2e\n", t,
                    err, r.verified_stars, wrong_hips, r.false_match_probability);
      }
      ++ok_all;
      if (is_wrong) ++wrong_all;
    }
    if (in_field >= 5) {
      ++eligible;
      if (r.ok() && !is_wrong) ++ok;
    }
    if (is_wrong) ++wrong;
  }
  std::printf("false objects %d, %d pointings (%d with >= 5 catalog stars in the field)\n",
              false_objects, pointings, eligible);
  std::printf("  success (>= 5 in field, correct):  %.2f %% (%d / %d)\n",
              eligible ? 100.0 * ok / eligible : 0.0, ok, eligible);
  std::printf("  wrong attitude reported ok:         %.4f %% of all pointings (%d of %d ok)\n",
              100.0 * wrong_all / pointings, wrong_all, ok_all);
  std::printf("  statuses: ok %d, too_few_stars %d, no_match %d, ambiguous %d\n",
              status_counts[0], status_counts[1], status_counts[2], status_counts[3]);
  std::printf("  time per identification: median %.3f ms, p99 %.3f ms, max %.3f ms\n",
              Percentile(times_ms, 0.5), Percentile(times_ms, 0.99), Percentile(times_ms, 1.0));
  std::printf("  attitude error of ok results: median %.2f\", p99 %.2f\"\n",
              Percentile(errors, 0.5), Percentile(errors, 0.99));
  (void)wrong;
}

}  // namespace
}  // namespace astrodeck

int main(int argc, char** argv) {
  using namespace astrodeck;
  const int pointings = argc > 1 ? std::atoi(argv[1]) : 2000;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const io::Loaded<StarCatalog> loaded = io::LoadCatalog(ASTRODECK_SOURCE_DIR "/data/hipparcos_nav_v75.csv");
  if (!loaded.ok()) {
    std::fprintf(stderr, "%s", loaded.ErrorText().c_str());
    return 1;
  }
  const CameraConfig config{};
  const PinholeCamera camera(config);
  const NavigationStarParams params =
      NavigationStarParamsFor(6.5, config.pixel_pitch_mm, config.focal_length_mm);
  const auto t0 = std::chrono::steady_clock::now();
  const IdentificationDatabase db =
      BuildIdentificationDatabase(loaded.value, params, camera.FieldOfViewDiagonalRad());
  const double build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("database: %zu navigation stars, %zu pairs < %.2f deg, built in %.0f ms\n",
              db.stars.size(), db.pairs.size(), db.max_separation_rad * kRadToDeg, build_ms);
  IdentificationConfig id_config;
  if (argc > 3) id_config.max_false_match_probability = std::atof(argv[3]);
  std::printf("max_false_match_probability %.1e\n", id_config.max_false_match_probability);
  Run(db, camera, pointings, 0, seed, id_config);
  Run(db, camera, pointings, 5, seed + 1000, id_config);
  return 0;
}
