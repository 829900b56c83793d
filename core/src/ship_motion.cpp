#include "astrodeck/core/ship_motion.hpp"

#include <cmath>

namespace astrodeck {
namespace {

double SumDeg(double base_deg, const std::vector<Sinusoid>& terms, double t_s) {
  double value = base_deg;
  for (const Sinusoid& term : terms) {
    value += term.amplitude_deg * std::sin(2.0 * kPi * t_s / term.period_s + term.phase_deg * kDegToRad);
  }
  return value;
}

constexpr double kWgs84A = 6378137.0;
constexpr double kWgs84E2 = 6.69437999014e-3;

}  // namespace

ShipMotion::ShipMotion(const AttitudeMotionConfig& attitude, const TrackConfig& track)
    : attitude_(attitude), track_(track) {}

ShipAttitudeAngles ShipMotion::AttitudeAt(double t_s) const {
  ShipAttitudeAngles angles;
  angles.heading_rad = WrapTwoPi(SumDeg(attitude_.heading_deg, attitude_.heading_terms, t_s) * kDegToRad);
  angles.pitch_rad = SumDeg(attitude_.pitch_deg, attitude_.pitch_terms, t_s) * kDegToRad;
  angles.roll_rad = WrapPi(SumDeg(attitude_.roll_deg, attitude_.roll_terms, t_s) * kDegToRad);
  return angles;
}

SiteConfig ShipMotion::PositionAt(double t_s) const {
  SiteConfig position = track_.start;
  if (track_.speed_mps == 0.0 || t_s == 0.0) return position;
  // Integrate in a few steps so the radii follow the latitude.
  const int steps = 16;
  const double dt = t_s / steps;
  const double course = track_.course_deg * kDegToRad;
  double lat = position.latitude_deg * kDegToRad;
  double lon = position.longitude_deg * kDegToRad;
  for (int i = 0; i < steps; ++i) {
    const double s = std::sin(lat);
    const double w = std::sqrt(1.0 - kWgs84E2 * s * s);
    const double meridian = kWgs84A * (1.0 - kWgs84E2) / (w * w * w) + position.height_m;
    const double normal = kWgs84A / w + position.height_m;
    lat += track_.speed_mps * std::cos(course) * dt / meridian;
    lon += track_.speed_mps * std::sin(course) * dt / (normal * std::cos(lat));
  }
  position.latitude_deg = lat * kRadToDeg;
  position.longitude_deg = lon * kRadToDeg;
  if (position.longitude_deg > 180.0) position.longitude_deg -= 360.0;
  if (position.longitude_deg <= -180.0) position.longitude_deg += 360.0;
  return position;
}

}  // namespace astrodeck
