#include "astrodeck/core/pipeline.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>

#include "validation.hpp"

namespace astrodeck {
namespace {

using detail::CheckClosed;
using detail::CheckPositive;

void CheckInt(ConfigIssues& issues, const std::string& key, int value, int lo, int hi) {
  if (value < lo || value > hi) {
    issues.push_back({key, std::to_string(value), "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]"});
  }
}

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Refraction RefractionFor(const SensorConfig& sensor, const WeatherConfig& weather) {
  RefractionParams params;
  params.model = sensor.refraction_model;
  params.pressure_hpa = weather.pressure_hpa;
  params.temperature_c = weather.temperature_c;
  params.relative_humidity = weather.relative_humidity;
  params.wavelength_um = sensor.effective_wavelength_um;
  return Refraction(params);
}

}  // namespace

// --- configuration -------------------------------------------------------------------------

ConfigIssues TrackingConfig::Validate() const {
  ConfigIssues issues;
  CheckPositive(issues, "coarse_gate_px", coarse_gate_px, 500.0, " px");
  CheckPositive(issues, "fine_gate_arcsec", fine_gate_arcsec, 3600.0, " arcsec");
  CheckInt(issues, "min_tracked_stars", min_tracked_stars, 3, 1000);
  CheckClosed(issues, "extra_magnitudes", extra_magnitudes, 0.0, 5.0, " mag");
  CheckPositive(issues, "max_prior_age_s", max_prior_age_s, 86400.0, " s");
  CheckPositive(issues, "max_rate_baseline_s", max_rate_baseline_s, 60.0, " s");
  CheckPositive(issues, "window_margin_px", window_margin_px, 200.0, " px");
  CheckInt(issues, "full_frame_every", full_frame_every, 1, 10000);
  CheckPositive(issues, "exposure_correction_window_s", exposure_correction_window_s, 60.0, " s");
  return issues;
}

ConfigIssues StarNoiseModel::Validate() const {
  ConfigIssues issues;
  CheckPositive(issues, "centroid_scale", centroid_scale, 100.0, "");
  CheckPositive(issues, "streak_fit_scale", streak_fit_scale, 100.0, "");
  CheckClosed(issues, "centroid_floor_px", centroid_floor_px, 0.0, 10.0, " px");
  CheckClosed(issues, "systematic_arcsec", systematic_arcsec, 0.0, 3600.0, " arcsec");
  CheckClosed(issues, "residual_prior_dof", residual_prior_dof, 0.0, 1e6, "");
  if (centroid_floor_px == 0.0 && systematic_arcsec == 0.0) {
    issues.push_back({"systematic_arcsec", "0", "> 0 when centroid_floor_px is 0 (a star of huge SNR would get infinite weight)"});
  }
  return issues;
}

ConfigIssues StreakCheckConfig::Validate() const {
  ConfigIssues issues;
  CheckPositive(issues, "min_median_length_px", min_median_length_px, 1000.0, " px");
  CheckClosed(issues, "min_length_fraction", min_length_fraction, 0.0, 1.0, "");
  return issues;
}

ConfigIssues ValidateIdentificationConfig(const IdentificationConfig& config) {
  ConfigIssues issues;
  CheckInt(issues, "max_detections", config.max_detections, 4, 200);
  CheckInt(issues, "max_verify_detections", config.max_verify_detections, 4, 2000);
  CheckPositive(issues, "pair_tolerance_arcsec", config.pair_tolerance_rad / kArcsecToRad, 3600.0, " arcsec");
  CheckPositive(issues, "verify_gate_arcsec", config.verify_gate_rad / kArcsecToRad, 3600.0, " arcsec");
  CheckPositive(issues, "max_false_match_probability", config.max_false_match_probability, 0.5, "");
  CheckPositive(issues, "immediate_false_match_probability", config.immediate_false_match_probability,
                config.max_false_match_probability, "");
  CheckInt(issues, "min_matched_stars", config.min_matched_stars, 4, 1000);
  CheckInt(issues, "max_hypotheses", config.max_hypotheses, 1, 100000000);
  CheckClosed(issues, "time_limit_ms", config.time_limit_ms, 0.0, 600000.0, " ms");
  return issues;
}

ConfigIssues PipelineConfig::Validate() const {
  ConfigIssues issues;
  AppendIssues(issues, extraction.Validate(), "extraction");
  for (std::size_t i = 0; i < hot_pixels.size(); ++i) {
    if (hot_pixels[i].x < 0 || hot_pixels[i].y < 0) {
      issues.push_back({"extraction.hot_pixels[" + std::to_string(i) + "]",
                        std::to_string(hot_pixels[i].x) + ", " + std::to_string(hot_pixels[i].y),
                        "[column, row] with both >= 0"});
    }
  }
  AppendIssues(issues, hot_pixel_learner.Validate(), "hot_pixel_learner");
  AppendIssues(issues, ValidateIdentificationConfig(identification), "identification");
  AppendIssues(issues, tracking.Validate(), "tracking");
  AppendIssues(issues, attitude.Validate(), "attitude");
  AppendIssues(issues, noise.Validate(), "noise");
  AppendIssues(issues, streak_check.Validate(), "streak_check");
  return issues;
}

const char* FrameStatusName(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kBadImage: return "bad_image";
    case FrameStatus::kBadConditions: return "bad_conditions";
    case FrameStatus::kTooFewStars: return "too_few_stars";
    case FrameStatus::kNoMatch: return "no_match";
    case FrameStatus::kAmbiguous: return "ambiguous";
    case FrameStatus::kDegenerateGeometry: return "degenerate_geometry";
    case FrameStatus::kNoConvergence: return "no_convergence";
    case FrameStatus::kHighResidual: return "high_residual";
  }
  return "unknown";
}

