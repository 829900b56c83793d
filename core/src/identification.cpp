// Lost-in-space identification: pair database with k-vector, Pyramid search, verification
// against the predicted field. See core/identification.hpp.
#include "astrodeck/core/identification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdint>
#include <numeric>
#include <optional>

#include "astrodeck/core/attitude.hpp"

namespace astrodeck {
namespace {


// log C(n, k) via lgamma.
double LogChoose(int n, int k) {
  return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0);
}

// P(X >= k) for X ~ Binomial(m, p), summed in log space (m is small).
double BinomialTail(int k, int m, double p) {
  if (k <= 0) return 1.0;
  if (k > m) return 0.0;
  if (p <= 0.0) return 0.0;
  if (p >= 1.0) return 1.0;
  double sum = 0.0;
  for (int x = k; x <= m; ++x) {
    sum += std::exp(LogChoose(m, x) + x * std::log(p) + (m - x) * std::log1p(-p));
  }
  return std::min(1.0, sum);
}

struct Detection {
  std::size_t index = 0;  // into the caller's list
  Vec3 w = Vec3::UnitX();
  double flux = 0.0;
};

// Sign of the triple product, 0 when too small to trust.
int TripleSign(const Vec3& a, const Vec3& b, const Vec3& c, double threshold) {
  const double t = a.dot(b.cross(c));
  if (std::abs(t) < threshold) return 0;
  return t > 0.0 ? 1 : -1;
}

Mat3 SolveSensorFromIcrs(const std::vector<Vec3>& w, const std::vector<Vec3>& v) {
  std::vector<AttitudeStar> stars(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    stars[i].w_sensor = w[i];
    stars[i].v_ref = v[i];
    stars[i].sigma_rad = 1e-4;
  }
  return SolveWahba(stars, WahbaMethod::kQuest).R_sensor_from_ref;
}

struct Match {
  std::size_t det = 0;  // into the local detection list
  std::uint32_t nav = 0;
  double residual_rad = 0.0;
};

// Every navigation star within the field of view of an attitude, around anchor star `a`:
// projected into the image, matched to the nearest unused detection within `gate`.
// Greedy by residual: each detection and star used at most once.
std::vector<Match> MatchField(const IdentificationDatabase& db, const PinholeCamera& camera,
                              const std::vector<Detection>& dets, std::uint32_t anchor,
                              const Mat3& R_sensor_from_icrs, double gate, int* in_field) {
  std::vector<Match> candidates;
  int predicted = 0;
  const double cos_gate = std::cos(gate);
  auto consider = [&](std::uint32_t s) {
    const Vec3 w = R_sensor_from_icrs * db.stars[s].u_icrs;
    if (w.x() <= 0.0) return;
    const Projection p = camera.SensorToPixel(w);
    if (p.status != ProjectionStatus::kOk) return;
    ++predicted;
    for (std::size_t d = 0; d < dets.size(); ++d) {
      const double c = dets[d].w.dot(w);
      if (c >= cos_gate) candidates.push_back({d, s, AngleBetween(dets[d].w, w)});
    }
  };
  consider(anchor);
  for (std::uint32_t n = db.neighbour_offsets[anchor]; n < db.neighbour_offsets[anchor + 1]; ++n) {
    consider(db.neighbours[n]);
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Match& x, const Match& y) { return x.residual_rad < y.residual_rad; });
  std::vector<char> det_used(dets.size(), 0);
  std::vector<std::uint32_t> nav_used;
  std::vector<Match> out;
  for (const Match& m : candidates) {
    if (det_used[m.det]) continue;
    if (std::find(nav_used.begin(), nav_used.end(), m.nav) != nav_used.end()) continue;
    det_used[m.det] = 1;
    nav_used.push_back(m.nav);
    out.push_back(m);
  }
  if (in_field != nullptr) *in_field = predicted;
  return out;
}

}  // namespace

const char* IdentificationStatusName(IdentificationStatus status) {
  switch (status) {
    case IdentificationStatus::kOk: return "ok";
    case IdentificationStatus::kTooFewStars: return "too_few_stars";
    case IdentificationStatus::kNoMatch: return "no_match";
    case IdentificationStatus::kAmbiguous: return "ambiguous";
  }
  return "unknown";
}

