#include "merge_components.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>

namespace astrodeck::tools {
namespace {

bool BrighterRecord(const CatalogStar& a, const CatalogStar& b) {
  return a.v_mag != b.v_mag ? a.v_mag < b.v_mag : a.component < b.component;
}

void SetPosition(const Vec3& u, CatalogStar* star) {
  star->ra_rad = WrapTwoPi(std::atan2(u.y(), u.x()));
  star->dec_rad = std::atan2(u.z(), std::hypot(u.x(), u.y()));
}

double LargestDistance(const std::vector<Vec3>& units, const Vec3& centre) {
  double largest = 0.0;
  for (const Vec3& u : units) largest = std::max(largest, AngleBetween(u, centre));
  return largest;
}

// The rotation that takes `from` to `to` about their common perpendicular.
Eigen::Quaterniond RotationBetween(const Vec3& from, const Vec3& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to);
}

}  // namespace

double FluxOfMagnitude(double v_mag) {
  return std::pow(10.0, -0.4 * v_mag);
}

double CombinedMagnitude(const std::vector<double>& v_mags) {
  double flux = 0.0;
  for (double v : v_mags) flux += FluxOfMagnitude(v);
  return -2.5 * std::log10(flux);
}

Vec3 FluxWeightedPhotocentre(const std::vector<Vec3>& units, const std::vector<double>& v_mags) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < units.size() && i < v_mags.size(); ++i) {
    sum += FluxOfMagnitude(v_mags[i]) * units[i];
  }
  return sum.normalized();
}

double AngleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

MergeResult MergeComponents(std::vector<ComponentRecord> records,
                            const std::unordered_map<std::uint32_t, int>& source_records_per_hip,
                            const MergeParams& params) {
  std::sort(records.begin(), records.end(), [](const ComponentRecord& a, const ComponentRecord& b) {
    return a.star.hip != b.star.hip ? a.star.hip < b.star.hip : a.star.component < b.star.component;
  });
  const double radius_rad = params.radius_arcsec * kArcsecToRad;
  MergeResult result;
  std::vector<int> contained;  // source records held by each output record
  result.stars.reserve(records.size());
  contained.reserve(records.size());

  for (std::size_t first = 0; first < records.size();) {
    std::size_t last = first + 1;
    while (last < records.size() && records[last].star.hip == records[first].star.hip) ++last;
    const std::size_t n = last - first;
    if (n == 1) {
      result.stars.push_back(records[first].star);
      contained.push_back(1);
      first = last;
      continue;
    }

    GroupReport report;
    report.hip = records[first].star.hip;
    report.records = n;
    std::size_t brightest = first;
    std::size_t brightest_corrected = last;  // none
    std::vector<double> v_mags;
    std::vector<Vec3> written;
    for (std::size_t i = first; i < last; ++i) {
      const CatalogStar& s = records[i].star;
      if (BrighterRecord(s, records[brightest].star)) brightest = i;
      if (s.Has(kStarFlagEpochCorrected)) {
        ++report.corrected;
        if (brightest_corrected == last || BrighterRecord(s, records[brightest_corrected].star)) {
          brightest_corrected = i;
        }
      }
      const CatalogStar& b = records[first].star;
      if (s.pm_ra_cosdec_mas_per_yr != b.pm_ra_cosdec_mas_per_yr ||
          s.pm_dec_mas_per_yr != b.pm_dec_mas_per_yr || s.parallax_mas != b.parallax_mas ||
          (s.flags & (kStarFlagNoProperMotion | kStarFlagNoParallax)) !=
              (b.flags & (kStarFlagNoProperMotion | kStarFlagNoParallax))) {
        report.motion_differs = true;
      }
      v_mags.push_back(s.v_mag);
      written.push_back(s.UnitVectorIcrs());
    }
    report.v_brightest = records[brightest].star.v_mag;
    report.v_combined = CombinedMagnitude(v_mags);
    report.uncarried_spread_arcsec =
        LargestDistance(written, FluxWeightedPhotocentre(written, v_mags)) * kRadToArcsec;

    // The positions to judge and average: as written, except that in a partly corrected group
    // the uncorrected records are carried like the brightest corrected one (see the header).
    std::vector<Vec3> units = written;
    std::size_t carried = 0;
    if (report.corrected > 0 && report.corrected < n) {
      const Eigen::Quaterniond carry = RotationBetween(records[brightest_corrected].source_icrs,
                                                       written[brightest_corrected - first]);
      for (std::size_t i = first; i < last; ++i) {
        if (records[i].star.Has(kStarFlagEpochCorrected)) continue;
        units[i - first] = (carry * records[i].source_icrs).normalized();
        ++carried;
      }
    }
    const Vec3 centre = FluxWeightedPhotocentre(units, v_mags);
    report.spread_arcsec = LargestDistance(units, centre) * kRadToArcsec;
    report.shift_mas = AngleBetween(written[brightest - first], centre) * kRadToArcsec * 1e3;
    if (radius_rad > 0.0 && report.spread_arcsec * kArcsecToRad <= radius_rad) {
      report.outcome = GroupOutcome::kMerged;
      report.carried = carried;
    } else {
      report.outcome = GroupOutcome::kTooWide;
    }

    if (report.outcome == GroupOutcome::kMerged) {
      CatalogStar merged = records[brightest].star;
      SetPosition(centre, &merged);
      merged.v_mag = std::round(report.v_combined * 100.0) / 100.0;
      merged.component = records[first].star.component;  // sorted: the lowest index
      merged.flags &= kStarFlagNoProperMotion | kStarFlagNoParallax;
      merged.flags |= kStarFlagMergedComponents;
      if (report.corrected > 0) merged.flags |= kStarFlagEpochCorrected;
      result.stars.push_back(merged);
      contained.push_back(static_cast<int>(n));
    } else {
      for (std::size_t i = first; i < last; ++i) {
        result.stars.push_back(records[i].star);
        contained.push_back(1);
      }
    }
    result.groups.push_back(report);
    first = last;
  }

  // Multiplicity flags from the output.
  const std::uint32_t multiplicity = kStarFlagComponent | kStarFlagSharedHip | kStarFlagSecondary;
  for (std::size_t i = 0; i < result.stars.size(); ++i) {
    CatalogStar& s = result.stars[i];
    s.flags &= ~multiplicity;
    if (s.component != 0) s.flags |= kStarFlagComponent;
    const auto it = source_records_per_hip.find(s.hip);
    const int in_source = it != source_records_per_hip.end() ? it->second : 1;
    if (in_source > contained[i]) s.flags |= kStarFlagSharedHip;
  }
  const StarCatalog index(result.stars);
  for (std::size_t i = 0; i < result.stars.size(); ++i) {
    if (index.IndexOfHip(result.stars[i].hip) != i) result.stars[i].flags |= kStarFlagSecondary;
  }
  return result;
}

}  // namespace astrodeck::tools