const char* IdentificationModeName(IdentificationMode mode) {
  switch (mode) {
    case IdentificationMode::kNone: return "none";
    case IdentificationMode::kLostInSpace: return "lis";
    case IdentificationMode::kTracking: return "track";
  }
  return "unknown";
}

std::optional<Mat3> FrameSolution::R_dp_from_sensor() const {
  if (!ok() || !attitude.estimate) return std::nullopt;
  return attitude.estimate->R_ref_from_sensor;  // the pipeline's reference frame is DP
}

// --- pipeline ------------------------------------------------------------------------------

SensorPipeline::SensorPipeline(const SensorConfig& sensor, const PipelineConfig& config,
                               const StarCatalog& catalog, const IdentificationDatabase& database)
    : sensor_(sensor),
      config_(config),
      catalog_(catalog),
      database_(database),
      camera_(sensor.camera),
      extractor_([&] {
        ExtractionConfig extraction = config.extraction;
        extraction.expected_width_px = sensor.camera.width_px;
        extraction.expected_height_px = sensor.camera.height_px;
        return extraction;
      }()),
      learner_(config.hot_pixel_learner),
      plate_scale_rad_per_px_(PlateScaleRadPerPx(sensor.camera.pixel_pitch_mm, sensor.camera.focal_length_mm)) {
  assert(sensor.Validate().empty());
  assert(config.Validate().empty());
  const NavigationStarParams params =
      NavigationStarParamsFor(sensor.magnitude_limit + config.tracking.extra_magnitudes, sensor.camera.pixel_pitch_mm,
                              sensor.camera.focal_length_mm, sensor.blend_separation_px);
  for (std::size_t index : SelectNavigationStars(catalog, params).indices) {
    const CatalogStar& star = catalog[index];
    tracking_stars_.push_back({star.hip, index, star.UnitVectorIcrs(), star.v_mag});
  }
}

std::vector<cv::Point> SensorPipeline::HotPixels() const {
  std::vector<cv::Point> pixels = config_.hot_pixels;
  if (config_.learn_hot_pixels) {
    for (const cv::Point& p : learner_.HotPixels()) {
      if (std::find(pixels.begin(), pixels.end(), p) == pixels.end()) pixels.push_back(p);
    }
  }
  return pixels;
}

