// The apparent-place chain against independent computations, refraction off: pyerfa's
// one-shot eraAtco13 and astropy's AltAz (tests/data/apparent_place_*.csv, made by
// tools/fixtures/). 360 cases each: both hemispheres, 2013 to 2026, elevations 5 to 85 deg,
// stars with large proper motion and parallax.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "astrodeck/core/apparent_place.hpp"
#include "astrodeck/testing/rotation_matchers.hpp"

namespace astrodeck {
namespace {

struct FixtureRow {
  std::string utc;
  SiteConfig site;
  EarthOrientationConfig eop;
  CatalogStar star;
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
};

std::vector<FixtureRow> LoadFixtures(const std::string& path) {
  std::ifstream in(path);
  std::vector<FixtureRow> rows;
  std::string line;
  bool header_seen = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      header_seen = true;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) f.push_back(cell);
    EXPECT_EQ(f.size(), 16u) << line;
    if (f.size() != 16) continue;
    FixtureRow row;
    row.utc = f[0];
    row.site = {std::stod(f[2]), std::stod(f[3]), std::stod(f[4])};
    row.eop = {std::stod(f[5]), std::stod(f[6]), std::stod(f[7])};
    row.star.hip = static_cast<std::uint32_t>(std::stoul(f[8]));
    row.star.ra_rad = std::stod(f[9]) * kDegToRad;
    row.star.dec_rad = std::stod(f[10]) * kDegToRad;
    row.star.pm_ra_cosdec_mas_per_yr = std::stod(f[11]);
    row.star.pm_dec_mas_per_yr = std::stod(f[12]);
    row.star.parallax_mas = std::stod(f[13]);
    row.azimuth_deg = std::stod(f[14]);
    row.elevation_deg = std::stod(f[15]);
    rows.push_back(row);
  }
  return rows;
}

// Worst angular disagreement over a fixture file, with the coverage checks the issue asks
// for (both hemispheres, 5 to 85 deg elevation).
double WorstDisagreementArcsec(const std::string& path) {
  const std::vector<FixtureRow> rows = LoadFixtures(path);
  EXPECT_GE(rows.size(), 300u) << path << " missing or short (run from the repo root)";
  double worst_arcsec = 0.0;
  double min_elevation = 90, max_elevation = 0;
  bool north = false, south = false;
  for (const FixtureRow& row : rows) {
    const UtcParseResult utc = ParseIso8601Utc(row.utc);
    EXPECT_NE(utc.status, TimeStatus::kInvalid) << utc.error;
    const SkyFrame frame = PrepareSkyFrame({utc.utc, row.site, row.eop});
    EXPECT_TRUE(frame.usable()) << frame.reason();
    if (!frame.usable()) continue;
    const TopocentricPlace place = frame.Topocentric(row.star);
    const Vec3 expected = UnitVectorFromAzEl(row.azimuth_deg * kDegToRad, row.elevation_deg * kDegToRad);
    const double error_arcsec =
        std::atan2(expected.cross(place.v_dp).norm(), expected.dot(place.v_dp)) * kRadToArcsec;
    worst_arcsec = std::max(worst_arcsec, error_arcsec);
    min_elevation = std::min(min_elevation, row.elevation_deg);
    max_elevation = std::max(max_elevation, row.elevation_deg);
    north |= row.site.latitude_deg > 0;
    south |= row.site.latitude_deg < 0;
  }
  EXPECT_LT(min_elevation, 10.0);
  EXPECT_GT(max_elevation, 80.0);
  EXPECT_TRUE(north && south);
  std::printf("%s: worst disagreement %.3g arcsec over %zu cases\n", path.c_str(), worst_arcsec,
              rows.size());
  return worst_arcsec;
}

TEST(ApparentPlace, AgreesWithPyerfaAtco13To5Milliarcsec) {
  EXPECT_LT(WorstDisagreementArcsec("tests/data/apparent_place_pyerfa.csv"), 0.005);
}

TEST(ApparentPlace, AgreesWithAstropyAltAzTo5Milliarcsec) {
  // A different code path: astropy's frame graph (ICRS -> GCRS -> CIRS -> AltAz) with its
  // own space-motion propagation.
  EXPECT_LT(WorstDisagreementArcsec("tests/data/apparent_place_astropy.csv"), 0.005);
}

TEST(ApparentPlace, SmallCatalogChangesMoveTheStarByTheSameAmount) {
  // The chain is smooth and has no unit slip: 0.5" in declination stays ~0.5" on the sky.
  CatalogStar vega;
  vega.hip = 91262;
  vega.ra_rad = 279.23473479 * kDegToRad;
  vega.dec_rad = 38.78368896 * kDegToRad;
  const UtcParseResult utc = ParseIso8601Utc("2013-03-15T20:00:00.000Z");
  const SkyFrame frame = PrepareSkyFrame({utc.utc, {31.9, 120.26, 5.0}, {}});
  CatalogStar nudged = vega;
  nudged.dec_rad += 0.5 * kArcsecToRad;
  const Vec3 a = frame.Topocentric(vega).v_dp;
  const Vec3 b = frame.Topocentric(nudged).v_dp;
  EXPECT_NEAR(std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToArcsec, 0.5, 0.001);
}

TEST(ApparentPlace, DubiousYearIsAWarningAndStillComputes) {
  const UtcParseResult utc = ParseIso8601Utc("2031-01-01T00:00:00.000Z");
  const SkyFrame frame = PrepareSkyFrame({utc.utc, {31.9, 120.26, 5.0}, {}});
  EXPECT_EQ(frame.status(), SkyFrameStatus::kDubiousYear);
  EXPECT_TRUE(frame.usable());
}

TEST(ApparentPlace, RejectsAnInvalidSiteWithTheKey) {
  const UtcParseResult utc = ParseIso8601Utc("2013-03-15T13:00:00.000Z");
  const SkyFrame frame = PrepareSkyFrame({utc.utc, {95.0, 120.26, 5.0}, {}});
  EXPECT_FALSE(frame.usable());
  EXPECT_NE(frame.reason().find("latitude_deg"), std::string::npos) << frame.reason();
}

TEST(ObservedPlace, RefractionRaisesTheStarAtItsOwnElevation) {
  CatalogStar sirius;
  sirius.hip = 32349;
  sirius.ra_rad = 101.28715533 * kDegToRad;
  sirius.dec_rad = -16.71611586 * kDegToRad;
  const UtcParseResult utc = ParseIso8601Utc("2013-03-15T13:00:00.000Z");
  const SkyFrame frame = PrepareSkyFrame({utc.utc, {31.9, 120.26, 5.0}, {}});
  const Refraction refraction({RefractionModel::kErfa, 1021.7, 11.1, 0.5, 0.65});
  const ObservedPlace observed = frame.Observe(sirius, refraction);
  ASSERT_EQ(observed.status, ObservedPlaceStatus::kOk);
  EXPECT_GT(observed.observed_elevation_rad, observed.true_elevation_rad);
  EXPECT_NEAR(observed.refraction_rad,
              refraction.AtObservedElevation(observed.observed_elevation_rad), 1e-12);
  // ~35 deg up: about 85".
  EXPECT_NEAR(observed.refraction_rad * kRadToArcsec, 84.0, 6.0);
  EXPECT_NEAR(observed.v_dp.norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace astrodeck
