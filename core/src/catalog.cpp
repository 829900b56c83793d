#include "astrodeck/core/catalog.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace astrodeck {

Vec3 CatalogStar::UnitVectorIcrs() const {
  const double cd = std::cos(dec_rad);
  return Vec3(cd * std::cos(ra_rad), cd * std::sin(ra_rad), std::sin(dec_rad));
}

StarCatalog::StarCatalog(std::vector<CatalogStar> stars) : stars_(std::move(stars)) {
  index_by_hip_.reserve(stars_.size());
  for (std::size_t i = 0; i < stars_.size(); ++i) {
    const CatalogStar& star = stars_[i];
    auto [it, inserted] = index_by_hip_.emplace(star.hip, i);
    if (inserted) continue;
    const CatalogStar& held = stars_[it->second];
    const bool brighter = star.v_mag < held.v_mag ||
                          (star.v_mag == held.v_mag && star.component < held.component);
    if (brighter) it->second = i;
  }
}

const CatalogStar* StarCatalog::FindHip(std::uint32_t hip) const {
  const auto it = index_by_hip_.find(hip);
  return it == index_by_hip_.end() ? nullptr : &stars_[it->second];
}

std::size_t StarCatalog::IndexOfHip(std::uint32_t hip) const {
  const auto it = index_by_hip_.find(hip);
  return it == index_by_hip_.end() ? stars_.size() : it->second;
}

double PlateScaleRadPerPx(double pixel_pitch_mm, double focal_length_mm) {
  return std::atan(pixel_pitch_mm / focal_length_mm);
}

double SeparationFromPixels(double pixels, double plate_scale_rad_per_px) {
  return pixels * plate_scale_rad_per_px;
}

NavigationStarParams NavigationStarParamsFor(double magnitude_limit, double pixel_pitch_mm,
                                             double focal_length_mm, double separation_px) {
  NavigationStarParams params;
  params.magnitude_limit = magnitude_limit;
  params.min_separation_rad =
      SeparationFromPixels(separation_px, PlateScaleRadPerPx(pixel_pitch_mm, focal_length_mm));
  return params;
}

NavigationStarSelection SelectNavigationStars(const StarCatalog& catalog,
                                              const NavigationStarParams& params) {
  const std::size_t n = catalog.size();
  NavigationStarSelection result;

  std::vector<Vec3> unit(n);
  std::vector<std::size_t> by_dec(n);
  for (std::size_t i = 0; i < n; ++i) unit[i] = catalog[i].UnitVectorIcrs();
  std::iota(by_dec.begin(), by_dec.end(), std::size_t{0});
  std::sort(by_dec.begin(), by_dec.end(), [&](std::size_t a, std::size_t b) {
    return catalog[a].dec_rad < catalog[b].dec_rad;
  });

  const double sep = params.min_separation_rad;
  // Chord length of the separation: |u_a - u_b| < 2 sin(sep / 2), well conditioned near 0.
  const double chord = 2.0 * std::sin(0.5 * sep);
  const double chord2 = chord * chord;
  auto within_limit = [&](std::size_t i) { return catalog[i].v_mag <= params.magnitude_limit; };

  std::vector<char> drop(n, 0);
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t a = by_dec[s];
    const double dec_a = catalog[a].dec_rad;
    for (std::size_t t = s + 1; t < n; ++t) {
      const std::size_t b = by_dec[t];
      // Two directions sep apart differ by at most sep in declination.
      if (catalog[b].dec_rad - dec_a > sep) break;
      if ((unit[a] - unit[b]).squaredNorm() >= chord2) continue;
      if (!within_limit(a) && !within_limit(b)) continue;
      ++result.close_pairs;
      const bool a_brighter = catalog[a].v_mag <= catalog[b].v_mag;
      const std::size_t bright = a_brighter ? a : b;
      const std::size_t faint = a_brighter ? b : a;
      drop[faint] = 1;
      if (catalog[faint].v_mag - catalog[bright].v_mag <= params.dominance_mag) {
        drop[bright] = 1;
      }
    }
  }

  for (std::size_t i = 0; i < n; ++i) {
    if (!within_limit(i)) {
      ++result.dropped_magnitude;
    } else if ((catalog[i].flags & params.exclude_flags) != 0) {
      ++result.dropped_flags;
    } else if (drop[i]) {
      ++result.dropped_blended;
    } else {
      result.indices.push_back(i);
      result.hips.push_back(catalog[i].hip);
    }
  }
  return result;
}

}  // namespace astrodeck