ObservedStar SensorPipeline::MakeStar(const DetectedStar& detection, std::size_t detection_index,
                                      std::size_t catalog_index, const ObservedPlace& place) const {
  ObservedStar star;
  star.detection_index = detection_index;
  star.hip = place.hip;
  star.catalog_index = catalog_index;
  star.centroid = detection.centroid;
  star.w_sensor = camera_.PixelToSensor(detection.centroid);
  star.v_dp = place.v_dp;
  star.observed_elevation_rad = place.observed_elevation_rad;
  star.refraction_rad = place.refraction_rad;
  star.snr = detection.snr;
  star.v_mag = catalog_[catalog_index].v_mag;
  const StarNoiseModel& noise = config_.noise;
  const double snr = std::max(detection.snr, 1.0);
  const auto sigma_rad = [&](double sigma_px) {
    return std::hypot(sigma_px * plate_scale_rad_per_px_, noise.systematic_arcsec * kArcsecToRad);
  };
  const double major_px = std::max(detection.sigma_major_px, config_.extraction.psf_sigma_px);
  double along_px = std::hypot(noise.centroid_scale * major_px / snr, noise.centroid_floor_px);
  const bool trail = detection.method == CentroidMethod::kStreakFit || detection.elongated;
  if (detection.method == CentroidMethod::kStreakFit) {
    along_px = std::max(along_px, noise.streak_fit_scale * detection.centroid_sigma_px);
  }
  if (!trail) {
    star.sigma_rad = sigma_rad(along_px);
    return star;
  }
  // Anisotropic: across the trail from the minor axis, along it from the major axis.
  const double minor_px = std::max(detection.sigma_minor_px, config_.extraction.psf_sigma_px);
  const double across_px = std::min(along_px, std::hypot(noise.centroid_scale * minor_px / snr, noise.centroid_floor_px));
  star.sigma_rad = sigma_rad(across_px);
  star.sigma_along_rad = sigma_rad(along_px);
  // The major axis' direction on the sky: one pixel along it through the camera model.
  const PixelCoord step{detection.centroid.col_px + std::cos(detection.angle_rad),
                        detection.centroid.row_px + std::sin(detection.angle_rad)};
  const Vec3 towards = camera_.PixelToSensor(step) - star.w_sensor;
  const Vec3 along = towards - towards.dot(star.w_sensor) * star.w_sensor;
  if (along.norm() > 0.0 && along.allFinite()) {
    star.along_sensor = along.normalized();
  } else {
    star.sigma_rad = star.sigma_along_rad;  // no direction: isotropic at the larger sigma
    star.sigma_along_rad = 0.0;
  }
  return star;
}

struct SensorPipeline::Candidate {
  std::size_t catalog_index = 0;
  ObservedPlace place;
  PixelCoord pixel;
};

std::vector<SensorPipeline::Candidate> SensorPipeline::PredictTrackingStars(const SkyFrame& sky,
                                                                            const Refraction& refraction,
                                                                            const Mat3& R_dp_from_sensor_prior) const {
  const Vec3 boresight_icrs = sky.CoarseIcrsFromDp() * R_dp_from_sensor_prior.col(0);
  const double coarse_gate_rad = config_.tracking.coarse_gate_px * plate_scale_rad_per_px_;
  const double radius_rad = camera_.FieldOfViewDiagonalRad() / 2 + coarse_gate_rad + 0.2 * kDegToRad;
  const double min_dot = std::cos(radius_rad);
  const Mat3 R_sensor_from_dp_prior = R_dp_from_sensor_prior.transpose();
  const double margin = config_.tracking.coarse_gate_px;
  std::vector<Candidate> candidates;
  for (const IdentificationStar& nav : tracking_stars_) {
    if (nav.u_icrs.dot(boresight_icrs) < min_dot) continue;
    const ObservedPlace place = sky.Observe(catalog_[nav.catalog_index], refraction);
    if (place.status != ObservedPlaceStatus::kOk) continue;
    const Projection projection = camera_.SensorToPixel(R_sensor_from_dp_prior * place.v_dp);
    if (projection.status == ProjectionStatus::kBehindCamera) continue;
    const PixelCoord& p = projection.pixel;
    if (p.col_px < -margin || p.row_px < -margin || p.col_px > camera_.config().width_px + margin ||
        p.row_px > camera_.config().height_px + margin) {
      continue;
    }
    candidates.push_back({nav.catalog_index, place, p});
  }
  return candidates;
}

