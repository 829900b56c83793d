// The lost-in-space database on disk: built once per catalog and parameters, then loaded.
//
// KEY. A 64-bit FNV-1a hash over the format version, every catalog record (HIP, component,
// position, proper motion, parallax, magnitude, flags: the bytes of the doubles), the
// navigation-star parameters and the maximum pair separation. A different catalog file, a
// different magnitude limit, blend separation or field of view gives a different key, so a
// stale database is never used. The file is CACHE_DIR/iddb-<16 hex digits>.bin.
//
// FORMAT (little-endian, this machine's layout): magic "ADIDDB\0\1", the key, then the
// counts and arrays of IdentificationDatabase, then an FNV-1a hash of everything before it.
// A file that fails any check (magic, key, sizes, trailing hash) is rebuilt and replaced;
// writes are atomic (io/atomic_file.hpp), so a crash never leaves a half-written cache.
#pragma once

#include <cstdint>
#include <string>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/identification.hpp"

namespace astrodeck::io {

std::uint64_t IdentificationCacheKey(const StarCatalog& catalog, const NavigationStarParams& params,
                                     double max_separation_rad);

// $ASTRODECK_CACHE_DIR, else $XDG_CACHE_HOME/astrodeck, else $HOME/.cache/astrodeck, else
// /tmp/astrodeck-cache.
std::string DefaultCacheDir();

struct CachedDatabase {
  IdentificationDatabase database;
  bool from_cache = false;
  std::string path;  // the cache file, empty when caching is off
  // Why the cache was not used or not written (empty when all went well). Never fatal:
  // the database is then built in memory.
  std::string note;
  double elapsed_ms = 0.0;
};

// Loads CACHE_DIR/iddb-<key>.bin when valid, else builds the database and writes the file.
// An empty `cache_dir` turns caching off.
CachedDatabase LoadOrBuildIdentificationDatabase(const StarCatalog& catalog, const NavigationStarParams& params,
                                                 double max_separation_rad, const std::string& cache_dir);

// The file format on its own (for tests).
std::string SerializeIdentificationDatabase(const IdentificationDatabase& database, std::uint64_t key);
bool DeserializeIdentificationDatabase(const std::string& bytes, std::uint64_t expected_key,
                                       IdentificationDatabase* database, std::string* error);

}  // namespace astrodeck::io
