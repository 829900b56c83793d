// The IERS finals2000A file (finals2000A.all, .data or .daily: IERS Rapid Service / Bulletin A,
// https://maia.usno.navy.mil/ser7/readme.finals2000A) as an EarthOrientationSeries.
//
// Fixed columns, 1-based: 8-15 MJD (UTC, 0h), 17 polar-motion flag (I observed, P predicted),
// 19-27 PM-x and 38-46 PM-y (arcsec), 58 UT1 flag (I / P), 59-68 UT1 - UTC (s). A day counts
// as predicted when either flag is P. The file's tail (future days without values) ends the
// series; the Bulletin B columns are not read.
#pragma once

#include <cstdint>
#include <string>

#include "astrodeck/core/earth_orientation.hpp"
#include "astrodeck/io/loaded.hpp"

namespace astrodeck::io {

// Reads the file (a regular file of at most 16 MiB; the whole series since 1973 is 3.5 MB).
// Every bad line is an error naming the file, the line, the columns and the value; the series
// is built only when there is none.
Loaded<EarthOrientationSeries> ReadFinals2000A(const std::string& path);

// What a service uses for the Earth orientation of each frame: the file's series when one is
// configured, else (and outside its days) the fixed values. The file is read again when it
// changes on disk (an operator, or a timer, replaced it: docs/deployment.md), so a service
// running for months never needs a restart for it.
class EarthOrientationSource {
 public:
  // `path` empty: the fixed values only. Otherwise the file is read now; false with *error
  // (the reader's errors) when it cannot be.
  bool Open(const std::string& path, const EarthOrientationConfig& fallback, const EarthOrientationAgeLimits& limits,
            std::string* error);

  // The values at a UTC instant. Without a series (no file, none served) the fixed values
  // (kConfigured); outside the series the fixed values too, with quality kOutOfRange and the
  // reason (degrades()).
  EarthOrientationLookup At(std::int64_t utc_unix_ns) const;
  bool has_file() const { return !path_.empty(); }
  // A series served on DDS (topic astrodeck/earth_orientation), used when there is no file:
  // false (and ignored) when the service has a file of its own. `origin` names the sender.
  bool UseServed(EarthOrientationSeries series, const std::string& origin);
  // "ORIGIN: N days, MJD a to b, observed to MJD c", or "fixed values" without a series.
  std::string Summary() const;
  const EarthOrientationSeries& series() const { return series_; }

  // Reads the file again when its modification time changed: `message` says what happened
  // (the new series' days, or why it was refused: the old one stays).
  struct Reload {
    bool changed = false;
    bool ok = true;
    std::string message;
  };
  Reload ReloadIfChanged();

 private:
  std::string path_;
  std::string origin_;  // the file, or who served the series
  EarthOrientationConfig fallback_;
  EarthOrientationAgeLimits limits_;
  EarthOrientationSeries series_;
  std::int64_t mtime_ns_ = 0;
};

}  // namespace astrodeck::io
