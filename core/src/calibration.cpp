#include "astrodeck/core/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>

#include "validation.hpp"

namespace astrodeck {
namespace {

// (azimuth, elevation, roll) of R minus those of R0, wrapped, radians.
Vec3 AngleDifference(const InstallationAngles& a, const InstallationAngles& b) {
  return Vec3(WrapPi(a.azimuth_rad - b.azimuth_rad), a.elevation_rad - b.elevation_rad,
              WrapPi(a.roll_rad - b.roll_rad));
}

AngleTripleArcsec ToArcsec(const Vec3& radians) {
  return {radians.x() / kArcsecToRad, radians.y() / kArcsecToRad, radians.z() / kArcsecToRad};
}

}  // namespace

AngleTripleArcsec InstallationDifferenceArcsec(const InstallationAngles& estimate, const InstallationAngles& reference) {
  AngleTripleArcsec d;
  d.azimuth = WrapPi(estimate.azimuth_rad - reference.azimuth_rad) / kArcsecToRad * std::cos(estimate.elevation_rad);
  d.elevation = (estimate.elevation_rad - reference.elevation_rad) / kArcsecToRad;
  d.roll = WrapPi(estimate.roll_rad - reference.roll_rad) / kArcsecToRad;
  return d;
}

CalibrationFrame CalibrationFrameFrom(const FrameSolution& solution, const std::string& label, const UtcTime& utc) {
  CalibrationFrame frame;
  frame.label = label;
  frame.utc = utc;
  frame.solved = solution.ok();
  frame.reason = std::string(FrameStatusName(solution.status)) + ": " + solution.reason;
  if (!solution.ok()) return frame;
  frame.R_dp_from_sensor = solution.attitude.estimate->R_ref_from_sensor;
  frame.residual_rms_arcsec = solution.attitude.diagnostics.residual_rms_arcsec;
  frame.covariance_sensor = solution.attitude.estimate->covariance_sensor;
  for (const ObservedStar& star : solution.stars) {
    if (!star.rejected) frame.stars.push_back(star.ToAttitudeStar());
  }
  return frame;
}

ConfigIssues CalibrationConfig::Validate() const {
  ConfigIssues issues;
  if (min_frames < 1 || min_frames > 100000) issues.push_back({"min_frames", std::to_string(min_frames), "[1, 100000]"});
  if (min_stars_per_frame < 2 || min_stars_per_frame > 1000) {
    issues.push_back({"min_stars_per_frame", std::to_string(min_stars_per_frame), "[2, 1000]"});
  }
  detail::CheckPositive(issues, "max_frame_residual_arcsec", max_frame_residual_arcsec, 3600.0, " arcsec");
  detail::CheckPositive(issues, "max_frame_deviation_arcsec", max_frame_deviation_arcsec, 36000.0, " arcsec");
  detail::CheckClosed(issues, "frame_outlier_k_sigma", frame_outlier_k_sigma, 2.0, 100.0, " sigma");
  detail::CheckPositive(issues, "target_sigma_arcsec.azimuth", target_sigma_arcsec.azimuth, 3600.0, " arcsec");
  detail::CheckPositive(issues, "target_sigma_arcsec.elevation", target_sigma_arcsec.elevation, 3600.0, " arcsec");
  detail::CheckPositive(issues, "target_sigma_arcsec.roll", target_sigma_arcsec.roll, 3600.0, " arcsec");
  return issues;
}

const char* CalibrationStatusName(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::kOk: return "ok";
    case CalibrationStatus::kTooFewFrames: return "too_few_frames";
    case CalibrationStatus::kSolveFailed: return "solve_failed";
    case CalibrationStatus::kInvalidConfig: return "invalid_config";
  }
  return "unknown";
}

Vec3 InstallationAngleSigmas(const Mat3& R_deck_from_sensor, const Mat3& covariance_sensor) {
  return EulerAngleSigmas(R_deck_from_sensor, covariance_sensor);
}

