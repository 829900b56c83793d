// The project's star catalog file (data/hipparcos_nav_v75.csv): comment lines starting with
// '#', one header line naming the columns, then one star per line. docs/catalog.md
// describes the columns; tools/catalog/ regenerates the file.
//
// Loading never throws: it returns the catalog together with every error found (up to a
// cap), each naming the file, the line, the column and the offending value, in the same
// ConfigError form as the YAML loaders.
#pragma once

#include <string>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/io/loaded.hpp"

namespace astrodeck::io {

// The header line, in this order. Units: degrees for ra/dec (ICRS, epoch J2000.0), mas/yr
// for proper motions (mu_alpha* = mu_alpha cos dec), mas for parallax, magnitudes for V and
// B-V; flags is the decimal bit set of core/catalog.hpp (kStarFlag*).
inline constexpr const char* kCatalogHeader =
    "hip,component,ra_deg,dec_deg,pm_ra_cosdec_mas_per_yr,pm_dec_mas_per_yr,parallax_mas,"
    "v_mag,b_v,flags";

// At most this many errors are reported per file; one more says that the rest were skipped.
inline constexpr int kMaxCatalogErrors = 50;

Loaded<StarCatalog> LoadCatalog(const std::string& path);
// Same, on the file's text; `name` stands in for the file name in errors.
Loaded<StarCatalog> ParseCatalog(const std::string& text, const std::string& name);

// The file text: `header_comment` (each of its lines prefixed with "# "), the header line and
// one line per star. Decimals written: ra/dec 10 (0.4 uas), proper motions, parallax and V 2,
// B-V 3. Loading the text gives back the same values rounded to those decimals.
std::string FormatCatalog(const StarCatalog& catalog, const std::string& header_comment);

// Writes FormatCatalog(...) to `path` atomically: to a temporary file in the same folder,
// flushed to disk, then renamed over `path`. On failure returns false with a message naming
// the file in *error, and leaves any existing `path` untouched.
bool WriteCatalog(const std::string& path, const StarCatalog& catalog,
                  const std::string& header_comment, std::string* error);

}  // namespace astrodeck::io
