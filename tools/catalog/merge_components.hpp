// Merging of close component records (docs/catalog.md, "Merged components").
//
// Stellarium splits many Hipparcos entries into several records with the same HIP number, the
// components of Hipparcos' double and multiple solutions, often well under an arcsecond apart.
// A star sensor with a plate scale of ~28"/px cannot separate them: it measures the
// flux-weighted centroid of their light. MergeComponents replaces every group of records of one
// HIP number whose members all lie within a merge radius of the group's photocentre by one
// record at that photocentre, with the combined magnitude, and then sets the multiplicity flags
// (kStarFlagComponent, kStarFlagSharedHip, kStarFlagSecondary, kStarFlagMergedComponents) of all
// records from the result.
//
// Epochs. Positions must be of one epoch before they are averaged. The epoch check corrects
// single records, and in a group it has corrected some records but not the others (its
// references give one position per system, so the other components cannot be tested). A close
// group comes from one Hipparcos double-star solution, so its relative positions as stored
// should be of one epoch (the WDS separations mostly agree, docs/catalog.md), while the
// corrected record alone has moved by ~8.75 yr of motion. So the group is judged and averaged with
// its uncorrected records carried like the brightest corrected one: the rotation that took that
// record from its stored to its corrected position is applied to their stored positions. The
// merged record is then epoch-corrected as a whole. Groups that stay apart keep their records
// as the epoch check left them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/frames.hpp"

namespace astrodeck::tools {

// One record as it comes out of the reader and the epoch check.
struct ComponentRecord {
  CatalogStar star;  // position epoch-corrected when star.Has(kStarFlagEpochCorrected)
  Vec3 source_icrs = Vec3::UnitX();  // the position as stored in the source file
};

struct MergeParams {
  // A group is merged when every record lies within this angle of the group's photocentre;
  // 0 merges nothing.
  double radius_arcsec = 2.0;
};

enum class GroupOutcome {
  kMerged,   // one record at the photocentre now
  kTooWide,  // a record lies beyond the radius: the records stay apart
};

// What happened to one HIP number with several records (within the magnitude limit).
struct GroupReport {
  std::uint32_t hip = 0;
  std::size_t records = 0;
  std::size_t corrected = 0;  // records the epoch check corrected
  std::size_t carried = 0;    // uncorrected records carried with a corrected one (merged only)
  // Largest distance of a record from the photocentre, arcsec: with the positions judged and
  // averaged (carried where that applies), and with the positions as the epoch check left
  // them (differs only in partly corrected groups).
  double spread_arcsec = 0.0;
  double uncarried_spread_arcsec = 0.0;
  double shift_mas = 0.0;  // from the brightest record to the photocentre
  double v_brightest = 0.0;
  double v_combined = 0.0;      // before the rounding to 0.01 mag of a merged record
  bool motion_differs = false;  // records disagree in proper motion or parallax
  GroupOutcome outcome = GroupOutcome::kTooWide;
};

struct MergeResult {
  std::vector<CatalogStar> stars;   // sorted by HIP, then component; flags recomputed
  std::vector<GroupReport> groups;  // every HIP with >= 2 input records, ascending HIP
};

// Flux weight of a V magnitude: 10^(-0.4 V).
double FluxOfMagnitude(double v_mag);
// -2.5 log10 of the summed fluxes.
double CombinedMagnitude(const std::vector<double>& v_mags);
// The normalised flux-weighted mean of unit vectors (weights 10^(-0.4 V)).
Vec3 FluxWeightedPhotocentre(const std::vector<Vec3>& units, const std::vector<double>& v_mags);
// Angle between two directions, radians (atan2 form: exact for tiny angles).
double AngleBetween(const Vec3& a, const Vec3& b);

// `records`: every record within the magnitude limit, any order. `source_records_per_hip`: how
// many source records (any magnitude) carry each HIP number, for kStarFlagSharedHip.
//
// A group is merged when every record lies within params.radius_arcsec of its photocentre.
// A merged record has the photocentre as position, the combined magnitude rounded to 0.01 mag,
// the B-V, proper motion, parallax and kStarFlagNoProperMotion / kStarFlagNoParallax of the
// brightest record (lowest component on a tie), the lowest component index, kStarFlagMerged-
// Components, and kStarFlagEpochCorrected when any of its records was corrected.
// The multiplicity flags of every output record are then set from the output:
//   kStarFlagComponent  component index != 0;
//   kStarFlagSharedHip  the HIP number has source records that this record does not
//                       contain (another output record, or a source record beyond the
//                       magnitude limit);
//   kStarFlagSecondary  not the brightest output record of its HIP (StarCatalog::FindHip).
MergeResult MergeComponents(std::vector<ComponentRecord> records,
                            const std::unordered_map<std::uint32_t, int>& source_records_per_hip,
                            const MergeParams& params);

}  // namespace astrodeck::tools
