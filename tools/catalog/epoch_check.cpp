#include "epoch_check.hpp"

#include <erfa.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace astrodeck::tools {
namespace {

constexpr double kMasToRad = kArcsecToRad / 1000.0;
constexpr double kRadToMas = kRadToArcsec * 1000.0;
constexpr double kJ1991_25 = 2448349.0625;  // JD (TT) of J1991.25
constexpr double kJ2000 = 2451545.0;

Vec3 UnitFromRaDecDeg(double ra_deg, double dec_deg) {
  const double a = ra_deg * kDegToRad;
  const double d = dec_deg * kDegToRad;
  return Vec3(std::cos(d) * std::cos(a), std::cos(d) * std::sin(a), std::sin(d));
}

// Gnomonic tangent plane at a unit vector: x east, y north, in mas.
struct TangentPlane {
  explicit TangentPlane(const Vec3& u) : centre(u) {
    const Vec3 z_cross = Vec3::UnitZ().cross(u);
    east = z_cross.norm() > 0.0 ? z_cross.normalized() : Vec3::UnitY();
    north = u.cross(east);
  }
  // Offsets of v (within a hemisphere of the centre).
  void Offsets(const Vec3& v, double* x_mas, double* y_mas) const {
    const double w = v.dot(centre);
    *x_mas = v.dot(east) / w * kRadToMas;
    *y_mas = v.dot(north) / w * kRadToMas;
  }
  Vec3 Point(double x_mas, double y_mas) const {
    return (centre + x_mas * kMasToRad * east + y_mas * kMasToRad * north).normalized();
  }
  Vec3 centre, east, north;
};

struct Interval {
  double lo, hi;
  double Normalised(double v) const { return std::fabs(v - 0.5 * (lo + hi)) / (0.5 * (hi - lo)); }
  double Clamp(double v) const { return std::min(hi, std::max(lo, v)); }
};

// The region, relative to a stars.dat reference, where the true J2000.0 position can be:
// one rounding unit (plus `extra`) in each axis, and 1" more towards the equator in Dec when
// the seconds were printed "00.0".
struct Box {
  Interval x, y;
  double Fit(double rx, double ry) const { return std::max(x.Normalised(rx), y.Normalised(ry)); }
};

Box ReferenceBox(const KStarsTextStar& t, const EpochCheckParams& p, double extra_x_mas,
                 double extra_y_mas) {
  const double cos_dec = std::cos(t.dec_deg * kDegToRad);
  const double hx = p.text_ra_unit_mas * cos_dec + extra_x_mas;
  const double hy = p.text_dec_unit_mas + extra_y_mas;
  Box box{{-hx, hx}, {-hy, hy}};
  if (t.dec_seconds_rolled) {
    // printed |Dec| = true |Dec| + 0 .. 0.95": residual = S - printed = true residual -+ that.
    if (t.dec_deg >= 0.0) {
      box.y.lo -= p.text_rolled_dec_mas;
    } else {
      box.y.hi += p.text_rolled_dec_mas;
    }
  }
  return box;
}

}  // namespace

bool PropagateJ1991ToJ2000(const Vec3& unit_j1991, double pm_ra_cosdec_mas_per_yr,
                           double pm_dec_mas_per_yr, double parallax_mas, Vec3* unit_j2000) {
  const double ra = std::atan2(unit_j1991.y(), unit_j1991.x());
  const double dec = std::atan2(unit_j1991.z(), std::hypot(unit_j1991.x(), unit_j1991.y()));
  const double cos_dec = std::cos(dec);
  if (!(cos_dec > 1e-12)) return false;
  double ra2 = 0.0, dec2 = 0.0, pmr2 = 0.0, pmd2 = 0.0, px2 = 0.0, rv2 = 0.0;
  const int status =
      eraPmsafe(ra, dec, pm_ra_cosdec_mas_per_yr * kMasToRad / cos_dec,
                pm_dec_mas_per_yr * kMasToRad, std::max(parallax_mas, 0.0) / 1000.0, 0.0, kJ1991_25,
                0.0, kJ2000, 0.0, &ra2, &dec2, &pmr2, &pmd2, &px2, &rv2);
  // Status +1 (parallax too small, a minimum was used) is harmless for the direction.
  if (status < 0 || status > 1) return false;
  *unit_j2000 =
      Vec3(std::cos(dec2) * std::cos(ra2), std::cos(dec2) * std::sin(ra2), std::sin(dec2));
  return true;
}

