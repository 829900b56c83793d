// Astronomical refraction, applied star by star at each star's own elevation (the source
// paper's key point: across an 8 deg field at 40 deg elevation refraction changes by tens
// of arcsec, so one boresight correction is wrong).
//
// Elevations: "true" = topocentric, unrefracted (what the apparent-place chain gives);
// "observed" = apparent, as the star is seen and imaged. observed = true + rho, rho >= 0.
// Every model here defines rho as a function of the OBSERVED elevation (paper eq. 8:
// E' = E - rho), so observed -> true is direct and true -> observed is solved by iteration.
//
// Models (RefractionModel in config.hpp):
//   none   rho = 0
//   paper  the source paper's models exactly (docs/refraction.md): Chinese Astronomical
//          Almanac (CAA) for E >= 14 deg, with gt = 1 above 45 deg; Pulkovo for 5 <= E < 14.
//          The OCR's Pulkovo c7 "2.87"" is read as 2.87e-7 arcsec (see refraction.cpp).
//   erfa   ERFA eraRefco: rho = A tan z + B tan^3 z, z the observed zenith distance, with
//          pressure, temperature, humidity and wavelength. Default (docs/refraction.md).
// Pressure 0 turns refraction off for every model. Stars observed below 5 deg elevation
// are rejected: no model here is trustworthy there.
#pragma once

#include "astrodeck/core/config.hpp"

namespace astrodeck {

inline constexpr double kMinRefractionElevationRad = 5.0 * 3.14159265358979323846 / 180.0;

struct RefractionParams {
  RefractionModel model = RefractionModel::kErfa;
  double pressure_hpa = 1013.25;
  double temperature_c = 10.0;
  double relative_humidity = 0.5;  // 0..1; used by the erfa model only
  double wavelength_um = 0.65;     // used by the erfa model only
};

enum class RefractionStatus {
  kOk,
  kBelowMinimumElevation,  // observed elevation below 5 deg
};
const char* RefractionStatusReason(RefractionStatus status);

struct RefractionResult {
  RefractionStatus status = RefractionStatus::kOk;
  double true_elevation_rad = 0.0;
  double observed_elevation_rad = 0.0;
  double refraction_rad = 0.0;  // observed - true
  int iterations = 0;           // true -> observed only
};

class Refraction {
 public:
  explicit Refraction(const RefractionParams& params);

  // rho(E_obs) in radians. Defined for any elevation in (0, 90] deg; callers use the
  // status-returning methods below, which apply the 5 deg limit.
  double AtObservedElevation(double observed_elevation_rad) const;

  RefractionResult ObservedToTrue(double observed_elevation_rad) const;
  // Solves E_obs - rho(E_obs) = E_true to 1e-12 rad.
  RefractionResult TrueToObserved(double true_elevation_rad) const;

  const RefractionParams& params() const { return params_; }

 private:
  RefractionParams params_;
  bool off_ = false;
  double erfa_a_rad_ = 0.0;  // eraRefco A and B
  double erfa_b_rad_ = 0.0;
};

// The paper's formulas on their own, for tests and docs. Arguments: observed elevation,
// temperature deg C, pressure hPa. Results in arcsec.
double PaperCaaRefractionArcsec(double observed_elevation_rad, double temperature_c,
                                double pressure_hpa);
double PaperPulkovoRefractionArcsec(double observed_elevation_rad, double temperature_c,
                                    double pressure_hpa);

}  // namespace astrodeck
