// Lost-in-space star identification (no prior attitude): which catalog star is each detected
// spot, and the coarse attitude that follows from the match.
//
// ALGORITHM (after Mortari et al., "The Pyramid Star Identification Technique", 2004)
//
//   Database: every pair of navigation stars closer than max_separation_rad (the field-of-view
//   diagonal), sorted by their angle, with a k-vector (Mortari 1997) over the sorted angles:
//   the candidate pairs for an observed angle +- tolerance are found in O(1) plus the number
//   of hits. Pairs also give each star its neighbour list (all stars that can share an image
//   with it), used to predict the field. Built in memory here; io/identification_cache.hpp
//   keeps it on disk, keyed by catalog and parameters.
//
//   Identification:
//     1. the brightest max_detections detections (by flux) become sensor unit vectors w_i;
//     2. detection triples (i, j, k) are tried in Pyramid order (short index jumps first, so
//        one false or missing spot does not stall the search);
//     3. for each side, the catalog pairs within pair_tolerance_rad of the observed angle;
//        catalog triangles (a, b, c) consistent on all three sides and with the same sign of
//        the triple product w_i . (w_j x w_k) vs v_a . (v_b x v_c) (no mirror images);
//     4. per catalog triangle: a 3-star QUEST attitude; every other detection is rotated into
//        the catalog frame and matched to the nearest neighbour of a; a 4th star (the
//        pyramid) must match with all three angles to a, b, c within the tolerance;
//     5. verification: QUEST on the 4 stars, every navigation star near a is projected through
//        the camera, detections (all of them, up to max_verify_detections) are matched to
//        the predicted positions within verify_gate_rad; QUEST again on all matched stars
//        and a second matching pass; then leave-one-out: a matched star that the attitude
//        from the others does not put within the gate is dropped (worst first);
//     6. false-match probability: under the hypothesis that the attitude is wrong, a
//        detection finds a navigation star inside a cone of radius r by chance with
//        probability 1 - exp(-rho pi r^2) (rho = navigation stars per steradian). The
//        pyramid star was searched among the m detections outside the triangle with
//        r = gate + tolerance: chance min(1, m p4). The other k - 1 matches (r = gate) have
//        the binomial tail P(X >= k - 1; m - 1, p). Their product is multiplied by the
//        number of catalog triangles tested so far (a union bound over hypotheses).
//        Accepted when this is <= max_false_match_probability. The model ignores that the
//        re-fit attitude pulls matches in, so it is somewhat optimistic; the default
//        threshold is set from the benchmark's measured wrong rate.
//     If two hypotheses of one detection triple pass with attitudes more than a gate apart
//     the triple is ambiguous and the search continues. A solution is returned at once when
//     its false-match probability is very small, else kept as tentative while the search
//     goes on (IdentificationConfig). kAmbiguous is returned when nothing unique was found
//     but an ambiguous triple or tied tentative solutions were.
//
// FRAMES AND TOLERANCE
//
//   The catalog side works in ICRS J2000 unit vectors (CatalogStar::UnitVectorIcrs()), not
//   apparent places. Pair angles are invariant to the attitude, and the apparent-place
//   effects change them only a little: annual aberration (20.5") mostly shifts the field
//   as a whole, changing a 11 deg pair angle by ~4"; proper motion over ~25 years is < 1"
//   for most stars. Atmospheric refraction compresses the field vertically: ~58" cot(E)
//   changes by ~32" across 8 deg at elevation 30 deg (69" at 20 deg). Centroid errors add
//   ~2 x 3". The default pair tolerance of 60" therefore covers boresight elevations down to
//   ~25 deg; lower pointings need a wider tolerance (or refraction-corrected w_i).
//
//   The returned attitude R_icrs_from_sensor maps sensor components to ICRS (J2000 catalog)
//   components: v_icrs ~= R_icrs_from_sensor * w_sensor. It absorbs the field-average
//   aberration and refraction, so it is a coarse (tens of arcsec) attitude; the precise one
//   comes from EstimateAttitude with apparent-place reference vectors of the matched stars.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/extraction.hpp"
#include "astrodeck/core/frames.hpp"

