#include "astrodeck/core/apparent_place.hpp"

#include <erfa.h>

#include <cassert>
#include <cmath>

namespace astrodeck {
namespace {

constexpr double kMasToRad = kArcsecToRad / 1000.0;

}  // namespace

SkyFrame PrepareSkyFrame(const SkyConditions& conditions) {
  SkyFrame frame;
  const ConfigIssues site_issues = conditions.site.Validate();
  const ConfigIssues eop_issues = conditions.earth_orientation.Validate();
  if (!site_issues.empty() || !eop_issues.empty()) {
    const ConfigIssue& issue = site_issues.empty() ? eop_issues.front() : site_issues.front();
    frame.reason_ = DescribeIssue(issue);
    return frame;
  }
  ErfaUtc utc;
  if (ToErfaUtc(conditions.utc, &utc) == TimeStatus::kInvalid) {
    frame.reason_ = "invalid UTC instant " + FormatIso8601Utc(conditions.utc);
    return frame;
  }
  const SiteConfig& site = conditions.site;
  const EarthOrientationConfig& eop = conditions.earth_orientation;
  double equation_of_origins = 0.0;
  // phpa = 0: ERFA's refraction off; a model of our choice is applied per star.
  const int status = eraApco13(utc.utc1, utc.utc2, eop.dut1_s, site.longitude_deg * kDegToRad,
                               site.latitude_deg * kDegToRad, site.height_m,
                               eop.xp_arcsec * kArcsecToRad, eop.yp_arcsec * kArcsecToRad,
                               0.0, 0.0, 0.0, 0.0, &frame.astrom_, &equation_of_origins);
  if (status < 0) {
    frame.reason_ = "ERFA eraApco13 rejected the instant (status " + std::to_string(status) + ")";
    return frame;
  }
  frame.status_ = status == 1 ? SkyFrameStatus::kDubiousYear : SkyFrameStatus::kOk;
  frame.reason_ = status == 1 ? "dubious year: leap-second table may be out of date" : "ok";
  return frame;
}

TopocentricPlace SkyFrame::Topocentric(const CatalogStar& star) const {
  assert(usable());
  const double cos_dec = std::cos(star.dec_rad);
  // eraAtciq wants dRA/dt (not mu_alpha*) in rad/yr, parallax in arcsec.
  const double pm_ra_rad_per_yr =
      cos_dec > 0.0 ? star.pm_ra_cosdec_mas_per_yr * kMasToRad / cos_dec : 0.0;
  const double pm_dec_rad_per_yr = star.pm_dec_mas_per_yr * kMasToRad;
  // ERFA's prototypes take a non-const context although these calls only read it; a copy
  // (~300 bytes) keeps this method const and thread-safe.
  eraASTROM astrom = astrom_;
  double ra_cirs = 0.0, dec_cirs = 0.0;
  eraAtciq(star.ra_rad, star.dec_rad, pm_ra_rad_per_yr, pm_dec_rad_per_yr,
           star.parallax_mas / 1000.0, 0.0, &astrom, &ra_cirs, &dec_cirs);
  double azimuth = 0.0, zenith_distance = 0.0, hour_angle = 0.0, dec_obs = 0.0, ra_obs = 0.0;
  eraAtioq(ra_cirs, dec_cirs, &astrom, &azimuth, &zenith_distance, &hour_angle, &dec_obs,
           &ra_obs);
  TopocentricPlace place;
  place.azimuth_rad = WrapTwoPi(azimuth);
  place.elevation_rad = kPi / 2 - zenith_distance;
  place.v_dp = UnitVectorFromAzEl(place.azimuth_rad, place.elevation_rad);
  return place;
}

ObservedPlace SkyFrame::Observe(const CatalogStar& star, const Refraction& refraction) const {
  const TopocentricPlace topocentric = Topocentric(star);
  const RefractionResult refracted = refraction.TrueToObserved(topocentric.elevation_rad);
  ObservedPlace place;
  place.hip = star.hip;
  place.status = refracted.status == RefractionStatus::kOk
                     ? ObservedPlaceStatus::kOk
                     : ObservedPlaceStatus::kBelowMinimumElevation;
  place.azimuth_rad = topocentric.azimuth_rad;
  place.true_elevation_rad = topocentric.elevation_rad;
  place.observed_elevation_rad = refracted.observed_elevation_rad;
  place.refraction_rad = refracted.refraction_rad;
  place.v_dp = UnitVectorFromAzEl(place.azimuth_rad, place.observed_elevation_rad);
  return place;
}

Mat3 SkyFrame::CoarseIcrsFromDp() const {
  assert(usable());
  eraASTROM astrom = astrom_;
  Mat3 M;
  // DP axes N, U, E as (azimuth, zenith distance); the zenith's azimuth is arbitrary.
  const double axes[3][2] = {{0.0, kPi / 2}, {0.0, 0.0}, {kPi / 2, kPi / 2}};
  for (int k = 0; k < 3; ++k) {
    double ra_cirs = 0.0, dec_cirs = 0.0, ra_icrs = 0.0, dec_icrs = 0.0;
    eraAtoiq("A", axes[k][0], axes[k][1], &astrom, &ra_cirs, &dec_cirs);
    eraAticq(ra_cirs, dec_cirs, &astrom, &ra_icrs, &dec_icrs);
    M.col(k) = Vec3(std::cos(dec_icrs) * std::cos(ra_icrs), std::cos(dec_icrs) * std::sin(ra_icrs),
                    std::sin(dec_icrs));
  }
  return NearestRotation(M);
}

}  // namespace astrodeck
