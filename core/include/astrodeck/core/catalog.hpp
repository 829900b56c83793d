// The star catalog as plain data, and the choice of navigation stars from it.
//
// Positions are ICRS at epoch J2000.0 (radians); proper motions, parallax and magnitudes
// keep the units their names carry. Nothing here reads files: services/io
// (astrodeck/io/catalog_file.hpp) loads data/hipparcos_nav_v75.csv into a StarCatalog, and
// docs/catalog.md says where that file comes from and how far its values can be trusted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "astrodeck/core/frames.hpp"

namespace astrodeck {

// --- per-star flags (bit set in CatalogStar::flags) ---------------------------------------
// The source record is one component of a multiple system (component index != 0).
inline constexpr std::uint32_t kStarFlagComponent = 1u << 0;
// Another source record carries the same HIP number (whether or not it made the catalog).
inline constexpr std::uint32_t kStarFlagSharedHip = 1u << 1;
// Not the brightest record of its HIP number; StarCatalog::FindHip never returns it.
inline constexpr std::uint32_t kStarFlagSecondary = 1u << 2;
// The HIP number is missing from the proper-motion table: the motion is the source's own
// approximate zone-plane rate (zero for all such stars in stellarium-data 0.22.2), and the
// position is of unknown, probably arcsecond-level, accuracy. Not used as a navigation star
// by default (NavigationStarParams::exclude_flags).
inline constexpr std::uint32_t kStarFlagNoProperMotion = 1u << 3;
// The source gives no positive parallax; parallax_mas is 0.
inline constexpr std::uint32_t kStarFlagNoParallax = 1u << 4;
// The source stored this position at epoch ~J1991.25 though labelled J2000.0; it was
// detected and replaced by a J2000.0 position (docs/catalog.md, "Epoch check").
inline constexpr std::uint32_t kStarFlagEpochCorrected = 1u << 5;
// The record is the merge of several source records of this HIP number (components closer
// together than the sensor resolves): position = their flux-weighted photocentre, V = their
// combined magnitude (docs/catalog.md, "Merged components").
inline constexpr std::uint32_t kStarFlagMergedComponents = 1u << 6;
inline constexpr std::uint32_t kStarFlagsKnown = (1u << 7) - 1u;

struct CatalogStar {
  std::uint32_t hip = 0;        // Hipparcos number, > 0
  std::uint32_t component = 0;  // component index in the source (0 = single star)
  double ra_rad = 0.0;          // ICRS, epoch J2000.0, [0, 2 pi)
  double dec_rad = 0.0;         // ICRS, epoch J2000.0, [-pi/2, pi/2]
  double pm_ra_cosdec_mas_per_yr = 0.0;  // mu_alpha* = mu_alpha cos(dec)
  double pm_dec_mas_per_yr = 0.0;
  double parallax_mas = 0.0;
  double v_mag = 0.0;  // Johnson V
  double b_v = 0.0;    // B - V colour index
  std::uint32_t flags = 0;

  // [cos d cos a, cos d sin a, sin d] in ICRS components.
  Vec3 UnitVectorIcrs() const;
  bool Has(std::uint32_t flag) const { return (flags & flag) != 0; }
};

// A read-only list of stars with a HIP index. Several records may share a HIP number
// (components of a multiple star); FindHip returns the brightest of them.
class StarCatalog {
 public:
  StarCatalog() = default;
  explicit StarCatalog(std::vector<CatalogStar> stars);

  std::size_t size() const { return stars_.size(); }
  bool empty() const { return stars_.empty(); }
  const CatalogStar& operator[](std::size_t index) const { return stars_[index]; }
  const std::vector<CatalogStar>& stars() const { return stars_; }
  std::vector<CatalogStar>::const_iterator begin() const { return stars_.begin(); }
  std::vector<CatalogStar>::const_iterator end() const { return stars_.end(); }

  // The brightest record with this HIP number (lowest component index on a tie), or nullptr.
  const CatalogStar* FindHip(std::uint32_t hip) const;
  // Its index into the catalog, or size() when absent.
  std::size_t IndexOfHip(std::uint32_t hip) const;

 private:
  std::vector<CatalogStar> stars_;
  std::unordered_map<std::uint32_t, std::size_t> index_by_hip_;
};

// --- navigation stars ----------------------------------------------------------------------

// Plate scale of a pinhole camera, radians per pixel at the principal point.
double PlateScaleRadPerPx(double pixel_pitch_mm, double focal_length_mm);
// `pixels` pixels at the given plate scale, as an angle.
double SeparationFromPixels(double pixels, double plate_scale_rad_per_px);

struct NavigationStarParams {
  // Faintest V magnitude used (SensorConfig::magnitude_limit).
  double magnitude_limit = 6.5;
  // Two stars closer than this blend into one spot. Default: 2 px at the paper's A1 plate
  // scale (13 um / 94.938 mm = 28.24"), i.e. 56.5".
  double min_separation_rad = 2.0 * 0.013 / 94.938;
  // In a close pair, the brighter star is kept only when the fainter one is more than this
  // many magnitudes fainter (flux ratio < 10^(-0.4 m)); otherwise both are dropped.
  double dominance_mag = 2.5;
  // Stars with any of these flags are not kept (they still count as blending neighbours).
  std::uint32_t exclude_flags = kStarFlagNoProperMotion;
};

// Default parameters for a camera: magnitude limit and a separation of `separation_px`
// pixels at its plate scale.
NavigationStarParams NavigationStarParamsFor(double magnitude_limit, double pixel_pitch_mm,
                                             double focal_length_mm,
                                             double separation_px = 2.0);

struct NavigationStarSelection {
  std::vector<std::size_t> indices;  // kept stars, indices into the catalog, ascending
  std::vector<std::uint32_t> hips;   // their HIP numbers, same order
  std::size_t dropped_magnitude = 0;  // fainter than magnitude_limit
  std::size_t dropped_flags = 0;      // within the limit but with a flag in exclude_flags
  std::size_t dropped_blended = 0;    // within the limit, allowed, but with a too-close
                                      // neighbour
  std::size_t close_pairs = 0;        // pairs closer than min_separation_rad with at least
                                      // one star within the magnitude limit
};

// Keeps the stars with v_mag <= magnitude_limit, none of exclude_flags and no blending
// neighbour. Each dropped star is counted once, under the first reason in the order
// magnitude, flags, blending.
//
// Every catalog star counts as a neighbour, also those fainter than the limit: the sensor
// still images them, and a blend shifts the centroid whoever is fainter. For a pair closer
// than min_separation_rad:
//   - if one is more than dominance_mag fainter, the fainter is dropped and the brighter
//     kept: its centroid moves by at most f / (1 + f) of the separation with
//     f = 10^(-0.4 dominance_mag) (9% at 2.5 mag, i.e. <= 0.18 px for a 2 px pair);
//   - otherwise both are dropped: the spot's centroid sits between them and matches neither.
// Stars fainter than the catalog's own limit are not known here and cannot be checked.
//
// The pair search sorts by declination and sweeps a band of min_separation_rad, then tests
// the angle between unit vectors: O(N log N + pairs in band).
NavigationStarSelection SelectNavigationStars(const StarCatalog& catalog,
                                              const NavigationStarParams& params);

}  // namespace astrodeck
