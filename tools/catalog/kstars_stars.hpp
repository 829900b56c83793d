// Readers for the Hipparcos-derived star files of Debian's kstars-data package
// (/usr/share/kstars). The regeneration tool uses them only to check, and where needed to
// correct, the epoch of Stellarium's positions (docs/catalog.md, "Epoch check"). Neither file
// carries HIP numbers: stars are matched by position and magnitude.
//
// stars.dat (text, 125,982 stars, V <= 9): one star per line, '#' comment lines. Columns
// (0-based): 0-8 RA "hhmmss.ss", 10-18 Dec "sddmmss.s", 20-28 mu_alpha* and 29-37 mu_delta
// ("s000000.0", mas/yr), 38-44 parallax ("00000.0", mas), 46-50 V, 51-55 B-V, then spectral
// type and names. The positions are J2000.0: Hipparcos (ESA 1997) positions carried from
// J1991.25, rounded to 0.01 s and 0.1" twice (so off by up to one unit). Declinations whose
// seconds were 59.05 .. 59.95 are printed as "00.0" of the next minute (|Dec| up to 0.95" too
// large): `dec_seconds_rolled` marks every "00.0". RA seconds can read "60.00" (12 lines),
// which is exact.
//
// namedstars.dat, unnamedstars.dat (binary, 1,615 + 41,249 stars, V <= 8), little-endian:
//   124-byte description text; uint16 byte-order mark 0x4b53; uint8 format version (1);
//   uint16 field count (11); per field 16 bytes: char[10] name, int8 size, uint8 type,
//   int32 scale; uint32 index size N (512: HTM level 3); N x (uint32 trixel id, uint32 file
//   offset of its first record, uint32 record count); int16 faint V x 100, int8 HTM level,
//   uint16 largest trixel; then 32-byte records: int32 RA (hours x 1e6), int32 Dec (deg x 1e5),
//   int32 mu_alpha* and mu_delta (mas/yr x 10), int32 parallax (mas x 10), int32 HD number,
//   int16 V x 100, int16 B-V x 100, char[2] spectral type, uint8 flags, uint8 unused.
//   The positions are rounded to 1e-6 h (54 mas x cos Dec) and 1e-5 deg (36 mas). Their epoch
//   is not uniform: most are J2000.0, but many (Sirius, Vega, Polaris ...) are the Hipparcos
//   J1991.25 positions, and the file does not say which.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "astrodeck/core/frames.hpp"

namespace astrodeck::tools {

struct KStarsTextStar {
  double ra_deg = 0.0;
  double dec_deg = 0.0;
  double pm_ra_cosdec_mas_per_yr = 0.0;
  double pm_dec_mas_per_yr = 0.0;
  double parallax_mas = 0.0;
  double v_mag = 0.0;
  bool dec_seconds_rolled = false;  // Dec seconds printed "00.0": see above
  int line = 0;
};

struct KStarsTextFile {
  std::string path;
  std::uint64_t size_bytes = 0;
  std::uint64_t fnv1a64 = 0;  // of the whole file, to name the input exactly
  std::vector<KStarsTextStar> stars;
  std::size_t rolled_declinations = 0;
};

// Reads and checks stars.dat. Every error names the file and line.
bool ReadKStarsTextFile(const std::string& path, KStarsTextFile* out, std::string* error);

// Parses one data line of stars.dat (exposed for the tests). On failure returns false and
// says which column is bad.
bool ParseKStarsTextLine(const std::string& line, KStarsTextStar* star, std::string* error);

struct KStarsBinaryStar {
  double ra_deg = 0.0;
  double dec_deg = 0.0;
  double pm_ra_cosdec_mas_per_yr = 0.0;
  double pm_dec_mas_per_yr = 0.0;
  double parallax_mas = 0.0;
  double v_mag = 0.0;
  std::uint32_t hd = 0;  // 0 = none
};

struct KStarsBinaryFile {
  std::string path;
  std::uint64_t size_bytes = 0;
  std::uint64_t fnv1a64 = 0;
  int htm_level = 0;
  double faint_v_mag = 0.0;
  std::vector<KStarsBinaryStar> stars;
};

// Reads and checks a namedstars.dat / unnamedstars.dat file: byte-order mark, version, the
// field table (names, sizes, types and scales as listed above), the index (trixel ids 0..N-1,
// N = 8 * 4^level, records contiguous) and that the records end exactly at the end of the file.
bool ReadKStarsBinaryFile(const std::string& path, KStarsBinaryFile* out, std::string* error);

// File fingerprints use FNV-1a 64 (astrodeck/core/hash.hpp).

}  // namespace astrodeck::tools