KStarsReference::KStarsReference(const std::vector<KStarsTextStar>& text,
                                 const std::vector<KStarsBinaryStar>& binary,
                                 EpochCheckParams params)
    : text_(text), binary_(binary), params_(params) {
  text_by_dec_.reserve(text_.size());
  for (std::size_t i = 0; i < text_.size(); ++i) {
    text_by_dec_.push_back(
        {text_[i].dec_deg * kDegToRad, UnitFromRaDecDeg(text_[i].ra_deg, text_[i].dec_deg), i});
  }
  binary_by_dec_.reserve(binary_.size());
  for (std::size_t i = 0; i < binary_.size(); ++i) {
    binary_by_dec_.push_back({binary_[i].dec_deg * kDegToRad,
                              UnitFromRaDecDeg(binary_[i].ra_deg, binary_[i].dec_deg), i});
  }
  auto by_dec = [](const Entry& a, const Entry& b) {
    return a.dec_rad != b.dec_rad ? a.dec_rad < b.dec_rad : a.index < b.index;
  };
  std::sort(text_by_dec_.begin(), text_by_dec_.end(), by_dec);
  std::sort(binary_by_dec_.begin(), binary_by_dec_.end(), by_dec);
}

std::vector<std::size_t> KStarsReference::Near(const std::vector<Entry>& sorted, const Vec3& u,
                                               double radius_rad) const {
  const double dec = std::atan2(u.z(), std::hypot(u.x(), u.y()));
  const double min_cos = std::cos(radius_rad);
  auto first = std::lower_bound(sorted.begin(), sorted.end(), dec - radius_rad,
                                [](const Entry& e, double d) { return e.dec_rad < d; });
  std::vector<std::size_t> found;
  for (auto it = first; it != sorted.end() && it->dec_rad <= dec + radius_rad; ++it) {
    if (it->unit.dot(u) >= min_cos) found.push_back(it->index);
  }
  std::sort(found.begin(), found.end());
  return found;
}

