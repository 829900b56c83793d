// Lost-in-space identification: pair database with k-vector, Pyramid search, verification
// against the predicted field. See core/identification.hpp.
#include "astrodeck/core/identification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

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
    stars[i].v_dp = v[i];
    stars[i].sigma_rad = 1e-4;
  }
  return SolveWahba(stars, WahbaMethod::kQuest).R_sensor_from_dp;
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

IdentificationResult IdentifyStars(const IdentificationDatabase& db, const PinholeCamera& camera,
                                   const std::vector<DetectedStar>& detections,
                                   const IdentificationConfig& config) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  IdentificationResult result;
  auto finish = [&](IdentificationStatus status) {
    result.status = status;
    result.elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return result;
  };

  const int min_stars = std::max(4, config.min_matched_stars);
  // Brightest first.
  std::vector<Detection> dets;
  dets.reserve(detections.size());
  for (std::size_t i = 0; i < detections.size(); ++i) {
    dets.push_back({i, camera.PixelToSensor(detections[i].centroid), detections[i].flux_adu});
  }
  std::stable_sort(dets.begin(), dets.end(),
                   [](const Detection& x, const Detection& y) { return x.flux > y.flux; });
  if (static_cast<int>(dets.size()) > config.max_verify_detections) {
    dets.resize(static_cast<std::size_t>(config.max_verify_detections));
  }
  if (static_cast<int>(dets.size()) < min_stars || db.empty()) {
    return finish(IdentificationStatus::kTooFewStars);
  }
  const int n = std::min<int>(static_cast<int>(dets.size()), config.max_detections);
  result.detections_used = n;

  const double tol = config.pair_tolerance_rad;
  const double gate = config.verify_gate_rad;
  const double p_chance = -std::expm1(-db.density_per_sr * kPi * gate * gate);
  const double p_chance_pyramid =
      -std::expm1(-db.density_per_sr * kPi * (gate + tol) * (gate + tol));
  const double min_side = 2.0 * tol;
  // Triple products of the smallest useful triangles are ~side^2 * sin(angle); below this the
  // sign is not trusted.
  const double sign_threshold = 4.0 * tol * db.max_separation_rad;

  // Candidate (star, partner) lists for one observed angle, both orientations, sorted.
  struct Half {
    std::uint32_t star;
    std::uint32_t partner;
    bool operator<(const Half& o) const {
      return star < o.star || (star == o.star && partner < o.partner);
    }
  };
  auto candidates = [&](double angle, std::vector<Half>& out) {
    out.clear();
    const auto [first, last] = db.PairsInRange(angle - tol, angle + tol);
    result.candidate_pairs_scanned += static_cast<int>(last - first);
    for (std::size_t p = first; p < last; ++p) {
      out.push_back({db.pairs[p].a, db.pairs[p].b});
      out.push_back({db.pairs[p].b, db.pairs[p].a});
    }
    std::sort(out.begin(), out.end());
  };

  struct Solution {
    std::vector<IdentifiedStar> matches;
    Mat3 R_sensor_from_icrs = Mat3::Identity();
    int in_field = 0;
    double p_false = 1.0;
    double rms_arcsec = 0.0;
  };
  std::vector<Solution> tentative;
  auto accept = [&](const Solution& sol) {
    result.matches = sol.matches;
    result.R_icrs_from_sensor = sol.R_sensor_from_icrs.transpose();
    result.verified_stars = static_cast<int>(sol.matches.size());
    result.predicted_in_field = sol.in_field;
    result.false_match_probability = sol.p_false;
    result.residual_rms_arcsec = sol.rms_arcsec;
    result.tentative_solutions = static_cast<int>(tentative.size());
    return finish(IdentificationStatus::kOk);
  };
  bool saw_ambiguous = false;
  bool limit_hit = false;
  std::vector<Half> c_ij, c_ik;
  struct Passing {
    std::vector<Match> matches;
    Mat3 R_sensor_from_icrs;
    double p_false;
    int in_field;
  };

  for (int dj = 1; dj <= n - 2 && !limit_hit; ++dj) {
    for (int dk = 1; dk <= n - dj - 1 && !limit_hit; ++dk) {
      for (int i = 0; i + dj + dk < n && !limit_hit; ++i) {
        const int j = i + dj;
        const int k = j + dk;
        ++result.triples_tried;
        const Vec3& wi = dets[i].w;
        const Vec3& wj = dets[j].w;
        const Vec3& wk = dets[k].w;
        const double d_ij = AngleBetween(wi, wj);
        const double d_ik = AngleBetween(wi, wk);
        const double d_jk = AngleBetween(wj, wk);
        if (std::min({d_ij, d_ik, d_jk}) < min_side) continue;
        if (std::max({d_ij, d_ik, d_jk}) > db.max_separation_rad + tol) continue;
        const int sign_w = TripleSign(wi, wj, wk, sign_threshold);
        candidates(d_ij, c_ij);
        candidates(d_ik, c_ik);
        std::vector<Passing> passing;
        // Merge on the star assigned to detection i.
        std::size_t x = 0, y = 0;
        while (x < c_ij.size() && y < c_ik.size() && !limit_hit) {
          if (c_ij[x].star < c_ik[y].star) { ++x; continue; }
          if (c_ik[y].star < c_ij[x].star) { ++y; continue; }
          const std::uint32_t a = c_ij[x].star;
          const std::size_t x_end = static_cast<std::size_t>(
              std::find_if(c_ij.begin() + static_cast<long>(x), c_ij.end(),
                           [a](const Half& h) { return h.star != a; }) - c_ij.begin());
          const std::size_t y_end = static_cast<std::size_t>(
              std::find_if(c_ik.begin() + static_cast<long>(y), c_ik.end(),
                           [a](const Half& h) { return h.star != a; }) - c_ik.begin());
          for (std::size_t xb = x; xb < x_end && !limit_hit; ++xb) {
            for (std::size_t yc = y; yc < y_end && !limit_hit; ++yc) {
              const std::uint32_t b = c_ij[xb].partner;
              const std::uint32_t c = c_ik[yc].partner;
              if (b == c) continue;
              const Vec3& va = db.stars[a].u_icrs;
              const Vec3& vb = db.stars[b].u_icrs;
              const Vec3& vc = db.stars[c].u_icrs;
              if (std::abs(AngleBetween(vb, vc) - d_jk) > tol) continue;
              const int sign_v = TripleSign(va, vb, vc, sign_threshold);
              if (sign_w != 0 && sign_v != 0 && sign_w != sign_v) continue;
              // Hypothesis: (i, j, k) -> (a, b, c).
              ++result.hypotheses_tested;
              if (result.hypotheses_tested >= config.max_hypotheses) limit_hit = true;
              if (config.time_limit_ms > 0.0 &&
                  std::chrono::duration<double, std::milli>(Clock::now() - t0).count() >
                      config.time_limit_ms) {
                limit_hit = true;
              }
              Mat3 R = SolveSensorFromIcrs({wi, wj, wk}, {va, vb, vc});
              // Pyramid: a 4th detection whose catalog star (nearest to its rotated
              // direction, among a's neighbours) matches all three angles.
              int fourth = -1;
              std::uint32_t fourth_star = 0;
              for (int r = 0; r < static_cast<int>(dets.size()) && fourth < 0; ++r) {
                if (r == i || r == j || r == k) continue;
                const Vec3 v_pred = R.transpose() * dets[r].w;
                double best = gate + tol;
                std::uint32_t best_s = 0;
                bool found = false;
                for (std::uint32_t q = db.neighbour_offsets[a]; q < db.neighbour_offsets[a + 1]; ++q) {
                  const std::uint32_t s = db.neighbours[q];
                  if (s == b || s == c) continue;
                  const double e = AngleBetween(db.stars[s].u_icrs, v_pred);
                  if (e < best) { best = e; best_s = s; found = true; }
                }
                if (!found) continue;
                const Vec3& vd = db.stars[best_s].u_icrs;
                const Vec3& wr = dets[r].w;
                if (std::abs(AngleBetween(va, vd) - AngleBetween(wi, wr)) <= tol &&
                    std::abs(AngleBetween(vb, vd) - AngleBetween(wj, wr)) <= tol &&
                    std::abs(AngleBetween(vc, vd) - AngleBetween(wk, wr)) <= tol) {
                  fourth = r;
                  fourth_star = best_s;
                }
              }
              if (fourth < 0) continue;
              R = SolveSensorFromIcrs({wi, wj, wk, dets[fourth].w},
                                      {va, vb, vc, db.stars[fourth_star].u_icrs});
              // Verification: two passes, re-solving on all matched stars.
              std::vector<Match> matches;
              int in_field = 0;
              for (int pass = 0; pass < 2; ++pass) {
                matches = MatchField(db, camera, dets, a, R, gate, &in_field);
                if (static_cast<int>(matches.size()) < min_stars) break;
                std::vector<Vec3> w, v;
                for (const Match& mt : matches) {
                  w.push_back(dets[mt.det].w);
                  v.push_back(db.stars[mt.nav].u_icrs);
                }
                R = SolveSensorFromIcrs(w, v);
              }
              // Leave-one-out: each matched star must be predicted within the gate by the
              // attitude from all the others. Catches a far false match that twists a tight
              // cluster (e.g. the Pleiades) about its own axis; the worst is dropped and the
              // check repeated.
              while (static_cast<int>(matches.size()) >= std::max(min_stars, 5)) {
                double worst = 0.0;
                std::size_t worst_q = 0;
                for (std::size_t q = 0; q < matches.size(); ++q) {
                  std::vector<Vec3> w, v;
                  for (std::size_t o = 0; o < matches.size(); ++o) {
                    if (o == q) continue;
                    w.push_back(dets[matches[o].det].w);
                    v.push_back(db.stars[matches[o].nav].u_icrs);
                  }
                  const Mat3 R_loo = SolveSensorFromIcrs(w, v);
                  const double e =
                      AngleBetween(dets[matches[q].det].w, R_loo * db.stars[matches[q].nav].u_icrs);
                  if (e > worst) { worst = e; worst_q = q; }
                }
                if (worst <= gate) break;
                matches.erase(matches.begin() + static_cast<long>(worst_q));
                std::vector<Vec3> w, v;
                for (const Match& mt : matches) {
                  w.push_back(dets[mt.det].w);
                  v.push_back(db.stars[mt.nav].u_icrs);
                }
                R = SolveSensorFromIcrs(w, v);
              }
              if (static_cast<int>(matches.size()) < min_stars) continue;
              // The triangle's own three stars must be among the matches.
              int triangle_in = 0;
              for (const Match& mt : matches) {
                if ((mt.det == static_cast<std::size_t>(i) && mt.nav == a) ||
                    (mt.det == static_cast<std::size_t>(j) && mt.nav == b) ||
                    (mt.det == static_cast<std::size_t>(k) && mt.nav == c)) {
                  ++triangle_in;
                }
              }
              if (triangle_in < 3) continue;
              // The pyramid star was searched for among all m other detections with a
              // cone of gate + tol: chance min(1, m p4). The rest are chance matches
              // within the gate: binomial tail over the remaining m - 1.
              const int others = static_cast<int>(matches.size()) - 3;
              const int m_trials = static_cast<int>(dets.size()) - 3;
              const double p_pyramid = std::min(1.0, m_trials * p_chance_pyramid);
              const double p_false = std::min(
                  1.0, static_cast<double>(result.hypotheses_tested) * p_pyramid *
                           BinomialTail(others - 1, m_trials - 1, p_chance));
              if (p_false > config.max_false_match_probability) continue;
              passing.push_back({matches, R, p_false, in_field});
            }
          }
          x = x_end;
          y = y_end;
        }
        if (passing.empty()) continue;
        // Distinct attitudes among the passing hypotheses of this triple?
        bool distinct = false;
        for (std::size_t h = 1; h < passing.size(); ++h) {
          if (RotationAngleBetween(passing[0].R_sensor_from_icrs, passing[h].R_sensor_from_icrs) > gate) {
            distinct = true;
          }
        }
        if (distinct) {
          saw_ambiguous = true;
          continue;
        }
        // Best of the (equivalent) passing hypotheses: most matches.
        const Passing* best = &passing[0];
        for (const Passing& p : passing) {
          if (p.matches.size() > best->matches.size()) best = &p;
        }
        // Final attitude and residuals with QUEST (EstimateAttitude, outlier rejection on).
        AttitudeInput input;
        for (const Match& mt : best->matches) {
          AttitudeStar s;
          s.id = static_cast<std::uint32_t>(mt.det);
          s.w_sensor = dets[mt.det].w;
          s.v_dp = db.stars[mt.nav].u_icrs;
          s.sigma_rad = gate / 3.0;
          input.stars.push_back(s);
        }
        const AttitudeResult att = EstimateAttitude(input);
        if (!att.ok() || !att.estimate) continue;
        Solution sol;
        sol.R_sensor_from_icrs = att.estimate->R_sensor_from_dp;
        for (std::size_t q = 0; q < best->matches.size(); ++q) {
          const Match& mt = best->matches[q];
          if (att.diagnostics.residuals[q].rejected) continue;
          IdentifiedStar is;
          is.detection_index = dets[mt.det].index;
          is.nav_index = mt.nav;
          is.hip = db.stars[mt.nav].hip;
          is.residual_arcsec =
              AngleBetween(dets[mt.det].w, sol.R_sensor_from_icrs * db.stars[mt.nav].u_icrs) *
              kRadToArcsec;
          sol.matches.push_back(is);
        }
        std::sort(sol.matches.begin(), sol.matches.end(),
                  [](const IdentifiedStar& u, const IdentifiedStar& v) {
                    return u.detection_index < v.detection_index;
                  });
        sol.in_field = best->in_field;
        sol.p_false = best->p_false;
        sol.rms_arcsec = att.diagnostics.residual_rms_arcsec;
        if (sol.p_false <= config.immediate_false_match_probability) {
          return accept(sol);
        }
        // Tentative: keep searching for a stronger solution; merge with an equivalent one.
        bool merged = false;
        for (Solution& t : tentative) {
          if (RotationAngleBetween(t.R_sensor_from_icrs, sol.R_sensor_from_icrs) <= gate) {
            if (sol.matches.size() > t.matches.size()) t = sol;
            merged = true;
            break;
          }
        }
        if (!merged) tentative.push_back(sol);
      }
    }
  }
  if (!tentative.empty()) {
    // The tentative solution with the most matches wins if it is the only one with that many.
    std::size_t best = 0;
    for (std::size_t t = 1; t < tentative.size(); ++t) {
      if (tentative[t].matches.size() > tentative[best].matches.size()) best = t;
    }
    int ties = 0;
    for (const Solution& t : tentative) {
      if (t.matches.size() == tentative[best].matches.size()) ++ties;
    }
    if (ties == 1) return accept(tentative[best]);
    saw_ambiguous = true;
  }
  return finish(saw_ambiguous ? IdentificationStatus::kAmbiguous : IdentificationStatus::kNoMatch);
}

}  // namespace astrodeck
