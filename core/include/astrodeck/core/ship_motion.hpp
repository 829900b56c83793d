// True ship motion for the simulator: attitude as base + sinusoids per Euler angle, position
// along a straight track. Times are seconds since the scenario start.
#pragma once

#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/scenario.hpp"

namespace astrodeck {

class ShipMotion {
 public:
  ShipMotion(const AttitudeMotionConfig& attitude, const TrackConfig& track);

  ShipAttitudeAngles AttitudeAt(double t_s) const;
  Mat3 DpFromDeckAt(double t_s) const { return DpFromDeck(AttitudeAt(t_s)); }
  // WGS84 position by dead reckoning along the constant course (rhumb line, radii of
  // curvature at the current latitude). Good to centimetres over minutes.
  SiteConfig PositionAt(double t_s) const;

 private:
  AttitudeMotionConfig attitude_;
  TrackConfig track_;
};

}  // namespace astrodeck