SensorPipeline::CandidateDetectionPairs SensorPipeline::MutualNearest(const std::vector<Candidate>& candidates,
                                                                      const std::vector<DetectedStar>& detections,
                                                                      double offset_col, double offset_row,
                                                                      double gate_px) {
  // Nearest detection of each candidate (shifted by the offset) within the gate, and nearest
  // candidate of each detection: the pairs that are each other's nearest.
  const double gate2 = gate_px * gate_px;
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> best_detection(candidates.size(), kNone);
  std::vector<double> best_detection_d2(candidates.size(), gate2);
  std::vector<std::size_t> best_candidate(detections.size(), kNone);
  std::vector<double> best_candidate_d2(detections.size(), gate2);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const double col = candidates[c].pixel.col_px + offset_col;
    const double row = candidates[c].pixel.row_px + offset_row;
    for (std::size_t d = 0; d < detections.size(); ++d) {
      const double dc = detections[d].centroid.col_px - col;
      const double dr = detections[d].centroid.row_px - row;
      const double d2 = dc * dc + dr * dr;
      if (d2 < best_detection_d2[c]) {
        best_detection_d2[c] = d2;
        best_detection[c] = d;
      }
      if (d2 < best_candidate_d2[d]) {
        best_candidate_d2[d] = d2;
        best_candidate[d] = c;
      }
    }
  }
  CandidateDetectionPairs pairs;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const std::size_t d = best_detection[c];
    if (d != kNone && best_candidate[d] == c) pairs.emplace_back(c, d);
  }
  return pairs;
}

PixelCoord SensorPipeline::MedianOffset(const std::vector<Candidate>& candidates,
                                        const std::vector<DetectedStar>& detections,
                                        const CandidateDetectionPairs& pairs) {
  std::vector<double> d_col, d_row;
  for (const auto& [c, d] : pairs) {
    d_col.push_back(detections[d].centroid.col_px - candidates[c].pixel.col_px);
    d_row.push_back(detections[d].centroid.row_px - candidates[c].pixel.row_px);
  }
  auto median = [](std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
  };
  return {median(d_col), median(d_row)};
}

std::vector<ObservedStar> SensorPipeline::TrackedStars(const std::vector<Candidate>& candidates,
                                                       const std::vector<DetectedStar>& detections,
                                                       const CandidateDetectionPairs& pairs) const {
  std::vector<ObservedStar> stars;
  for (const auto& [c, d] : pairs) {
    stars.push_back(MakeStar(detections[d], d, candidates[c].catalog_index, candidates[c].place));
  }
  std::sort(stars.begin(), stars.end(),
            [](const ObservedStar& a, const ObservedStar& b) { return a.detection_index < b.detection_index; });
  return stars;
}

void SensorPipeline::ProjectCandidates(const Mat3& R_sensor_from_dp, std::vector<Candidate>* candidates) const {
  for (Candidate& candidate : *candidates) {
    const Projection projection = camera_.SensorToPixel(R_sensor_from_dp * candidate.place.v_dp);
    candidate.pixel = projection.status == ProjectionStatus::kBehindCamera ? PixelCoord{-1e9, -1e9} : projection.pixel;
  }
}

bool SensorPipeline::Track(const SkyFrame& sky, const Refraction& refraction,
                           const Mat3& R_dp_from_sensor_prior, FrameSolution* solution,
                           std::vector<Candidate> predicted) const {
  const std::vector<DetectedStar>& detections = solution->extraction.stars;
  const int min_stars = config_.tracking.min_tracked_stars;
  if (static_cast<int>(detections.size()) < min_stars) return false;

  // 1. Navigation stars near the predicted boresight, observed and projected.
  std::vector<Candidate> candidates =
      predicted.empty() ? PredictTrackingStars(sky, refraction, R_dp_from_sensor_prior) : std::move(predicted);
  if (static_cast<int>(candidates.size()) < min_stars) return false;

  // 2. Coarse: the median image-plane offset of the prior.
  const CandidateDetectionPairs coarse =
      MutualNearest(candidates, detections, 0.0, 0.0, config_.tracking.coarse_gate_px);
  if (static_cast<int>(coarse.size()) < min_stars) return false;
  const PixelCoord offset = MedianOffset(candidates, detections, coarse);
  solution->tracking_offset_px = std::hypot(offset.col_px, offset.row_px);
  // Windows placed by a prior that is off by more than half their margin may hold the wrong
  // stars, or parts of them: the whole frame decides instead.
  if (solution->windowed && solution->tracking_offset_px > 0.5 * config_.tracking.window_margin_px) return false;

  // 3. Fine: shifted match, attitude, then re-prediction with it and the final match.
  const double fine_gate_px = config_.tracking.fine_gate_arcsec * kArcsecToRad / plate_scale_rad_per_px_;
  std::vector<ObservedStar> stars =
      TrackedStars(candidates, detections, MutualNearest(candidates, detections, offset.col_px, offset.row_px, fine_gate_px));
  if (static_cast<int>(stars.size()) < min_stars) {
    solution->tracking_matches = static_cast<int>(stars.size());
    return false;
  }
  AttitudeInput input;
  for (const ObservedStar& star : stars) input.stars.push_back(star.ToAttitudeStar());
  const AttitudeResult first = EstimateAttitude(input, config_.attitude);
  if (!first.ok()) return false;
  ProjectCandidates(first.estimate->R_sensor_from_ref, &candidates);  // the reference frame is DP
  stars = TrackedStars(candidates, detections, MutualNearest(candidates, detections, 0.0, 0.0, fine_gate_px));
  solution->tracking_matches = static_cast<int>(stars.size());
  if (static_cast<int>(stars.size()) < min_stars) return false;
  solution->stars = std::move(stars);
  return true;
}