std::pair<std::size_t, std::size_t> IdentificationDatabase::PairsInRange(double lo_rad,
                                                                         double hi_rad) const {
  if (pairs.empty() || hi_rad < lo_rad) return {0, 0};
  const long bins = static_cast<long>(k_vector.size()) - 1;
  auto clamp_bin = [bins](double x) {
    if (!(x > 0.0)) return 0L;
    if (x >= static_cast<double>(bins)) return bins;
    return static_cast<long>(x);
  };
  const long b_lo = clamp_bin(std::floor((lo_rad - k_start_rad) / k_step_rad));
  const long b_hi = clamp_bin(std::ceil((hi_rad - k_start_rad) / k_step_rad));
  std::size_t first = k_vector[static_cast<std::size_t>(b_lo)];
  std::size_t last = k_vector[static_cast<std::size_t>(b_hi)];
  if (b_hi == bins) last = pairs.size();
  // The bins overlap the range by at most one bin at each end: trim.
  while (first < last && pairs[first].angle_rad < lo_rad) ++first;
  while (last > first && pairs[last - 1].angle_rad > hi_rad) --last;
  return {first, last};
}

IdentificationDatabase BuildIdentificationDatabase(const StarCatalog& catalog,
                                                   const NavigationStarParams& params,
                                                   double max_separation_rad) {
  IdentificationDatabase db;
  db.max_separation_rad = max_separation_rad;
  const NavigationStarSelection selection = SelectNavigationStars(catalog, params);
  db.stars.reserve(selection.indices.size());
  for (std::size_t idx : selection.indices) {
    const CatalogStar& s = catalog[idx];
    db.stars.push_back({s.hip, idx, s.UnitVectorIcrs(), s.v_mag});
  }
  const std::size_t n = db.stars.size();
  db.density_per_sr = static_cast<double>(n) / (4.0 * kPi);

  // Pairs: sweep in declination order (z component) so only a band is compared.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    return db.stars[x].u_icrs.z() < db.stars[y].u_icrs.z();
  });
  std::vector<double> dec(n);
  for (std::size_t i = 0; i < n; ++i) dec[i] = std::asin(std::clamp(db.stars[order[i]].u_icrs.z(), -1.0, 1.0));
  const double cos_max = std::cos(max_separation_rad);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& ui = db.stars[order[i]].u_icrs;
    for (std::size_t j = i + 1; j < n && dec[j] - dec[i] <= max_separation_rad; ++j) {
      const Vec3& uj = db.stars[order[j]].u_icrs;
      if (ui.dot(uj) < cos_max) continue;
      const double angle = AngleBetween(ui, uj);
      if (angle >= max_separation_rad) continue;
      const std::uint32_t a = std::min(order[i], order[j]);
      const std::uint32_t b = std::max(order[i], order[j]);
      db.pairs.push_back({angle, a, b});
    }
  }
  std::sort(db.pairs.begin(), db.pairs.end(), [](const StarPairEntry& x, const StarPairEntry& y) {
    return x.angle_rad < y.angle_rad;
  });

  // k-vector: one bin per pair over [first angle, last angle].
  const std::size_t m = db.pairs.size();
  if (m > 0) {
    db.k_start_rad = db.pairs.front().angle_rad;
    const double span = db.pairs.back().angle_rad - db.k_start_rad;
    db.k_step_rad = span > 0.0 ? span / static_cast<double>(m) : 1.0;
    db.k_vector.assign(m + 1, 0);
    std::size_t p = 0;
    for (std::size_t b = 0; b <= m; ++b) {
      const double z = db.k_start_rad + static_cast<double>(b) * db.k_step_rad;
      while (p < m && db.pairs[p].angle_rad < z) ++p;
      db.k_vector[b] = static_cast<std::uint32_t>(p);
    }
  } else {
    db.k_vector.assign(1, 0);
  }

  // Neighbour lists (CSR).
  std::vector<std::uint32_t> count(n + 1, 0);
  for (const StarPairEntry& p : db.pairs) {
    ++count[p.a];
    ++count[p.b];
  }
  db.neighbour_offsets.assign(n + 1, 0);
  for (std::size_t s = 0; s < n; ++s) db.neighbour_offsets[s + 1] = db.neighbour_offsets[s] + count[s];
  db.neighbours.assign(db.neighbour_offsets[n], 0);
  std::vector<std::uint32_t> fill(db.neighbour_offsets.begin(), db.neighbour_offsets.end() - 1);
  for (const StarPairEntry& p : db.pairs) {
    db.neighbours[fill[p.a]++] = p.b;
    db.neighbours[fill[p.b]++] = p.a;
  }
  return db;
}

