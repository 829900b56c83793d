// Lost-in-space identification against the real catalog (data/hipparcos_nav_v75.csv):
// synthetic star fields at random pointings of the paper's A1 sensor, with centroid noise,
// false objects and missing stars; the recovered attitude and HIP numbers against truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/identification.hpp"
#include "astrodeck/io/catalog_file.hpp"

namespace astrodeck {
namespace {

struct Shared {
  CameraConfig camera_config;
  PinholeCamera camera{CameraConfig{}};
  IdentificationDatabase db;
  Shared() {
    const io::Loaded<StarCatalog> loaded = io::LoadCatalog("data/hipparcos_nav_v75.csv");
    if (!loaded.ok()) std::abort();
    const NavigationStarParams params =
        NavigationStarParamsFor(6.5, camera_config.pixel_pitch_mm, camera_config.focal_length_mm);
    db = BuildIdentificationDatabase(loaded.value, params, camera.FieldOfViewDiagonalRad());
  }
};

const Shared& Get() {
  static const Shared shared;
  return shared;
}

Mat3 RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

struct Scene {
  Mat3 R_icrs_from_sensor = Mat3::Identity();
  std::vector<DetectedStar> detections;
  std::vector<std::uint32_t> truth_hip;  // per detection, 0 = false object
  int catalog_in_field = 0;             // navigation stars imaged (before removal)
};

// Navigation stars projected through the camera (centroid noise noise_arcsec per axis),
// a fraction removed at random, false objects added at random positions with star-like
// fluxes (V 1 to 6.5).
Scene MakeScene(std::mt19937_64& rng, double noise_arcsec, int false_objects,
                double missing_fraction) {
  const Shared& s = Get();
  Scene scene;
  scene.R_icrs_from_sensor = RandomRotation(rng);
  const Mat3 R_sensor_from_icrs = scene.R_icrs_from_sensor.transpose();
  const double noise_px = noise_arcsec / s.camera.PlateScaleArcsecPerPx();
  std::normal_distribution<double> noise(0.0, noise_px);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (const IdentificationStar& star : s.db.stars) {
    const Vec3 w = R_sensor_from_icrs * star.u_icrs;
    if (w.x() <= 0.5) continue;
    const Projection p = s.camera.SensorToPixel(w);
    if (p.status != ProjectionStatus::kOk) continue;
    ++scene.catalog_in_field;
    if (uni(rng) < missing_fraction) continue;
    DetectedStar d;
    d.centroid = {p.pixel.col_px + noise(rng), p.pixel.row_px + noise(rng)};
    d.flux_adu = 1e6 * std::pow(10.0, -0.4 * star.v_mag);
    scene.detections.push_back(d);
    scene.truth_hip.push_back(star.hip);
  }
  for (int f = 0; f < false_objects; ++f) {
    DetectedStar d;
    d.centroid = {uni(rng) * (s.camera_config.width_px - 1), uni(rng) * (s.camera_config.height_px - 1)};
    d.flux_adu = 1e6 * std::pow(10.0, -0.4 * (1.0 + 5.5 * uni(rng)));
    scene.detections.push_back(d);
    scene.truth_hip.push_back(0);
  }
  return scene;
}

struct Outcome {
  bool ok = false;
  // ok, but a wrong HIP or the attitude off by > 300" (a misidentification is off by
  // degrees; a correct match with few stars near the centre can have a poor roll).
  bool wrong = false;
  double error_arcsec = 0.0;            // full rotation angle
  double boresight_error_arcsec = 0.0;  // direction of the boresight (sensor X)
  int stars = 0;
};

Outcome Check(const Scene& scene, const IdentificationResult& r) {
  Outcome o;
  if (!r.ok()) return o;
  o.ok = true;
  o.error_arcsec = RotationAngleBetween(*r.R_icrs_from_sensor, scene.R_icrs_from_sensor) * kRadToArcsec;
  const Vec3 b_est = r.R_icrs_from_sensor->col(0);
  const Vec3 b_true = scene.R_icrs_from_sensor.col(0);
  o.boresight_error_arcsec = std::atan2(b_est.cross(b_true).norm(), b_est.dot(b_true)) * kRadToArcsec;
  o.stars = r.verified_stars;
  if (o.error_arcsec > 300.0) o.wrong = true;
  for (const IdentifiedStar& m : r.matches) {
    if (scene.truth_hip[m.detection_index] != m.hip) o.wrong = true;
  }
  return o;
}

TEST(IdentificationDatabase, KVectorRangeEqualsBinarySearch) {
  const IdentificationDatabase& db = Get().db;
  ASSERT_GT(db.stars.size(), 5000u);  // ~8,000 navigation stars to V 6.5
  ASSERT_GT(db.pairs.size(), 100000u);
  EXPECT_LT(db.pairs.back().angle_rad, db.max_separation_rad);
  EXPECT_TRUE(std::is_sorted(db.pairs.begin(), db.pairs.end(),
                             [](const StarPairEntry& a, const StarPairEntry& b) {
                               return a.angle_rad < b.angle_rad;
                             }));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-0.001, db.max_separation_rad + 0.001);
  for (int t = 0; t < 2000; ++t) {
    const double center = angle(rng);
    const double lo = center - 60.0 * kArcsecToRad;
    const double hi = center + 60.0 * kArcsecToRad;
    const auto [first, last] = db.PairsInRange(lo, hi);
    const auto it_lo = std::lower_bound(db.pairs.begin(), db.pairs.end(), lo,
                                        [](const StarPairEntry& p, double v) { return p.angle_rad < v; });
    const auto it_hi = std::upper_bound(db.pairs.begin(), db.pairs.end(), hi,
                                        [](double v, const StarPairEntry& p) { return v < p.angle_rad; });
    ASSERT_EQ(first, static_cast<std::size_t>(it_lo - db.pairs.begin())) << center;
    ASSERT_EQ(last, static_cast<std::size_t>(it_hi - db.pairs.begin())) << center;
  }
}

TEST(IdentificationDatabase, NeighboursAreSymmetricAndWithinTheDiagonal) {
  const IdentificationDatabase& db = Get().db;
  ASSERT_EQ(db.neighbours.size(), 2 * db.pairs.size());
  for (std::size_t s = 0; s < db.stars.size(); s += 97) {
    for (std::uint32_t q = db.neighbour_offsets[s]; q < db.neighbour_offsets[s + 1]; ++q) {
      const std::uint32_t n = db.neighbours[q];
      EXPECT_LT(std::acos(std::min(1.0, db.stars[s].u_icrs.dot(db.stars[n].u_icrs))),
                db.max_separation_rad + 1e-12);
    }
  }
}

// Runs `trials` random pointings with >= 5 catalog stars imaged; expects at least
// min_success_rate identified, every identified one with the right HIPs and the boresight to
// < 30"; the full attitude (roll included) to < max_rotation_arcsec.
void RunTrials(std::uint64_t seed, int trials, double noise_arcsec, int false_objects,
               double missing_fraction, double min_success_rate, double max_rotation_arcsec) {
  std::mt19937_64 rng(seed);
  int eligible = 0, ok = 0;
  double worst = 0.0;
  while (eligible < trials) {
    const Scene scene = MakeScene(rng, noise_arcsec, false_objects, missing_fraction);
    if (scene.catalog_in_field < 5) continue;
    ++eligible;
    const IdentificationResult r = IdentifyStars(Get().db, Get().camera, scene.detections);
    const Outcome o = Check(scene, r);
    if (!o.ok) continue;
    ++ok;
    worst = std::max(worst, o.error_arcsec);
    EXPECT_FALSE(o.wrong) << "wrong identification, error " << o.error_arcsec << "\"";
    EXPECT_LT(o.boresight_error_arcsec, 30.0);
    EXPECT_LT(o.error_arcsec, max_rotation_arcsec) << r.verified_stars << " stars";
    EXPECT_GE(r.verified_stars, 4);
    EXPECT_LE(r.false_match_probability, IdentificationConfig{}.max_false_match_probability);
    for (const IdentifiedStar& m : r.matches) EXPECT_NE(scene.truth_hip[m.detection_index], 0u);
  }
  const double rate = static_cast<double>(ok) / eligible;
  EXPECT_GE(rate, min_success_rate) << ok << " of " << eligible << ", worst error " << worst << "\"";
}

TEST(StarIdentification, RandomPointingsRecoverAttitudeAndHips) {
  RunTrials(1, 100, 1.0, 0, 0.0, 0.98, 30.0);
}

TEST(StarIdentification, FiveFalseObjectsDoNotPreventOrCorruptIdentification) {
  RunTrials(2, 100, 1.0, 5, 0.0, 0.95, 30.0);
}

TEST(StarIdentification, ThirtyPercentMissingStars) {
  // With 30% removed, fields that kept fewer than 4 stars cannot be identified at all; 3"
  // noise on the few stars left makes the roll (about the boresight) the weak axis.
  RunTrials(3, 100, 3.0, 0, 0.3, 0.85, 120.0);
}

TEST(StarIdentification, TooFewDetectionsIsTooFewStars) {
  std::mt19937_64 rng(4);
  Scene scene = MakeScene(rng, 1.0, 0, 0.0);
  while (scene.detections.size() < 3) scene = MakeScene(rng, 1.0, 0, 0.0);
  scene.detections.resize(3);
  const IdentificationResult r = IdentifyStars(Get().db, Get().camera, scene.detections);
  EXPECT_EQ(r.status, IdentificationStatus::kTooFewStars);
  EXPECT_FALSE(r.R_icrs_from_sensor.has_value());
  EXPECT_TRUE(r.matches.empty());
}

TEST(StarIdentification, OnlyFalseObjectsNeverIdentify) {
  std::mt19937_64 rng(5);
  for (int t = 0; t < 50; ++t) {
    Scene scene = MakeScene(rng, 1.0, 12, 1.0);  // every real star missing
    const IdentificationResult r = IdentifyStars(Get().db, Get().camera, scene.detections);
    EXPECT_NE(r.status, IdentificationStatus::kOk) << "trial " << t;
  }
}

TEST(StarIdentification, NeverAWrongAttitudeReportedOkOver200Trials) {
  std::mt19937_64 rng(6);
  std::uniform_int_distribution<int> false_count(0, 6);
  std::uniform_real_distribution<double> missing(0.0, 0.4);
  int ok = 0, wrong = 0;
  for (int t = 0; t < 200; ++t) {
    const Scene scene = MakeScene(rng, 3.0, false_count(rng), missing(rng));
    const IdentificationResult r = IdentifyStars(Get().db, Get().camera, scene.detections);
    const Outcome o = Check(scene, r);
    ok += o.ok ? 1 : 0;
    wrong += o.wrong ? 1 : 0;
    EXPECT_FALSE(o.wrong) << "trial " << t << ": error " << o.error_arcsec << "\", " << o.stars
                          << " stars, status " << IdentificationStatusName(r.status);
    if (o.ok) {
      EXPECT_LT(o.boresight_error_arcsec, 30.0) << "trial " << t;
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(ok, 100);
}

}  // namespace
}  // namespace astrodeck