bool SensorPipeline::LostInSpace(const SkyFrame& sky, const Refraction& refraction, FrameSolution* solution) const {
  const std::vector<DetectedStar>& detections = solution->extraction.stars;
  IdentificationResult result = IdentifyStars(database_, camera_, detections, config_.identification);
  std::vector<ObservedStar> stars;
  if (result.ok()) {
    for (const IdentifiedStar& match : result.matches) {
      const std::size_t catalog_index = database_.stars[match.nav_index].catalog_index;
      const ObservedPlace place = sky.Observe(catalog_[catalog_index], refraction);
      if (place.status != ObservedPlaceStatus::kOk) continue;  // below 5 deg: no trusted refraction
      stars.push_back(MakeStar(detections[match.detection_index], match.detection_index, catalog_index, place));
    }
  }
  switch (result.status) {
    case IdentificationStatus::kOk:
      solution->status = FrameStatus::kOk;
      break;
    case IdentificationStatus::kTooFewStars:
      solution->status = FrameStatus::kTooFewStars;
      solution->reason = "lost-in-space: " + std::to_string(detections.size()) + " detections, " +
                         std::to_string(config_.identification.min_matched_stars) + " needed";
      break;
    case IdentificationStatus::kNoMatch:
      solution->status = FrameStatus::kNoMatch;
      solution->reason = "lost-in-space: no verified match among " + std::to_string(result.hypotheses_tested) +
                         " hypotheses (" + std::to_string(result.detections_used) + " detections)";
      break;
    case IdentificationStatus::kAmbiguous:
      solution->status = FrameStatus::kAmbiguous;
      solution->reason = "lost-in-space: several different matches, none unique";
      break;
  }
  solution->lost_in_space = std::move(result);
  if (!solution->lost_in_space->ok()) return false;
  solution->stars = std::move(stars);
  return true;
}

void SensorPipeline::DropFragments(FrameSolution* solution) const {
  const std::vector<DetectedStar>& detections = solution->extraction.stars;
  std::vector<double> lengths;
  for (const DetectedStar& d : detections) {
    if (d.method == CentroidMethod::kStreakFit) lengths.push_back(d.streak_length_px);
  }
  if (lengths.size() < 3) return;
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  solution->median_trail_px = lengths[lengths.size() / 2];
  const StreakCheckConfig& check = config_.streak_check;
  if (!check.enabled || solution->median_trail_px < check.min_median_length_px) return;
  // In a frame of trails, only fitted trails of about the common length are trusted: a
  // detection that is not a fitted trail is a fragment (or a cosmic ray) whose centroid is
  // not the trail's centre.
  const double min_length = check.min_length_fraction * solution->median_trail_px;
  const auto is_fragment = [&](const ObservedStar& star) {
    const DetectedStar& d = detections[star.detection_index];
    return d.method != CentroidMethod::kStreakFit || d.streak_length_px < min_length;
  };
  const auto end = std::remove_if(solution->stars.begin(), solution->stars.end(), is_fragment);
  solution->fragments_dropped = static_cast<int>(solution->stars.end() - end);
  solution->stars.erase(end, solution->stars.end());
}

namespace {

// A star's sigmas with the isotropic part of its variance scaled by F: sigma^2 -> F sigma^2
// on both axes, and a trail's along-trail excess (sigma_along^2 - sigma^2, the trail model)
// kept. Seeing and scintillation, what residuals above the model reveal, add to both axes
// alike. F < 1 (residuals below the model) scales both: which part was pessimistic is
// not known.
void ScaleIsotropicVariance(double F, double* sigma_rad, double* sigma_along_rad) {
  if (F < 1.0) {
    *sigma_rad *= std::sqrt(F);
    *sigma_along_rad *= std::sqrt(F);
    return;
  }
  if (*sigma_along_rad > 0.0) {
    const double excess = *sigma_along_rad * *sigma_along_rad - *sigma_rad * *sigma_rad;
    *sigma_along_rad = std::sqrt(F * *sigma_rad * *sigma_rad + std::max(excess, 0.0));
  }
  *sigma_rad *= std::sqrt(F);
}

}  // namespace