namespace {

// 1. Per-frame screening that does not need the joint estimate: solved, enough stars, a
// small enough residual. Fills each frame's report; returns which frames are accepted.
std::vector<bool> ScreenFrames(const std::vector<CalibrationFrame>& frames, const Mat3& R_deck_from_dp,
                               const CalibrationConfig& config, CalibrationResult* result) {
  result->frames.resize(frames.size());
  std::vector<bool> accepted(frames.size(), false);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const CalibrationFrame& frame = frames[k];
    CalibrationFrameReport& report = result->frames[k];
    report.label = frame.label;
    report.utc = frame.utc;
    report.stars = static_cast<int>(frame.stars.size());
    report.residual_rms_arcsec = frame.residual_rms_arcsec;
    if (!frame.solved) {
      report.reason = frame.reason.empty() ? "not solved" : frame.reason;
      continue;
    }
    report.angles = InstallationFromMatrix(NearestRotation(R_deck_from_dp * frame.R_dp_from_sensor));
    if (report.stars < config.min_stars_per_frame) {
      std::ostringstream why;
      why << report.stars << " stars (< " << config.min_stars_per_frame << ")";
      report.reason = why.str();
      continue;
    }
    if (frame.residual_rms_arcsec > config.max_frame_residual_arcsec) {
      std::ostringstream why;
      why.precision(3);
      why << "residual " << frame.residual_rms_arcsec << "\" (> " << config.max_frame_residual_arcsec << "\")";
      report.reason = why.str();
      continue;
    }
    accepted[k] = true;
  }
  return accepted;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(mid), values.end());
  double median = values[mid];
  if (values.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(values.begin(), values.begin() + static_cast<long>(mid)));
  }
  return median;
}

// The accepted frames' per-frame installations R_k and covariances, in time order.
struct FrameSample {
  std::size_t index = 0;  // into the input frames
  std::int64_t unix_ns = 0;
  Mat3 R_deck_from_sensor = Mat3::Identity();
  Mat3 covariance_sensor = Mat3::Zero();
  Vec3 e = Vec3::Zero();  // log(R^T R_k), sensor axes, at the current estimate
};

std::vector<FrameSample> Samples(const std::vector<CalibrationFrame>& frames, const std::vector<bool>& accepted,
                                 const Mat3& R_deck_from_dp) {
  std::vector<FrameSample> samples;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (!accepted[k]) continue;
    samples.push_back({k, UnixNsFromUtc(frames[k].utc), NearestRotation(R_deck_from_dp * frames[k].R_dp_from_sensor),
                       frames[k].covariance_sensor, Vec3::Zero()});
  }
  std::stable_sort(samples.begin(), samples.end(),
                   [](const FrameSample& a, const FrameSample& b) { return a.unix_ns < b.unix_ns; });
  return samples;
}

void UpdateResiduals(const Mat3& R, std::vector<FrameSample>* samples) {
  for (FrameSample& f : *samples) f.e = LogRotation(R.transpose() * f.R_deck_from_sensor);
}

// Per axis: the median and the robust spread (1.4826 MAD) of the residuals e_k.
void RobustSpread(const std::vector<FrameSample>& samples, Vec3* median, Vec3* spread) {
  for (int a = 0; a < 3; ++a) {
    std::vector<double> values;
    for (const FrameSample& f : samples) values.push_back(f.e[a]);
    (*median)[a] = Median(values);
    for (double& v : values) v = std::abs(v - (*median)[a]);
    (*spread)[a] = 1.4826 * Median(values);
  }
}

// 2. The weighted mean rotation with W_k = (P_k + Q)^-1, Q from the robust scatter.
// Returns [sum W_k]^-1.
Mat3 WeightedMeanRotation(std::vector<FrameSample>* samples, Mat3* R, Vec3* q_out) {
  *R = [&] {  // start: the chordal mean
    Mat3 sum = Mat3::Zero();
    for (const FrameSample& f : *samples) sum += f.R_deck_from_sensor;
    return NearestRotation(sum);
  }();
  Mat3 information_inverse = Mat3::Identity();
  for (int iteration = 0; iteration < 50; ++iteration) {
    UpdateResiduals(*R, samples);
    Vec3 median, spread;
    RobustSpread(*samples, &median, &spread);
    Vec3 star_variance = Vec3::Zero();
    for (const FrameSample& f : *samples) star_variance += f.covariance_sensor.diagonal();
    star_variance /= static_cast<double>(samples->size());
    const Vec3 q = (spread.cwiseProduct(spread) - star_variance).cwiseMax(0.0);
    Mat3 information = Mat3::Zero();
    Vec3 weighted = Vec3::Zero();
    for (const FrameSample& f : *samples) {
      const Mat3 W = (f.covariance_sensor + Mat3(q.asDiagonal())).inverse();
      information += W;
      weighted += W * f.e;
    }
    information_inverse = information.inverse();
    const Vec3 step = information_inverse * weighted;
    *R = NearestRotation(*R * ExpRotation(step));
    *q_out = q;
    if (step.norm() < 1e-13) break;
  }
  UpdateResiduals(*R, samples);
  return information_inverse;
}