namespace {

// One lost-in-space search: the steps of IdentifyStars (see identification.hpp) as methods
// over shared state. The search visits detection triples (i, j, k) brightest first with
// growing index gaps; each triple is tried against every catalog triangle whose sides match
// (TryTriple); a hypothesis needs a 4th (pyramid) star, then must pass verification against
// the predicted field (Verify). A triple whose passing hypotheses agree gives a solution,
// accepted at once when its false-match probability is tiny, else kept as tentative.
class LostInSpaceSearch {
 public:
  using Clock = std::chrono::steady_clock;

  LostInSpaceSearch(const IdentificationDatabase& db, const PinholeCamera& camera, const IdentificationConfig& config)
      : db_(db), camera_(camera), config_(config), t0_(Clock::now()) {}

  IdentificationResult Run(const std::vector<DetectedStar>& detections) {
    PrepareDetections(detections);
    if (static_cast<int>(dets_.size()) < min_stars_ || db_.empty()) return Finish(IdentificationStatus::kTooFewStars);
    const int n = std::min<int>(static_cast<int>(dets_.size()), config_.max_detections);
    result_.detections_used = n;
    PrepareThresholds();
    for (int dj = 1; dj <= n - 2 && !limit_hit_; ++dj) {
      for (int dk = 1; dk <= n - dj - 1 && !limit_hit_; ++dk) {
        for (int i = 0; i + dj + dk < n && !limit_hit_; ++i) {
          std::optional<Solution> solution = SolveTriple(i, i + dj, i + dj + dk);
          if (!solution) continue;
          if (solution->p_false <= config_.immediate_false_match_probability) return Accept(*solution);
          KeepTentative(*solution);
        }
      }
    }
    return FinishWithTentative();
  }

 private:
  // A catalog pair oriented (star, partner), for one observed angle.
  struct Half {
    std::uint32_t star;
    std::uint32_t partner;
    bool operator<(const Half& o) const { return star < o.star || (star == o.star && partner < o.partner); }
  };
  // A hypothesis that passed verification.
  struct Passing {
    std::vector<Match> matches;
    Mat3 R_sensor_from_icrs;
    double p_false;
    int in_field;
  };
  struct Solution {
    std::vector<IdentifiedStar> matches;
    Mat3 R_sensor_from_icrs = Mat3::Identity();
    int in_field = 0;
    double p_false = 1.0;
    double rms_arcsec = 0.0;
  };

  // 1. Detections as sensor vectors, brightest first, at most max_verify_detections.
  void PrepareDetections(const std::vector<DetectedStar>& detections) {
    min_stars_ = std::max(4, config_.min_matched_stars);
    dets_.reserve(detections.size());
    for (std::size_t i = 0; i < detections.size(); ++i) {
      dets_.push_back({i, camera_.PixelToSensor(detections[i].centroid), detections[i].flux_adu});
    }
    std::stable_sort(dets_.begin(), dets_.end(), [](const Detection& x, const Detection& y) { return x.flux > y.flux; });
    if (static_cast<int>(dets_.size()) > config_.max_verify_detections) {
      dets_.resize(static_cast<std::size_t>(config_.max_verify_detections));
    }
  }

  // 2. Tolerances and chance-match probabilities for the field's star density.
  void PrepareThresholds() {
    tol_ = config_.pair_tolerance_rad;
    gate_ = config_.verify_gate_rad;
    p_chance_ = -std::expm1(-db_.density_per_sr * kPi * gate_ * gate_);
    p_chance_pyramid_ = -std::expm1(-db_.density_per_sr * kPi * (gate_ + tol_) * (gate_ + tol_));
    min_side_ = 2.0 * tol_;
    // Triple products of the smallest useful triangles are ~side^2 * sin(angle); below this
    // the sign is not trusted.
    sign_threshold_ = 4.0 * tol_ * db_.max_separation_rad;
  }