void SensorPipeline::ScaleByResiduals(AttitudeInput* input, FrameSolution* solution) const {
  const double prior_dof = config_.noise.residual_prior_dof;
  const AttitudeResult& result = solution->attitude;
  double first = ChiSquarePerDof(result, prior_dof);
  // With trails the factor that makes F = (prior_dof + F chi2(F)) / (prior_dof + dof) hold
  // is found by iteration (a contraction: F chi2(F) grows more slowly than F); without, the
  // first step is the exact answer.
  const double dof = 2.0 * result.diagnostics.stars_used - 3.0;
  const bool trails = std::any_of(input->stars.begin(), input->stars.end(), [](const AttitudeStar& s) { return s.anisotropic(); });
  if (trails && dof > 0.0 && first > 1.0) {
    const Mat3& R_sensor_from_dp = result.estimate->R_sensor_from_ref;
    for (int iteration = 0; iteration < 30; ++iteration) {
      double chi2 = 0.0;
      for (std::size_t i = 0; i < input->stars.size(); ++i) {
        if (result.diagnostics.residuals[i].rejected) continue;
        AttitudeStar star = input->stars[i];
        ScaleIsotropicVariance(first, &star.sigma_rad, &star.sigma_along_rad);
        chi2 += StarChiSquare(star, R_sensor_from_dp);
      }
      const double next = (prior_dof + first * chi2) / (prior_dof + dof);
      const bool converged = std::abs(next - first) <= 1e-9 * first;
      first = next;
      if (converged) break;
    }
  }
  for (AttitudeStar& star : input->stars) ScaleIsotropicVariance(first, &star.sigma_rad, &star.sigma_along_rad);
  AttitudeResult again = EstimateAttitude(*input, config_.attitude);
  if (!again.ok()) return;  // keep the first solution and its model sigmas
  const double second = ChiSquarePerDof(again, prior_dof);
  SetCovariance(again.estimate->covariance_sensor * second, &*again.estimate);
  solution->attitude = std::move(again);
  solution->variance_factor = first * second;
  for (ObservedStar& star : solution->stars) {
    ScaleIsotropicVariance(first, &star.sigma_rad, &star.sigma_along_rad);
    star.sigma_rad *= std::sqrt(second);
    star.sigma_along_rad *= std::sqrt(second);
  }
}

void SensorPipeline::SolveAttitude(FrameSolution* solution) const {
  const auto start = std::chrono::steady_clock::now();
  DropFragments(solution);
  AttitudeInput input;
  for (const ObservedStar& star : solution->stars) {
    input.stars.push_back(star.ToAttitudeStar());
  }
  solution->attitude = EstimateAttitude(input, config_.attitude);
  if (config_.noise.residual_scaling && solution->attitude.ok()) ScaleByResiduals(&input, solution);
  const AttitudeDiagnostics& diagnostics = solution->attitude.diagnostics;
  for (std::size_t i = 0; i < diagnostics.residuals.size() && i < solution->stars.size(); ++i) {
    solution->stars[i].residual_arcsec = diagnostics.residuals[i].residual_arcsec;
    solution->stars[i].rejected = diagnostics.residuals[i].rejected;
  }
  solution->identified = static_cast<int>(solution->stars.size());
  solution->used = diagnostics.stars_used;
  switch (solution->attitude.status) {
    case AttitudeStatus::kOk:
      solution->status = FrameStatus::kOk;
      solution->reason = "ok";
      break;
    case AttitudeStatus::kTooFewStars:
      solution->status = FrameStatus::kTooFewStars;
      solution->reason = std::to_string(solution->stars.size()) + " identified stars, " +
                         std::to_string(config_.attitude.min_stars) + " needed for the attitude";
      break;
    case AttitudeStatus::kDegenerateGeometry:
      solution->status = FrameStatus::kDegenerateGeometry;
      solution->reason = AttitudeStatusReason(solution->attitude.status);
      break;
    case AttitudeStatus::kNoConvergence:
      solution->status = FrameStatus::kNoConvergence;
      solution->reason = AttitudeStatusReason(solution->attitude.status);
      break;
    case AttitudeStatus::kHighResidual:
      solution->status = FrameStatus::kHighResidual;
      solution->reason = AttitudeStatusReason(solution->attitude.status);
      break;
  }
  solution->attitude_ms = MillisecondsSince(start);
}