// 3. Frames far from the rest (robust) or grossly off. Returns whether any was rejected.
bool RejectOutlyingFrames(const std::vector<FrameSample>& samples, const CalibrationConfig& config,
                          std::vector<bool>* accepted, CalibrationResult* result) {
  Vec3 median, spread;
  RobustSpread(samples, &median, &spread);
  // A spread of 0 (identical frames, e.g. noiseless) would reject on rounding: floor it at the
  // star noise of the frames.
  Vec3 star_sigma = Vec3::Zero();
  for (const FrameSample& f : samples) star_sigma += f.covariance_sensor.diagonal();
  star_sigma = (star_sigma / static_cast<double>(samples.size())).cwiseSqrt();
  const Vec3 limit = config.frame_outlier_k_sigma * spread.cwiseMax(star_sigma);
  bool rejected_any = false;
  const char* axis_names[] = {"roll", "cross Y", "cross Z"};
  for (const FrameSample& f : samples) {
    CalibrationFrameReport& report = result->frames[f.index];
    report.deviation_arcsec = f.e.norm() / kArcsecToRad;
    std::ostringstream why;
    why.precision(3);
    if (report.deviation_arcsec > config.max_frame_deviation_arcsec) {
      why << "deviates " << report.deviation_arcsec << "\" from the joint estimate (> "
          << config.max_frame_deviation_arcsec << "\")";
    } else {
      for (int a = 0; a < 3; ++a) {
        if (std::abs(f.e[a] - median[a]) > limit[a]) {
          why << axis_names[a] << " " << (f.e[a] - median[a]) / kArcsecToRad << "\" from the median (> "
              << config.frame_outlier_k_sigma << " x " << limit[a] / config.frame_outlier_k_sigma / kArcsecToRad
              << "\")";
          break;
        }
      }
    }
    if (why.str().empty()) continue;
    (*accepted)[f.index] = false;
    report.reason = why.str();
    rejected_any = true;
  }
  return rejected_any;
}

