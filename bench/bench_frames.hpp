// The benchmarks' common test frame: 1024 x 1024, 16 bit, 0.1 s, 30 stars of mixed
// magnitudes (every fifth smeared by ~3-5 px of ship rotation, the others by 0.3 px), with
// optional false objects. Deterministic. `trail_px` > 0 smears every star by that length
// instead, along one direction, as a ship's roll does at sea (the at-sea scenario: up to
// 18 px in its 50 ms exposures).
#pragma once

#include <random>

#include "astrodeck/core/render.hpp"

namespace astrodeck::bench {

inline RenderInput ThirtyStarFrame(const ImagingConfig& config, bool satellite_streak,
                                   int cosmic_rays, double trail_px = 0.0) {
  RenderInput input;
  std::mt19937_64 layout(17);
  std::uniform_real_distribution<double> position(20.0, 1000.0);
  std::uniform_real_distribution<double> magnitude(1.5, 7.5);
  for (int i = 0; i < 30; ++i) {
    const double col = position(layout);
    const double row = position(layout);
    const double electrons = StarElectrons(config, magnitude(layout), 1.2, input.exposure_s);
    const double smear = trail_px > 0.0 ? trail_px : (i % 5 == 0 ? 3.0 + 0.4 * (i / 5) : 0.3);
    input.stars.push_back({{col - 0.5 * smear, row - 0.2 * smear},
                           {col + 0.5 * smear, row + 0.2 * smear},
                           electrons});
  }
  if (satellite_streak) {
    input.false_objects.push_back(
        {FalseObject::Kind::kSatelliteStreak, {100.0, 900.0}, {700.0, 650.0}, 3.0e5});
  }
  for (int i = 0; i < cosmic_rays; ++i) {
    input.false_objects.push_back(
        {FalseObject::Kind::kCosmicRay, {position(layout), position(layout)}, {}, 8.0e3});
  }
  return input;
}

}  // namespace astrodeck::bench