FrameSolution SensorPipeline::Process(const cv::Mat& image, const FrameConditions& conditions,
                                      const std::optional<Mat3>& R_dp_from_sensor_prior) {
  const TrackingConfig& tracking = config_.tracking;
  // Windows only right after a solved frame: a prior from elsewhere (the design installation)
  // can be arcminutes off, more than the windows allow for.
  const bool try_windows = R_dp_from_sensor_prior && tracking.enabled && tracking.windowed && last_solved_ &&
                           windowed_since_whole_ + 1 < tracking.full_frame_every;
  FrameSolution solution;
  double spent_extraction_ms = 0.0, spent_identification_ms = 0.0;
  if (try_windows) {
    solution = ProcessPass(image, conditions, R_dp_from_sensor_prior, true);
    if (solution.ok()) {
      ++windowed_since_whole_;
      last_trail_px_ = solution.median_trail_px;
      return solution;  // last_solved_ stays true
    }
    spent_extraction_ms = solution.extraction_ms;
    spent_identification_ms = solution.identification_ms;
  }
  solution = ProcessPass(image, conditions, R_dp_from_sensor_prior, false);
  solution.window_fallback = try_windows;
  solution.extraction_ms += spent_extraction_ms;  // the time the windows cost counts too
  solution.identification_ms += spent_identification_ms;
  if (R_dp_from_sensor_prior) windowed_since_whole_ = 0;
  last_solved_ = solution.ok();
  if (solution.ok()) last_trail_px_ = solution.median_trail_px;
  return solution;
}

std::vector<cv::Rect> SensorPipeline::WindowsAround(const std::vector<Candidate>& candidates) const {
  const double half = config_.tracking.window_margin_px + 0.75 * last_trail_px_ + config_.extraction.window_margin_px;
  const int h = static_cast<int>(std::ceil(half));
  std::vector<cv::Rect> windows;
  windows.reserve(candidates.size());
  for (const Candidate& c : candidates) {
    const int col = static_cast<int>(std::lround(c.pixel.col_px));
    const int row = static_cast<int>(std::lround(c.pixel.row_px));
    windows.emplace_back(col - h, row - h, 2 * h + 1, 2 * h + 1);  // clipped by the extractor
  }
  return windows;
}