// SIGMAS (calibration.hpp): the AR(1) model of the frame-level error per axis, and the
// variance of the mean.
FrameErrorModel ErrorModel(const std::vector<FrameSample>& samples, Vec3* variance_of_mean) {
  FrameErrorModel model;
  const double n = static_cast<double>(samples.size());
  for (const FrameSample& f : samples) model.star_variance += f.covariance_sensor.diagonal();
  model.star_variance /= n;
  // Per axis: the frame-level variance (plain scatter minus the star part) and the lag-1
  // autocovariance, in time order.
  Vec3 gamma1 = Vec3::Zero();
  for (int a = 0; a < 3; ++a) {
    double mean = 0.0;
    for (const FrameSample& f : samples) mean += f.e[a];
    mean /= n;
    double gamma0 = 0.0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const double d = samples[k].e[a] - mean;
      gamma0 += d * d;
      if (k + 1 < samples.size()) gamma1[a] += d * (samples[k + 1].e[a] - mean);
    }
    model.frame_variance[a] = std::max(0.0, gamma0 / n - model.star_variance[a]);
    gamma1[a] /= n;
  }
  // One correlation time for the frame-level process (the mount settles, the image moves,
  // as one), pooled over the axes where it is measurable: the mean of their lag-1
  // correlations, then the small-sample bias correction. Pooling makes it far less noisy than
  // one axis alone on a short session.
  double phi_sum = 0.0;
  int phi_axes = 0;
  for (int a = 0; a < 3; ++a) {
    if (model.frame_variance[a] > model.star_variance[a]) {
      phi_sum += std::clamp(gamma1[a] / model.frame_variance[a], 0.0, 0.999);
      ++phi_axes;
    }
  }
  double phi = phi_axes > 0 ? phi_sum / phi_axes : 0.0;
  if (phi_axes > 0) phi = std::min(0.999, phi + (1.0 + 3.0 * phi) / n);
  // f = var(mean) / q of N samples of an AR(1) sequence, exactly (not the long-session limit
  // tau / N, which overstates it when the session is only a few correlation times long):
  //   f = (1/N) [ (1 + phi) / (1 - phi) - 2 phi (1 - phi^N) / (N (1 - phi)^2) ].
  const double f = std::clamp(
      ((1.0 + phi) / (1.0 - phi) - 2.0 * phi * (1.0 - std::pow(phi, n)) / (n * (1.0 - phi) * (1.0 - phi))) / n,
      1.0 / n, 1.0);
  const double independent = 1.0 / f;
  // The scatter about the session's own mean is low by (1 - f); a session worth fewer than 2
  // independent frames cannot tell its scatter from its mean: floor 1 - f at 1/2 (then var
  // = 2 q_raw, the warning says it is a rough bound).
  const double unbias = 1.0 / std::max(1.0 - f, 0.5);
  // The frame-level variance is estimated from the same few independent frames, so the
  // normalised error has Student-t tails with nu = n - 1 degrees of freedom: the 1 sigma
  // reported is that of the predictive distribution, sqrt(nu / (nu - 2)) times the plug-in
  // one (nu floored at 2.5, a factor of at most sqrt(5)).
  const double nu = std::max(independent - 1.0, 2.5);
  const double predictive = nu / (nu - 2.0);
  model.predictive_factor = predictive;
  for (int a = 0; a < 3; ++a) {
    model.frame_variance[a] *= unbias;
    model.lag1_correlation[a] = model.frame_variance[a] > 0.0 ? phi : 0.0;
    const double var_plugin = model.star_variance[a] / n + model.frame_variance[a] * f;
    (*variance_of_mean)[a] = model.star_variance[a] / n + model.frame_variance[a] * f * predictive;
    model.effective_frames[a] = var_plugin > 0.0 ? (model.star_variance[a] + model.frame_variance[a]) / var_plugin : n;
  }
  return model;
}

// The covariance [sum W]^-1 with each axis' variance set to the variance of the mean (never
// below the propagated one).
Mat3 ScaleAxes(const Mat3& covariance, const Vec3& variance_of_mean) {
  Vec3 scale;
  for (int a = 0; a < 3; ++a) {
    const double target = std::max(variance_of_mean[a], covariance(a, a));
    scale[a] = covariance(a, a) > 0.0 ? std::sqrt(target / covariance(a, a)) : 1.0;
  }
  return scale.asDiagonal() * covariance * scale.asDiagonal();
}

// The warning when an angle's sigma is above its target: sigma falls as 1 / sqrt(session
// length) once the session is much longer than the correlation time.
void TargetWarnings(const CalibrationConfig& config, CalibrationResult* result) {
  const double targets[3] = {config.target_sigma_arcsec.azimuth, config.target_sigma_arcsec.elevation,
                             config.target_sigma_arcsec.roll};
  const double sigmas[3] = {result->sigma_arcsec.azimuth * std::cos(result->angles.elevation_rad),
                            result->sigma_arcsec.elevation, result->sigma_arcsec.roll};
  const char* names[3] = {"azimuth (times cos E)", "elevation", "roll"};
  for (int a = 0; a < 3; ++a) {
    if (sigmas[a] <= targets[a]) continue;
    std::ostringstream why;
    why.precision(3);
    why << "the " << names[a] << " sigma is " << sigmas[a] << "\" (target " << targets[a] << "\")";
    if (result->session_s > 0.0) {
      // The plug-in variance falls as 1 / length; the predictive (Student-t) factor of a short
      // session tends to 1 in a long one, so it is taken out of the extrapolation.
      const double needed_s = result->session_s * (sigmas[a] / targets[a]) * (sigmas[a] / targets[a]) /
                              result->error_model.predictive_factor;
      why << ": about " << (needed_s < 120.0 ? needed_s : needed_s / 60.0) << (needed_s < 120.0 ? " s" : " minutes")
          << " of frames are needed (this session: " << result->session_s << " s)";
    }
    result->warnings.push_back(why.str());
  }
  const double frames_min = std::min({result->error_model.effective_frames.x(), result->error_model.effective_frames.y(),
                                      result->error_model.effective_frames.z()});
  if (frames_min < 2.0) {
    result->warnings.push_back("the session is worth fewer than 2 independent frames on an axis: its sigma is a rough bound");
  }
}

