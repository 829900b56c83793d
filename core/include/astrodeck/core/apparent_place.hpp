// Catalog star -> direction in the DP frame, with the complete apparent-place chain:
// space motion and parallax to the epoch, light deflection by the Sun, annual and diurnal
// aberration, IAU 2006/2000A precession-nutation, Earth rotation (UT1) and polar motion
// (ERFA: eraApco13 once per instant with refraction off, then eraAtciq + eraAtioq per star).
// Refraction is applied afterwards, per star, by the chosen model (refraction.hpp).
//
// DP: X north, Y up (geodetic normal of the site), Z east; azimuth from north toward east.
#pragma once

#include <erfa.h>

#include <string>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/refraction.hpp"
#include "astrodeck/core/time.hpp"

namespace astrodeck {

struct SkyConditions {
  UtcTime utc;
  SiteConfig site;
  EarthOrientationConfig earth_orientation;
};

enum class SkyFrameStatus {
  kOk,
  kDubiousYear,  // computed, but the leap-second table may be out of date (warning)
  kInvalid,      // bad time or site: `reason` says which
};

// Topocentric place without refraction.
struct TopocentricPlace {
  double azimuth_rad = 0.0;
  double elevation_rad = 0.0;
  Vec3 v_dp = Vec3::UnitX();
};

enum class ObservedPlaceStatus {
  kOk,
  kBelowMinimumElevation,  // observed elevation below 5 deg: rejected
};

// Where a star is seen: the refraction-corrected reference direction.
struct ObservedPlace {
  ObservedPlaceStatus status = ObservedPlaceStatus::kOk;
  std::uint32_t hip = 0;
  double azimuth_rad = 0.0;
  double true_elevation_rad = 0.0;      // topocentric, no refraction
  double observed_elevation_rad = 0.0;  // with refraction
  double refraction_rad = 0.0;
  Vec3 v_dp = Vec3::UnitX();  // observed (refracted) unit vector in DP
};

// The per-instant context: prepare once, then place any number of stars.
class SkyFrame {
 public:
  SkyFrameStatus status() const { return status_; }
  const std::string& reason() const { return reason_; }
  bool usable() const { return status_ != SkyFrameStatus::kInvalid; }

  // `star` at the instant; the frame must be usable (asserted).
  TopocentricPlace Topocentric(const CatalogStar& star) const;
  ObservedPlace Observe(const CatalogStar& star, const Refraction& refraction) const;

  // The rotation taking DP components to ICRS components at this instant, without
  // aberration, parallax or refraction (DP axes -> CIRS by eraAtoiq -> ICRS by eraAticq,
  // orthonormalised). Good to ~30": for choosing which catalog stars a predicted attitude
  // puts in the field, never for measurement. The frame must be usable (asserted).
  Mat3 CoarseIcrsFromDp() const;

  friend SkyFrame PrepareSkyFrame(const SkyConditions& conditions);

 private:
  SkyFrameStatus status_ = SkyFrameStatus::kInvalid;
  std::string reason_ = "not prepared";
  eraASTROM astrom_{};
};

SkyFrame PrepareSkyFrame(const SkyConditions& conditions);

}  // namespace astrodeck