FrameSolution SensorPipeline::ProcessPass(const cv::Mat& image, const FrameConditions& conditions,
                                          const std::optional<Mat3>& R_dp_from_sensor_prior, bool windowed) {
  FrameSolution solution;
  solution.had_prior = R_dp_from_sensor_prior.has_value();
  solution.windowed = windowed;

  // A frame of the other depth would be measured against the wrong saturation level.
  const int expected_type = sensor_.camera.bit_depth == 8 ? CV_8UC1 : CV_16UC1;
  if (!image.empty() && image.channels() == 1 && (image.depth() == CV_8U || image.depth() == CV_16U) &&
      image.type() != expected_type) {
    solution.status = FrameStatus::kBadImage;
    solution.reason = std::string("bad image: ") + (image.depth() == CV_8U ? "8" : "16") + "-bit pixels, sensor " +
                      SensorIdName(sensor_.id) + " is configured for " + std::to_string(sensor_.camera.bit_depth) +
                      "-bit (camera.bit_depth)";
    return solution;
  }
  auto start = std::chrono::steady_clock::now();
  const std::vector<cv::Point> hot_pixels = HotPixels();
  std::vector<Candidate> predicted;
  if (windowed) {
    // The tracking stars first: their predictions place the windows (WINDOWS).
    if (!conditions.weather.Validate().empty()) return solution;
    const SkyFrame sky = PrepareSkyFrame({conditions.utc, conditions.site, conditions.earth_orientation});
    if (!sky.usable()) return solution;
    predicted = PredictTrackingStars(sky, RefractionFor(sensor_, conditions.weather), *R_dp_from_sensor_prior);
    if (static_cast<int>(predicted.size()) < config_.tracking.min_tracked_stars) return solution;
    solution.extraction = extractor_.ExtractWindows(image, WindowsAround(predicted), hot_pixels);
  } else {
    solution.extraction = extractor_.Extract(image, hot_pixels);
  }
  solution.extraction_ms = MillisecondsSince(start);
  if (!solution.extraction.Ok()) {
    solution.status = FrameStatus::kBadImage;
    solution.reason = std::string("bad image: ") + BadImageReasonName(solution.extraction.reason);
    if (solution.extraction.reason == BadImageReason::kWrongSize) {
      solution.reason += " (" + std::to_string(image.cols) + " x " + std::to_string(image.rows) + ", expected " +
                         std::to_string(sensor_.camera.width_px) + " x " + std::to_string(sensor_.camera.height_px) + ")";
    }
    return solution;
  }
  if (config_.learn_hot_pixels && !windowed) learner_.AddFrame(solution.extraction);  // whole frames only
  solution.detected = static_cast<int>(solution.extraction.stars.size());

  const ConfigIssues weather_issues = conditions.weather.Validate();
  if (!weather_issues.empty()) {
    solution.status = FrameStatus::kBadConditions;
    solution.reason = DescribeIssue(weather_issues.front(), "weather");
    return solution;
  }
  const SkyFrame sky = PrepareSkyFrame({conditions.utc, conditions.site, conditions.earth_orientation});
  if (!sky.usable()) {
    solution.status = FrameStatus::kBadConditions;
    solution.reason = sky.reason();
    return solution;
  }
  const Refraction refraction = RefractionFor(sensor_, conditions.weather);

  start = std::chrono::steady_clock::now();
  if (R_dp_from_sensor_prior && config_.tracking.enabled) {
    if (Track(sky, refraction, *R_dp_from_sensor_prior, &solution, std::move(predicted))) {
      solution.mode = IdentificationMode::kTracking;
      solution.identification_ms = MillisecondsSince(start);
      SolveAttitude(&solution);
      if (solution.ok()) return solution;
      solution.stars.clear();
    }
    solution.fell_back = true;
  }
  if (windowed) {  // windows serve tracking only; the caller extracts the whole frame
    solution.identification_ms = MillisecondsSince(start);
    solution.reason = "windows: tracking did not hold";
    return solution;
  }
  solution.mode = IdentificationMode::kLostInSpace;
  const bool identified = LostInSpace(sky, refraction, &solution);
  solution.identification_ms = MillisecondsSince(start);
  if (!identified) return solution;
  SolveAttitude(&solution);
  // Lost-in-space holds the stars its verification matched (a third of a dock frame's), not
  // every star in the frame: its attitude as the prior, the tracking match on the same
  // detections takes them all, and the frame is solved again from them (same mode reported).
  if (solution.ok() && config_.tracking.enabled) {
    FrameSolution all = solution;
    all.stars.clear();
    if (Track(sky, refraction, *solution.R_dp_from_sensor(), &all, {}) && all.stars.size() > solution.stars.size()) {
      SolveAttitude(&all);
      if (all.ok()) {
        all.identification_ms = MillisecondsSince(start);
        return all;
      }
    }
  }
  return solution;
}

// --- tracker -------------------------------------------------------------------------------

AttitudeTracker::AttitudeTracker(const TrackingConfig& config) : config_(config) {}

void AttitudeTracker::Reset() {
  last_.reset();
  previous_.reset();
}

void AttitudeTracker::Update(const UtcTime& utc, const Mat3& R_dp_from_sensor) {
  previous_ = last_;
  last_ = Sample{utc, R_dp_from_sensor};
}

void AttitudeTracker::SetFallbackPrior(const std::optional<Mat3>& R_dp_from_sensor) { fallback_ = R_dp_from_sensor; }

std::optional<Mat3> AttitudeTracker::Predict(const UtcTime& utc) const {
  if (!last_) return fallback_;
  const double age_s = SecondsBetween(last_->utc, utc);
  if (std::abs(age_s) > config_.max_prior_age_s) return fallback_;
  if (!previous_) return last_->R_dp_from_sensor;
  const double baseline_s = SecondsBetween(previous_->utc, last_->utc);
  if (!(baseline_s > 0.0 && baseline_s <= config_.max_rate_baseline_s)) return last_->R_dp_from_sensor;
  // Rotation in DP from the previous to the last attitude, scaled to the prediction time.
  const Vec3 phi_dp = LogRotation(last_->R_dp_from_sensor * previous_->R_dp_from_sensor.transpose());
  return ExpRotation(phi_dp * (age_s / baseline_s)) * last_->R_dp_from_sensor;
}

}  // namespace astrodeck