  // Candidate (star, partner) lists for one observed angle, both orientations, sorted.
  void CandidatePairs(double angle, std::vector<Half>& out) {
    out.clear();
    const auto [first, last] = db_.PairsInRange(angle - tol_, angle + tol_);
    result_.candidate_pairs_scanned += static_cast<int>(last - first);
    for (std::size_t p = first; p < last; ++p) {
      out.push_back({db_.pairs[p].a, db_.pairs[p].b});
      out.push_back({db_.pairs[p].b, db_.pairs[p].a});
    }
    SortByStarThenPartner(out);
  }

  // The order of std::sort on (star, partner), by two stable counting passes over the star
  // indices (partner, then star): linear where the comparison sort was most of a lost-in-space
  // search at sea. Short lists, against the catalog's size, go to std::sort.
  void SortByStarThenPartner(std::vector<Half>& halves) {
    const std::size_t stars = db_.stars.size();
    if (halves.size() * 8 < stars) {
      std::sort(halves.begin(), halves.end());
      return;
    }
    sort_scratch_.resize(halves.size());
    CountingPass(halves, sort_scratch_, stars, [](const Half& h) { return h.partner; });
    CountingPass(sort_scratch_, halves, stars, [](const Half& h) { return h.star; });
  }
  template <typename Key>
  void CountingPass(const std::vector<Half>& in, std::vector<Half>& out, std::size_t stars, Key key) {
    sort_counts_.assign(stars + 1, 0);
    for (const Half& h : in) ++sort_counts_[key(h) + 1];
    for (std::size_t v = 1; v <= stars; ++v) sort_counts_[v] += sort_counts_[v - 1];
    for (const Half& h : in) out[sort_counts_[key(h)]++] = h;
  }

  // Counts a hypothesis; the search stops after this one once a limit is reached.
  void CountHypothesis() {
    ++result_.hypotheses_tested;
    if (result_.hypotheses_tested >= config_.max_hypotheses) limit_hit_ = true;
    if (config_.time_limit_ms > 0.0 &&
        std::chrono::duration<double, std::milli>(Clock::now() - t0_).count() > config_.time_limit_ms) {
      limit_hit_ = true;
    }
  }

  // 3. One detection triple: every catalog triangle (a, b, c) with matching sides and
  // handedness, each verified. Returns the solution when the passing hypotheses agree.
  std::optional<Solution> SolveTriple(int i, int j, int k) {
    ++result_.triples_tried;
    const Vec3& wi = dets_[i].w;
    const Vec3& wj = dets_[j].w;
    const Vec3& wk = dets_[k].w;
    const double d_ij = AngleBetween(wi, wj);
    const double d_ik = AngleBetween(wi, wk);
    const double d_jk = AngleBetween(wj, wk);
    if (std::min({d_ij, d_ik, d_jk}) < min_side_) return std::nullopt;
    if (std::max({d_ij, d_ik, d_jk}) > db_.max_separation_rad + tol_) return std::nullopt;
    const int sign_w = TripleSign(wi, wj, wk, sign_threshold_);
    CandidatePairs(d_ij, c_ij_);
    CandidatePairs(d_ik, c_ik_);
    std::vector<Passing> passing;
    // Merge on the star assigned to detection i.
    std::size_t x = 0, y = 0;
    while (x < c_ij_.size() && y < c_ik_.size() && !limit_hit_) {
      if (c_ij_[x].star < c_ik_[y].star) { ++x; continue; }
      if (c_ik_[y].star < c_ij_[x].star) { ++y; continue; }
      const std::uint32_t a = c_ij_[x].star;
      const std::size_t x_end = EndOfStar(c_ij_, x, a);
      const std::size_t y_end = EndOfStar(c_ik_, y, a);
      for (std::size_t xb = x; xb < x_end && !limit_hit_; ++xb) {
        for (std::size_t yc = y; yc < y_end && !limit_hit_; ++yc) {
          const std::uint32_t b = c_ij_[xb].partner;
          const std::uint32_t c = c_ik_[yc].partner;
          if (b == c) continue;
          const Vec3& va = db_.stars[a].u_icrs;
          const Vec3& vb = db_.stars[b].u_icrs;
          const Vec3& vc = db_.stars[c].u_icrs;
          if (std::abs(AngleBetween(vb, vc) - d_jk) > tol_) continue;
          const int sign_v = TripleSign(va, vb, vc, sign_threshold_);
          if (sign_w != 0 && sign_v != 0 && sign_w != sign_v) continue;
          // Hypothesis: (i, j, k) -> (a, b, c).
          CountHypothesis();
          if (std::optional<Passing> verified = TestHypothesis(i, j, k, a, b, c)) passing.push_back(std::move(*verified));
        }
      }
      x = x_end;
      y = y_end;
    }
    if (passing.empty()) return std::nullopt;
    // Distinct attitudes among the passing hypotheses of this triple: ambiguous.
    for (std::size_t h = 1; h < passing.size(); ++h) {
      if (RotationAngleBetween(passing[0].R_sensor_from_icrs, passing[h].R_sensor_from_icrs) > gate_) {
        saw_ambiguous_ = true;
        return std::nullopt;
      }
    }
    // Best of the (equivalent) passing hypotheses: most matches.
    const Passing* best = &passing[0];
    for (const Passing& p : passing) {
      if (p.matches.size() > best->matches.size()) best = &p;
    }
    return Refine(*best);
  }