EpochResult KStarsReference::Check(const EpochInput& s) const {
  const EpochCheckParams& p = params_;
  EpochResult result;
  const TangentPlane plane(s.unit_icrs);
  // m: the motion over 8.75 yr, linear in the tangent plane (mas).
  const double mx = s.pm_ra_cosdec_mas_per_yr * p.years;
  const double my = s.pm_dec_mas_per_yr * p.years;
  const double radius = (std::hypot(mx, my) / 1000.0 + p.search_margin_arcsec) * kArcsecToRad;
  const double spread_x = p.stale_spread_yr * std::fabs(s.pm_ra_cosdec_mas_per_yr);
  const double spread_y = p.stale_spread_yr * std::fabs(s.pm_dec_mas_per_yr);

  // The stars.dat reference that fits one of the hypotheses best.
  const KStarsTextStar* ref = nullptr;
  double ref_x = 0.0, ref_y = 0.0;  // the reference's J2000.0 position relative to Stellarium's
  double best = std::numeric_limits<double>::infinity();
  for (const std::size_t i : Near(text_by_dec_, s.unit_icrs, radius)) {
    const KStarsTextStar& t = text_[i];
    if (std::fabs(t.v_mag - s.v_mag) > p.max_delta_v) continue;
    double x = 0.0, y = 0.0;
    plane.Offsets(UnitFromRaDecDeg(t.ra_deg, t.dec_deg), &x, &y);
    // stars.dat carried its own (Hipparcos 1997) motion over the 8.75 yr; use Stellarium's.
    x += (s.pm_ra_cosdec_mas_per_yr - t.pm_ra_cosdec_mas_per_yr) * p.years;
    y += (s.pm_dec_mas_per_yr - t.pm_dec_mas_per_yr) * p.years;
    const double fit_j2000 = ReferenceBox(t, p, p.allowance_mas, p.allowance_mas).Fit(-x, -y);
    const double fit_stale =
        ReferenceBox(t, p, p.allowance_mas + spread_x, p.allowance_mas + spread_y)
            .Fit(mx - x, my - y);
    if (std::min(fit_j2000, fit_stale) < best) {
      best = std::min(fit_j2000, fit_stale);
      ref = &t;
      ref_x = x;
      ref_y = y;
      result.fit_j2000 = fit_j2000;
      result.fit_stale = fit_stale;
      result.text_line = t.line;
    }
  }
  if (ref == nullptr) return result;  // kNoReference
  const bool j2000 = result.fit_j2000 <= 1.0;
  const bool stale = result.fit_stale <= 1.0;
  if (j2000 && stale) {
    result.verdict = EpochVerdict::kUndecided;
    return result;
  }
  if (!stale) {
    result.verdict = j2000 ? EpochVerdict::kJ2000 : EpochVerdict::kInconsistent;
    return result;
  }
  result.verdict = EpochVerdict::kStale;

  // The corrected position: a KStars binary position (finer than stars.dat) that agrees with
  // the reference, taken as J2000.0 or carried from J1991.25, whichever lies nearer the
  // Stellarium-based estimate S + m; else Stellarium's own position carried 8.75 yr.
  const double cos_dec = std::cos(ref->dec_deg * kDegToRad);
  const Box agree = ReferenceBox(*ref, p, p.allowance_mas + p.binary_ra_half_mas * cos_dec,
                                 p.allowance_mas + p.binary_dec_half_mas);
  double px = 0.0, py = 0.0;
  double nearest = std::numeric_limits<double>::infinity();
  for (const std::size_t i : Near(binary_by_dec_, s.unit_icrs, radius)) {
    const KStarsBinaryStar& k = binary_[i];
    if (std::fabs(k.v_mag - s.v_mag) > p.max_delta_v) continue;
    const Vec3 at_epoch = UnitFromRaDecDeg(k.ra_deg, k.dec_deg);
    Vec3 carried;
    const bool have_carried = PropagateJ1991ToJ2000(at_epoch, s.pm_ra_cosdec_mas_per_yr,
                                                    s.pm_dec_mas_per_yr, s.parallax_mas, &carried);
    const struct {
      const Vec3* unit;
      CorrectionSource source;
    } options[2] = {{&at_epoch, CorrectionSource::kKStarsJ2000},
                    {have_carried ? &carried : nullptr, CorrectionSource::kKStarsJ1991}};
    for (const auto& option : options) {
      if (option.unit == nullptr) continue;
      double x = 0.0, y = 0.0;
      plane.Offsets(*option.unit, &x, &y);
      if (agree.Fit(x - ref_x, y - ref_y) > 1.0) continue;
      const double distance = std::hypot(x - mx, y - my);
      if (distance < nearest) {
        nearest = distance;
        px = x;
        py = y;
        result.source = option.source;
      }
    }
  }
  if (result.source == CorrectionSource::kNone) {
    Vec3 carried;
    if (PropagateJ1991ToJ2000(s.unit_icrs, s.pm_ra_cosdec_mas_per_yr, s.pm_dec_mas_per_yr,
                              s.parallax_mas, &carried)) {
      plane.Offsets(carried, &px, &py);
    } else {
      px = mx;
      py = my;
    }
    result.source = CorrectionSource::kStellarium;
  }
  // Keep the estimate inside the region the reference allows.
  const Box allowed = ReferenceBox(*ref, p, p.allowance_mas, p.allowance_mas);
  px = ref_x + allowed.x.Clamp(px - ref_x);
  py = ref_y + allowed.y.Clamp(py - ref_y);
  result.corrected_icrs = plane.Point(px, py);
  return result;
}

}  // namespace astrodeck::tools