// 2-3. The two-level solve, rejecting frames until none is; sets status and reason.
struct JointSolution {
  Mat3 R_deck_from_sensor = Mat3::Identity();
  Mat3 covariance_sensor = Mat3::Zero();
  std::vector<FrameSample> samples;
  Vec3 q = Vec3::Zero();
};

std::optional<JointSolution> SolveJoint(const std::vector<CalibrationFrame>& frames, const Mat3& R_deck_from_dp,
                                        const CalibrationConfig& config, std::vector<bool>* accepted,
                                        CalibrationResult* result) {
  for (int pass = 0; pass < 5; ++pass) {
    JointSolution joint;
    joint.samples = Samples(frames, *accepted, R_deck_from_dp);
    const int used_frames = static_cast<int>(joint.samples.size());
    if (used_frames < config.min_frames) {
      result->status = CalibrationStatus::kTooFewFrames;
      result->reason = std::to_string(used_frames) + " frames accepted, " + std::to_string(config.min_frames) + " needed";
      return std::nullopt;
    }
    joint.covariance_sensor = WeightedMeanRotation(&joint.samples, &joint.R_deck_from_sensor, &joint.q);
    if (!joint.covariance_sensor.allFinite()) {
      result->status = CalibrationStatus::kSolveFailed;
      result->reason = "joint solve: the frames' information is singular";
      return std::nullopt;
    }
    if (!RejectOutlyingFrames(joint.samples, config, accepted, result)) {
      result->status = CalibrationStatus::kOk;
      return joint;
    }
  }
  result->status = CalibrationStatus::kSolveFailed;
  result->reason = "frames kept deviating from the joint estimate";
  return std::nullopt;
}

// 3. The scatter of the per-frame angles about their mean offset from the joint estimate.
void FrameScatter(CalibrationResult* result) {
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
  for (const CalibrationFrameReport& report : result->frames) {
    if (!report.accepted) continue;
    const Vec3 offset = AngleDifference(report.angles, result->angles);
    sum += offset;
    sum2 += offset.cwiseProduct(offset);
  }
  const double n = result->frames_used;
  const Vec3 mean = sum / n;
  Vec3 variance = Vec3::Zero();
  if (n > 1) variance = ((sum2 - n * mean.cwiseProduct(mean)) / (n - 1)).cwiseMax(0.0);
  result->mean_frame_offset_arcsec = ToArcsec(mean);
  result->std_arcsec = ToArcsec(variance.cwiseSqrt());
}

}  // namespace