  static std::size_t EndOfStar(const std::vector<Half>& halves, std::size_t from, std::uint32_t star) {
    return static_cast<std::size_t>(std::find_if(halves.begin() + static_cast<long>(from), halves.end(),
                                                 [star](const Half& h) { return h.star != star; }) -
                                    halves.begin());
  }

  // 4. A hypothesis: the pyramid star, then verification against the field.
  std::optional<Passing> TestHypothesis(int i, int j, int k, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const Vec3& va = db_.stars[a].u_icrs;
    const Vec3& vb = db_.stars[b].u_icrs;
    const Vec3& vc = db_.stars[c].u_icrs;
    Mat3 R = SolveSensorFromIcrs({dets_[i].w, dets_[j].w, dets_[k].w}, {va, vb, vc});
    const std::optional<Match> fourth = PyramidStar(R, i, j, k, a, b, c);
    if (!fourth) return std::nullopt;
    R = SolveSensorFromIcrs({dets_[i].w, dets_[j].w, dets_[k].w, dets_[fourth->det].w},
                            {va, vb, vc, db_.stars[fourth->nav].u_icrs});
    return Verify(R, i, j, k, a, b, c);
  }

  // A 4th detection whose catalog star (nearest to its rotated direction, among a's
  // neighbours) matches all three angles of the triangle.
  std::optional<Match> PyramidStar(const Mat3& R_sensor_from_icrs, int i, int j, int k, std::uint32_t a,
                                   std::uint32_t b, std::uint32_t c) const {
    const Vec3& va = db_.stars[a].u_icrs;
    const Vec3& vb = db_.stars[b].u_icrs;
    const Vec3& vc = db_.stars[c].u_icrs;
    for (int r = 0; r < static_cast<int>(dets_.size()); ++r) {
      if (r == i || r == j || r == k) continue;
      const Vec3 v_pred = R_sensor_from_icrs.transpose() * dets_[r].w;
      double best = gate_ + tol_;
      std::uint32_t best_s = 0;
      bool found = false;
      for (std::uint32_t q = db_.neighbour_offsets[a]; q < db_.neighbour_offsets[a + 1]; ++q) {
        const std::uint32_t s = db_.neighbours[q];
        if (s == b || s == c) continue;
        const double e = AngleBetween(db_.stars[s].u_icrs, v_pred);
        if (e < best) { best = e; best_s = s; found = true; }
      }
      if (!found) continue;
      const Vec3& vd = db_.stars[best_s].u_icrs;
      const Vec3& wr = dets_[r].w;
      if (std::abs(AngleBetween(va, vd) - AngleBetween(dets_[i].w, wr)) <= tol_ &&
          std::abs(AngleBetween(vb, vd) - AngleBetween(dets_[j].w, wr)) <= tol_ &&
          std::abs(AngleBetween(vc, vd) - AngleBetween(dets_[k].w, wr)) <= tol_) {
        return Match{static_cast<std::size_t>(r), best_s, 0.0};
      }
    }
    return std::nullopt;
  }