namespace astrodeck {

// One catalog pair: navigation-star indices (into IdentificationDatabase::stars), a < b.
struct StarPairEntry {
  double angle_rad = 0.0;
  std::uint32_t a = 0;
  std::uint32_t b = 0;
};

struct IdentificationStar {
  std::uint32_t hip = 0;
  std::size_t catalog_index = 0;  // into the StarCatalog it was built from
  Vec3 u_icrs = Vec3::UnitX();
  double v_mag = 0.0;
};

struct IdentificationDatabase {
  std::vector<IdentificationStar> stars;  // the navigation stars, catalog order
  std::vector<StarPairEntry> pairs;       // angle_rad ascending
  double max_separation_rad = 0.0;
  // k-vector over pairs[].angle_rad: bin b covers [k_start + b k_step, k_start + (b+1) k_step);
  // k_vector[b] = number of pairs with angle < k_start + b k_step, b = 0..bins.
  double k_start_rad = 0.0;
  double k_step_rad = 1.0;
  std::vector<std::uint32_t> k_vector;
  // Neighbours (all stars within max_separation_rad), CSR: star s has
  // neighbours[neighbour_offsets[s] .. neighbour_offsets[s+1]).
  std::vector<std::uint32_t> neighbour_offsets;
  std::vector<std::uint32_t> neighbours;
  // Navigation stars per steradian (stars.size() / 4 pi).
  double density_per_sr = 0.0;

  bool empty() const { return stars.empty(); }
  // Index range [first, last) into `pairs` of all pairs with lo <= angle <= hi.
  std::pair<std::size_t, std::size_t> PairsInRange(double lo_rad, double hi_rad) const;
};

// Navigation stars of `catalog` by SelectNavigationStars(catalog, params), all their pairs
// closer than `max_separation_rad` (use PinholeCamera::FieldOfViewDiagonalRad()).
// O(N^2 / 2) dot products for N stars (~8,000 at V 6.5: well under a second).
IdentificationDatabase BuildIdentificationDatabase(const StarCatalog& catalog,
                                                   const NavigationStarParams& params,
                                                   double max_separation_rad);

struct IdentificationConfig {
  // Brightest detections used to form triangles.
  int max_detections = 12;
  // Detections (brightest first) matched against the predicted field in verification.
  int max_verify_detections = 60;
  // Tolerance on each observed pair angle (see the header comment), radians.
  double pair_tolerance_rad = 60.0 * kArcsecToRad;
  // Radius within which a detection matches a predicted star in verification, radians.
  double verify_gate_rad = 60.0 * kArcsecToRad;
  // A solution with a false-match probability at most immediate_false_match_probability is
  // returned at once. One between that and max_false_match_probability is tentative: the
  // search goes on through all triples (or to a limit); at the end the tentative solution
  // with the most matched stars is returned when no other distinct one has as many,
  // otherwise kAmbiguous.
  double immediate_false_match_probability = 1e-6;
  double max_false_match_probability = 1e-3;
  // Matched stars needed (>= 4: the pyramid).
  int min_matched_stars = 4;
  // Search limits: catalog triangles tested and wall-clock time (0 = none).
  int max_hypotheses = 20000;
  double time_limit_ms = 0.0;
};

enum class IdentificationStatus {
  kOk,
  kTooFewStars,  // fewer than min_matched_stars detections
  kNoMatch,      // no hypothesis passed verification (or a search limit was hit)
  kAmbiguous,    // only detection triples with several passing, different attitudes
};
const char* IdentificationStatusName(IdentificationStatus status);

struct IdentifiedStar {
  std::size_t detection_index = 0;  // into the input detections
  std::uint32_t hip = 0;
  std::size_t nav_index = 0;        // into IdentificationDatabase::stars
  double residual_arcsec = 0.0;     // with the final attitude
};

struct IdentificationResult {
  IdentificationStatus status = IdentificationStatus::kNoMatch;
  std::vector<IdentifiedStar> matches;  // kOk only; detection_index ascending
  std::optional<Mat3> R_icrs_from_sensor;  // kOk only
  int verified_stars = 0;           // matches.size()
  int predicted_in_field = 0;       // navigation stars the attitude puts inside the image
  double false_match_probability = 1.0;
  double residual_rms_arcsec = 0.0;
  // Diagnostics.
  int detections_used = 0;          // for triangles
  int triples_tried = 0;
  int hypotheses_tested = 0;        // consistent catalog triangles verified
  int candidate_pairs_scanned = 0;
  int tentative_solutions = 0;      // distinct tentative solutions seen before the answer
  double elapsed_ms = 0.0;
  bool ok() const { return status == IdentificationStatus::kOk; }
};

// Identifies `detections` (centroids in pixels of `camera`; flux orders them) against `db`.
IdentificationResult IdentifyStars(const IdentificationDatabase& db, const PinholeCamera& camera,
                                   const std::vector<DetectedStar>& detections,
                                   const IdentificationConfig& config = {});

}  // namespace astrodeck