CalibrationResult CalibrateInstallation(const std::vector<CalibrationFrame>& frames, const Mat3& R_dp_from_deck,
                                        const CalibrationConfig& config) {
  CalibrationResult result;
  const ConfigIssues issues = config.Validate();
  if (!issues.empty()) {
    result.status = CalibrationStatus::kInvalidConfig;
    result.reason = DescribeIssue(issues.front());
    return result;
  }
  const Mat3 R_deck_from_dp = R_dp_from_deck.transpose();
  std::vector<bool> accepted = ScreenFrames(frames, R_deck_from_dp, config, &result);
  const std::optional<JointSolution> joint = SolveJoint(frames, R_deck_from_dp, config, &accepted, &result);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    result.frames[k].accepted = accepted[k];
    if (accepted[k]) result.frames[k].reason = "ok";
    accepted[k] ? ++result.frames_used : ++result.frames_rejected;
  }
  if (!joint) return result;

  result.reason = "ok";
  result.R_deck_from_sensor = joint->R_deck_from_sensor;
  result.angles = InstallationFromMatrix(result.R_deck_from_sensor);
  Vec3 variance_of_mean = Vec3::Zero();
  result.error_model = ErrorModel(joint->samples, &variance_of_mean);
  result.covariance_sensor = ScaleAxes(joint->covariance_sensor, variance_of_mean);
  result.sigma_arcsec = ToArcsec(InstallationAngleSigmas(result.R_deck_from_sensor, result.covariance_sensor));
  // A rotation about sensor Y (image up) moves the boresight sideways (azimuth), about Z
  // (image right) up and down (elevation); roll is X.
  const Vec3& n_eff = result.error_model.effective_frames;
  result.effective_frames = {n_eff.y(), n_eff.z(), n_eff.x()};
  double residual2 = 0.0;
  for (const FrameSample& f : joint->samples) {
    result.stars_used += static_cast<int>(frames[f.index].stars.size());
    residual2 += frames[f.index].residual_rms_arcsec * frames[f.index].residual_rms_arcsec;
  }
  result.residual_rms_arcsec = std::sqrt(residual2 / static_cast<double>(joint->samples.size()));
  result.session_s = SecondsBetween(joint->samples.front().unix_ns, joint->samples.back().unix_ns);
  FrameScatter(&result);
  TargetWarnings(config, &result);
  return result;
}

std::string InstallationCalibration::Check() const {
  if (!IsRotation(R_deck_from_sensor, 1e-9)) return "matrix is not a rotation (orthonormal, det +1) to 1e-9";
  const Mat3 from_angles = DeckFromSensor(angles);
  const double difference_arcsec = RotationAngleBetween(from_angles, R_deck_from_sensor) / kArcsecToRad;
  if (difference_arcsec > 0.01) {
    std::ostringstream why;
    why.precision(4);
    why << "angles disagree with the matrix by " << difference_arcsec << "\" (allowed 0.01\")";
    return why.str();
  }
  return "";
}

CalibrationChange CompareCalibrations(const InstallationCalibration& active, const InstallationCalibration& next) {
  CalibrationChange change;
  change.rotation_arcsec = RotationAngleBetween(active.R_deck_from_sensor, next.R_deck_from_sensor) * kRadToArcsec;
  change.angles_arcsec.azimuth = WrapPi(next.angles.azimuth_rad - active.angles.azimuth_rad) * kRadToArcsec;
  change.angles_arcsec.elevation = WrapPi(next.angles.elevation_rad - active.angles.elevation_rad) * kRadToArcsec;
  change.angles_arcsec.roll = WrapPi(next.angles.roll_rad - active.angles.roll_rad) * kRadToArcsec;
  return change;
}

InstallationCalibration MakeCalibration(SensorId sensor, const CalibrationResult& result, const DockReference& reference,
                                        RefractionModel refraction_model) {
  InstallationCalibration calibration;
  calibration.sensor = sensor;
  calibration.R_deck_from_sensor = result.R_deck_from_sensor;
  calibration.angles = result.angles;
  calibration.std_arcsec = result.std_arcsec;
  calibration.sigma_arcsec = result.sigma_arcsec;
  calibration.covariance_sensor = result.covariance_sensor;
  calibration.frames_used = result.frames_used;
  calibration.frames_rejected = result.frames_rejected;
  calibration.stars_used = result.stars_used;
  calibration.effective_frames = result.effective_frames;
  calibration.reference_attitude = reference.attitude;
  calibration.reference_sigma_heading_arcsec = reference.sigma_heading_arcsec;
  calibration.reference_sigma_level_arcsec = reference.sigma_level_arcsec;
  calibration.refraction_model = refraction_model;
  bool first = true;
  for (const CalibrationFrameReport& report : result.frames) {
    if (!report.accepted) continue;
    if (first || UnixNsFromUtc(report.utc) < UnixNsFromUtc(calibration.first_utc)) calibration.first_utc = report.utc;
    if (first || UnixNsFromUtc(report.utc) > UnixNsFromUtc(calibration.last_utc)) calibration.last_utc = report.utc;
    first = false;
  }
  return calibration;
}

}  // namespace astrodeck