  Mat3 SolveOnMatches(const std::vector<Match>& matches, std::size_t skip = SIZE_MAX) const {
    std::vector<Vec3> w, v;
    for (std::size_t q = 0; q < matches.size(); ++q) {
      if (q == skip) continue;
      w.push_back(dets_[matches[q].det].w);
      v.push_back(db_.stars[matches[q].nav].u_icrs);
    }
    return SolveSensorFromIcrs(w, v);
  }

  // 5. Verification: the field predicted by the attitude (two passes, re-solving on all
  // matched stars), leave-one-out, the triangle among the matches, and the false-match
  // probability.
  std::optional<Passing> Verify(Mat3 R, int i, int j, int k, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    std::vector<Match> matches;
    int in_field = 0;
    for (int pass = 0; pass < 2; ++pass) {
      matches = MatchField(db_, camera_, dets_, a, R, gate_, &in_field);
      if (static_cast<int>(matches.size()) < min_stars_) break;
      R = SolveOnMatches(matches);
    }
    DropLeaveOneOutOutliers(&matches, &R);
    if (static_cast<int>(matches.size()) < min_stars_) return std::nullopt;
    int triangle_in = 0;
    for (const Match& mt : matches) {
      if ((mt.det == static_cast<std::size_t>(i) && mt.nav == a) || (mt.det == static_cast<std::size_t>(j) && mt.nav == b) ||
          (mt.det == static_cast<std::size_t>(k) && mt.nav == c)) {
        ++triangle_in;
      }
    }
    if (triangle_in < 3) return std::nullopt;
    const double p_false = FalseMatchProbability(static_cast<int>(matches.size()));
    if (p_false > config_.max_false_match_probability) return std::nullopt;
    return Passing{std::move(matches), R, p_false, in_field};
  }

  // Each matched star must be predicted within the gate by the attitude from all the others.
  // Catches a far false match that twists a tight cluster (e.g. the Pleiades) about its own
  // axis; the worst is dropped and the check repeated.
  void DropLeaveOneOutOutliers(std::vector<Match>* matches, Mat3* R) const {
    while (static_cast<int>(matches->size()) >= std::max(min_stars_, 5)) {
      double worst = 0.0;
      std::size_t worst_q = 0;
      for (std::size_t q = 0; q < matches->size(); ++q) {
        const Mat3 R_loo = SolveOnMatches(*matches, q);
        const Match& mt = (*matches)[q];
        const double e = AngleBetween(dets_[mt.det].w, R_loo * db_.stars[mt.nav].u_icrs);
        if (e > worst) { worst = e; worst_q = q; }
      }
      if (worst <= gate_) return;
      matches->erase(matches->begin() + static_cast<long>(worst_q));
      *R = SolveOnMatches(*matches);
    }
  }

  // The pyramid star was searched for among all m other detections with a cone of
  // gate + tol: chance min(1, m p4). The rest are chance matches within the gate: binomial
  // tail over the remaining m - 1. Times the hypotheses tested so far (look-elsewhere).
  double FalseMatchProbability(int matched) const {
    const int others = matched - 3;
    const int m_trials = static_cast<int>(dets_.size()) - 3;
    const double p_pyramid = std::min(1.0, m_trials * p_chance_pyramid_);
    return std::min(1.0, static_cast<double>(result_.hypotheses_tested) * p_pyramid *
                             BinomialTail(others - 1, m_trials - 1, p_chance_));
  }

