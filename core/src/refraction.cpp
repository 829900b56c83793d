#include "astrodeck/core/refraction.hpp"

#include <erfa.h>

#include <cassert>
#include <cmath>

#include "astrodeck/core/frames.hpp"

namespace astrodeck {
namespace {

constexpr double kCaaMinElevationRad = 14.0 * kDegToRad;
constexpr double kCaaGtOneAboveRad = 45.0 * kDegToRad;

// Pulkovo c7: the OCR prints 2.87". Read literally the tan^7 term would be ~7e7" at 5 deg.
// The series' coefficients fall by ~1e3 per odd power (60.2, 6.6e-2, 1.6e-4), so the next
// is ~1e-7; 2.87e-7 gives 614.6" at Z = 85 deg, 0 C, 1013.25 hPa against the raytrace's
// 614.2", while 2.87e-6 and 2.87e-8 give 548.7" and 621.2". Tested in test_refraction.cpp.
constexpr double kPulkovoC7Arcsec = 2.87e-7;

}  // namespace

const char* RefractionStatusReason(RefractionStatus status) {
  switch (status) {
    case RefractionStatus::kOk: return "ok";
    case RefractionStatus::kBelowMinimumElevation: return "below_5deg_elevation";
  }
  return "?";
}

double PaperCaaRefractionArcsec(double observed_elevation_rad, double temperature_c,
                                double pressure_hpa) {
  const double t = std::tan(kPi / 2 - observed_elevation_rad);  // tan Z
  const double rho0 =
      t * (60.0972468 + t * (0.0109332 + t * (-0.0729002 + t * (0.0018327 - t * 0.0000107))));
  const double gt =
      observed_elevation_rad > kCaaGtOneAboveRad
          ? 1.0
          : 1.0 + t * (-0.0072027 + t * (0.0133651 + t * (-0.0073417 + t * (0.0018700 - t * 0.0001700))));
  const double at = -0.00383 * temperature_c / (1.0 + 0.00367 * temperature_c);
  const double b = pressure_hpa / 1013.2472 - 1.0;
  return (1.0 + gt * at + b) * rho0;
}

double PaperPulkovoRefractionArcsec(double observed_elevation_rad, double temperature_c,
                                    double pressure_hpa) {
  const double t = std::tan(kPi / 2 - observed_elevation_rad);
  const double t2 = t * t;
  const double rho0 = t * (60.2293 + t2 * (-0.06560 + t2 * (0.00016113 - t2 * kPulkovoC7Arcsec)));
  return (pressure_hpa / 1013.25) * (273.15 / (273.15 + temperature_c)) * rho0;
}

Refraction::Refraction(const RefractionParams& params) : params_(params) {
  off_ = params.model == RefractionModel::kNone || params.pressure_hpa <= 0.0;
  if (!off_ && params.model == RefractionModel::kErfa) {
    eraRefco(params.pressure_hpa, params.temperature_c, params.relative_humidity,
             params.wavelength_um, &erfa_a_rad_, &erfa_b_rad_);
  }
}

double Refraction::AtObservedElevation(double observed_elevation_rad) const {
  if (off_) return 0.0;
  assert(observed_elevation_rad > 0.0);
  switch (params_.model) {
    case RefractionModel::kNone:
      return 0.0;
    case RefractionModel::kPaper: {
      const double arcsec =
          observed_elevation_rad >= kCaaMinElevationRad
              ? PaperCaaRefractionArcsec(observed_elevation_rad, params_.temperature_c,
                                         params_.pressure_hpa)
              : PaperPulkovoRefractionArcsec(observed_elevation_rad, params_.temperature_c,
                                             params_.pressure_hpa);
      return arcsec * kArcsecToRad;
    }
    case RefractionModel::kErfa: {
      const double tan_z = std::tan(kPi / 2 - observed_elevation_rad);
      return tan_z * (erfa_a_rad_ + erfa_b_rad_ * tan_z * tan_z);
    }
  }
  return 0.0;
}

RefractionResult Refraction::ObservedToTrue(double observed_elevation_rad) const {
  RefractionResult out;
  out.observed_elevation_rad = observed_elevation_rad;
  if (observed_elevation_rad < kMinRefractionElevationRad) {
    out.status = RefractionStatus::kBelowMinimumElevation;
    out.true_elevation_rad = observed_elevation_rad;
    return out;
  }
  out.refraction_rad = AtObservedElevation(observed_elevation_rad);
  out.true_elevation_rad = observed_elevation_rad - out.refraction_rad;
  return out;
}

RefractionResult Refraction::TrueToObserved(double true_elevation_rad) const {
  RefractionResult out;
  out.true_elevation_rad = true_elevation_rad;
  // Fixed point E_obs = E_true + rho(E_obs): |d rho / dE| < 0.02 above 5 deg, so each step
  // gains ~2 digits. Start above the true elevation to stay in rho's domain.
  double observed = true_elevation_rad;
  if (observed > 1e-3 && !off_) {
    for (int i = 0; i < 60; ++i) {
      const double next = true_elevation_rad + AtObservedElevation(std::max(observed, 1e-3));
      ++out.iterations;
      const bool done = std::abs(next - observed) < 1e-13;
      observed = next;
      if (done) break;
    }
  }
  out.observed_elevation_rad = observed;
  out.refraction_rad = observed - true_elevation_rad;
  if (observed < kMinRefractionElevationRad) {
    out.status = RefractionStatus::kBelowMinimumElevation;
  }
  return out;
}

}  // namespace astrodeck
