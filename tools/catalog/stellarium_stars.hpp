// Readers for the Hipparcos-based star files of Debian's stellarium-data package
// (/usr/share/stellarium/stars/default): the binary zone files stars_L_0v0_8.cat and the
// proper-motion table hip_pm.dat. Only the regeneration tool uses them; the project itself
// reads data/hipparcos_nav_v75.csv (astrodeck/io/catalog_file.hpp).
//
// Binary format (little-endian), as documented in docs/catalog.md:
//   header, 8 x int32: magic 0x835f040a, type (0 = 28-byte records), major 0, minor 8,
//     level L, mag_min, mag_range, mag_steps (millimag);
//   20 * 4^L uint32 star counts, one per zone of the level-L icosahedral grid;
//   the 28-byte records, zone by zone: HIP (24 bit), component (8 bit), int32 x0, x1 (position
//     in the zone's tangent plane), uint8 bV, uint8 mag, uint16 spectral index, int32 dx0, dx1
//     (0.1 mas/yr along the zone axes), int32 parallax (0.01 mas).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "astrodeck/core/frames.hpp"

namespace astrodeck::tools {

inline constexpr std::uint32_t kStellariumMagic = 0x835f040au;

struct StellariumHeader {
  std::uint32_t magic = 0;
  std::int32_t type = 0;
  std::int32_t major = 0;
  std::int32_t minor = 0;
  std::int32_t level = 0;
  std::int32_t mag_min_millimag = 0;
  std::int32_t mag_range_millimag = 0;
  std::int32_t mag_steps = 0;
};

struct StellariumStar {
  std::uint32_t hip = 0;        // 0 = not a Hipparcos star
  std::uint32_t component = 0;  // 0 = single
  Vec3 unit_icrs;               // as stored (the file's epoch, nominally J2000.0)
  std::int32_t v_millimag = 0;  // mag_min + mag * mag_range / mag_steps
  double b_v = 0.0;             // bV * 4 / 127 - 0.5
  double parallax_mas = 0.0;
  // The stored motion turned into (mu_alpha*, mu_delta) at the star. The file gives it as a
  // rate in the zone's tangent plane at the zone centre, which is up to ~10% off away from
  // the centre: use only where hip_pm.dat has no value.
  double approx_pm_ra_cosdec_mas_per_yr = 0.0;
  double approx_pm_dec_mas_per_yr = 0.0;
  std::uint32_t zone = 0;
};

struct StellariumFile {
  std::string path;
  std::uint64_t size_bytes = 0;
  StellariumHeader header;
  std::vector<StellariumStar> stars;
};

// The 20 * 4^level triangles (c0, c1, c2) of the grid, in the files' zone order.
std::vector<std::array<Vec3, 3>> StellariumZoneTriangles(int level);

// Reads and checks one file: magic, type, version, level (must equal expected_level),
// magnitude scale, and that the length is 32 + 4 * zones + 28 * stars. On failure returns
// false with a message naming the file.
bool ReadStellariumFile(const std::string& path, int expected_level, StellariumFile* out,
                        std::string* error);

struct ProperMotion {
  double pm_ra_cosdec_mas_per_yr = 0.0;
  double pm_dec_mas_per_yr = 0.0;
};

// hip_pm.dat: '#' comment lines, then "HIP mu_alpha* mu_delta" (mas/yr) per line. Errors
// name the file and line.
bool ReadProperMotionTable(const std::string& path,
                           std::unordered_map<std::uint32_t, ProperMotion>* out,
                           std::string* error);

}  // namespace astrodeck::tools
