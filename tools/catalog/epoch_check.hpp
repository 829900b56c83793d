// Epoch check of Stellarium's positions against KStars' Hipparcos-derived files
// (docs/catalog.md, "Epoch check"). Some Stellarium positions labelled J2000.0 are really of
// epoch ~J1991.25-J1992 (the Hipparcos / Tycho observation epoch). For each Stellarium star
// this decides, from KStars' J2000.0 text catalog stars.dat, whether the star sits where it
// should at J2000.0 or where it was ~8.75 years earlier, and for the stale ones computes a
// J2000.0 position from KStars' finer binary positions.
//
// The decision is a bounded-error test. stars.dat positions are Hipparcos positions carried to
// J2000.0 and rounded twice to 0.01 s / 0.1", so the true J2000.0 position lies within one
// rounding unit of them (150 mas x cos Dec in RA, 100 mas in Dec; 1" more in Dec where the
// seconds were printed "00.0", see kstars_stars.hpp). With m = (proper motion) x 8.75 yr:
//   H_J2000: Stellarium - reference is inside that box (widened by `allowance_mas`);
//   H_stale: Stellarium + m - reference is inside that box, widened further along each axis
//            by `stale_spread_yr` x |motion| because the stale positions are of epoch
//            J1991.25 + 0 .. 0.8 yr.
// A star is stale when H_stale fits and H_J2000 does not; undecided when both fit (its motion
// is too small to tell, so any error is below ~2 boxes); inconsistent when neither fits
// (mostly components of multiple stars, where the references give the system).
#pragma once

#include <cstdint>
#include <vector>

#include "astrodeck/core/frames.hpp"
#include "kstars_stars.hpp"

namespace astrodeck::tools {

struct EpochCheckParams {
  double years = 8.75;                  // J1991.25 -> J2000.0
  double allowance_mas = 20.0;          // Stellarium's own error, Hipparcos 1997 vs 2007 at J2000
  double stale_spread_yr = 0.8;         // stale epochs are J1991.25 + 0 .. 0.8 yr
  double text_ra_unit_mas = 150.0;      // x cos Dec: 0.01 s, rounded twice -> one unit
  double text_dec_unit_mas = 100.0;     // 0.1", rounded twice -> one unit
  double text_rolled_dec_mas = 1000.0;  // Dec seconds printed "00.0": up to 0.95" too large
  double binary_ra_half_mas = 27.0;     // x cos Dec: 1e-6 h, rounded once
  double binary_dec_half_mas = 18.0;    // 1e-5 deg, rounded once
  double max_delta_v = 1.0;             // magnitude window for a match
  double search_margin_arcsec = 2.0;    // matches are sought within |m| + this
};

struct EpochInput {
  Vec3 unit_icrs;  // Stellarium's position as stored (labelled J2000.0)
  double v_mag = 0.0;
  double pm_ra_cosdec_mas_per_yr = 0.0;
  double pm_dec_mas_per_yr = 0.0;
  double parallax_mas = 0.0;
};

enum class EpochVerdict {
  kNoReference,   // no stars.dat star within reach and the magnitude window
  kJ2000,         // only H_J2000 fits: Stellarium's position is J2000.0
  kUndecided,     // both fit: the motion is too small to tell
  kStale,         // only H_stale fits: corrected
  kInconsistent,  // neither fits
};

enum class CorrectionSource {
  kNone,
  kKStarsJ1991,  // KStars binary position, J1991.25, carried to J2000.0 (eraPmsafe)
  kKStarsJ2000,  // KStars binary position, already J2000.0
  kStellarium,   // Stellarium's position carried 8.75 yr (eraPmsafe): no KStars binary match
};

struct EpochResult {
  EpochVerdict verdict = EpochVerdict::kNoReference;
  CorrectionSource source = CorrectionSource::kNone;
  Vec3 corrected_icrs = Vec3::Zero();  // J2000.0; set when verdict == kStale
  double fit_j2000 = 0.0;              // normalised residuals: <= 1 means the hypothesis fits
  double fit_stale = 0.0;
  int text_line = 0;  // stars.dat line of the reference (0 = none)
};

// Carries an ICRS position from J1991.25 to J2000.0 with ERFA's eraPmsafe (rigorous space
// motion, radial velocity 0). Returns false when ERFA reports an error.
bool PropagateJ1991ToJ2000(const Vec3& unit_j1991, double pm_ra_cosdec_mas_per_yr,
                           double pm_dec_mas_per_yr, double parallax_mas, Vec3* unit_j2000);

class KStarsReference {
 public:
  KStarsReference(const std::vector<KStarsTextStar>& text,
                  const std::vector<KStarsBinaryStar>& binary, EpochCheckParams params = {});

  EpochResult Check(const EpochInput& star) const;
  const EpochCheckParams& params() const { return params_; }

 private:
  struct Entry {
    double dec_rad;
    Vec3 unit;
    std::size_t index;
  };
  // Entries within `radius_rad` of `u`, in index order.
  std::vector<std::size_t> Near(const std::vector<Entry>& sorted, const Vec3& u,
                                double radius_rad) const;

  std::vector<KStarsTextStar> text_;
  std::vector<KStarsBinaryStar> binary_;
  std::vector<Entry> text_by_dec_;
  std::vector<Entry> binary_by_dec_;
  EpochCheckParams params_;
};

}  // namespace astrodeck::tools