  // 6. The final attitude and residuals with QUEST (EstimateAttitude, outlier rejection on).
  std::optional<Solution> Refine(const Passing& best) const {
    AttitudeInput input;
    for (const Match& mt : best.matches) {
      AttitudeStar s;
      s.id = static_cast<std::uint32_t>(mt.det);
      s.w_sensor = dets_[mt.det].w;
      s.v_ref = db_.stars[mt.nav].u_icrs;
      s.sigma_rad = gate_ / 3.0;
      input.stars.push_back(s);
    }
    const AttitudeResult att = EstimateAttitude(input);
    if (!att.ok() || !att.estimate) return std::nullopt;
    Solution sol;
    sol.R_sensor_from_icrs = att.estimate->R_sensor_from_ref;
    for (std::size_t q = 0; q < best.matches.size(); ++q) {
      const Match& mt = best.matches[q];
      if (att.diagnostics.residuals[q].rejected) continue;
      IdentifiedStar is;
      is.detection_index = dets_[mt.det].index;
      is.nav_index = mt.nav;
      is.hip = db_.stars[mt.nav].hip;
      is.residual_arcsec = AngleBetween(dets_[mt.det].w, sol.R_sensor_from_icrs * db_.stars[mt.nav].u_icrs) * kRadToArcsec;
      sol.matches.push_back(is);
    }
    std::sort(sol.matches.begin(), sol.matches.end(),
              [](const IdentifiedStar& u, const IdentifiedStar& v) { return u.detection_index < v.detection_index; });
    sol.in_field = best.in_field;
    sol.p_false = best.p_false;
    sol.rms_arcsec = att.diagnostics.residual_rms_arcsec;
    return sol;
  }

  // 7. Tentative solutions: keep searching for a stronger one; merge equivalent ones.
  void KeepTentative(const Solution& sol) {
    for (Solution& t : tentative_) {
      if (RotationAngleBetween(t.R_sensor_from_icrs, sol.R_sensor_from_icrs) <= gate_) {
        if (sol.matches.size() > t.matches.size()) t = sol;
        return;
      }
    }
    tentative_.push_back(sol);
  }

  // The tentative solution with the most matches wins if it is the only one with that many.
  IdentificationResult FinishWithTentative() {
    if (!tentative_.empty()) {
      std::size_t best = 0;
      for (std::size_t t = 1; t < tentative_.size(); ++t) {
        if (tentative_[t].matches.size() > tentative_[best].matches.size()) best = t;
      }
      int ties = 0;
      for (const Solution& t : tentative_) {
        if (t.matches.size() == tentative_[best].matches.size()) ++ties;
      }
      if (ties == 1) return Accept(tentative_[best]);
      saw_ambiguous_ = true;
    }
    return Finish(saw_ambiguous_ ? IdentificationStatus::kAmbiguous : IdentificationStatus::kNoMatch);
  }

  IdentificationResult Accept(const Solution& sol) {
    result_.matches = sol.matches;
    result_.R_icrs_from_sensor = sol.R_sensor_from_icrs.transpose();
    result_.verified_stars = static_cast<int>(sol.matches.size());
    result_.predicted_in_field = sol.in_field;
    result_.false_match_probability = sol.p_false;
    result_.residual_rms_arcsec = sol.rms_arcsec;
    result_.tentative_solutions = static_cast<int>(tentative_.size());
    return Finish(IdentificationStatus::kOk);
  }

  IdentificationResult Finish(IdentificationStatus status) {
    result_.status = status;
    result_.elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0_).count();
    return result_;
  }

  const IdentificationDatabase& db_;
  const PinholeCamera& camera_;
  const IdentificationConfig& config_;
  const Clock::time_point t0_;
  IdentificationResult result_;
  std::vector<Detection> dets_;
  int min_stars_ = 4;
  double tol_ = 0.0;
  double gate_ = 0.0;
  double p_chance_ = 0.0;
  double p_chance_pyramid_ = 0.0;
  double min_side_ = 0.0;
  double sign_threshold_ = 0.0;
  bool saw_ambiguous_ = false;
  bool limit_hit_ = false;
  std::vector<Half> c_ij_, c_ik_;
  std::vector<Half> sort_scratch_;         // SortByStarThenPartner
  std::vector<std::uint32_t> sort_counts_;
  std::vector<Solution> tentative_;
};

}  // namespace

IdentificationResult IdentifyStars(const IdentificationDatabase& db, const PinholeCamera& camera,
                                   const std::vector<DetectedStar>& detections, const IdentificationConfig& config) {
  return LostInSpaceSearch(db, camera, config).Run(detections);
}

}  // namespace astrodeck
