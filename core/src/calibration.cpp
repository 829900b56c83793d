#include "astrodeck/core/calibration.hpp"

#include <cmath>
#include <sstream>

#include "validation.hpp"

namespace astrodeck {
namespace {

Mat3 SmallRotation(const Vec3& d) {
  const double angle = d.norm();
  if (angle == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, d / angle).toRotationMatrix();
}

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
  for (const ObservedStar& star : solution.stars) {
    if (!star.rejected) frame.stars.push_back({star.hip, star.w_sensor, star.v_dp, star.sigma_rad});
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
  AppendIssues(issues, attitude.Validate(), "attitude");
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
  const InstallationAngles base = InstallationFromMatrix(R_deck_from_sensor);
  constexpr double kStep = 1e-6;  // rad: small against the angles, large against rounding
  Mat3 J;
  for (int k = 0; k < 3; ++k) {
    Vec3 d = Vec3::Zero();
    d[k] = kStep;
    const InstallationAngles plus = InstallationFromMatrix(R_deck_from_sensor * SmallRotation(d));
    const InstallationAngles minus = InstallationFromMatrix(R_deck_from_sensor * SmallRotation(-d));
    J.col(k) = (AngleDifference(plus, base) - AngleDifference(minus, base)) / (2 * kStep);
  }
  const Mat3 S = J * covariance_sensor * J.transpose();
  return Vec3(std::sqrt(std::max(S(0, 0), 0.0)), std::sqrt(std::max(S(1, 1), 0.0)), std::sqrt(std::max(S(2, 2), 0.0)));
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

// The stars of the accepted frames with their references in the deck frame. EstimateAttitude's
// reference frame is then the deck frame: its R_ref_from_sensor is R_deck_from_sensor.
AttitudeInput DeckFrameInput(const std::vector<CalibrationFrame>& frames, const std::vector<bool>& accepted,
                             const Mat3& R_deck_from_dp, int* used_frames) {
  AttitudeInput input;
  *used_frames = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (!accepted[k]) continue;
    ++*used_frames;
    for (const AttitudeStar& star : frames[k].stars) {
      input.stars.push_back({star.id, star.w_sensor, R_deck_from_dp * star.v_ref, star.sigma_rad});
    }
  }
  return input;
}

// Each solved frame's rotation from the joint estimate; accepted frames beyond
// max_frame_deviation_arcsec are rejected. Returns whether any was.
bool RejectDeviatingFrames(const std::vector<CalibrationFrame>& frames, const Mat3& R_deck_from_dp,
                           const Mat3& R_deck_from_sensor, const CalibrationConfig& config, std::vector<bool>* accepted,
                           CalibrationResult* result) {
  bool rejected_any = false;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (!frames[k].solved) continue;
    const Mat3 R_k = R_deck_from_dp * frames[k].R_dp_from_sensor;
    result->frames[k].deviation_arcsec = RotationAngleBetween(R_k, R_deck_from_sensor) / kArcsecToRad;
    if ((*accepted)[k] && result->frames[k].deviation_arcsec > config.max_frame_deviation_arcsec) {
      (*accepted)[k] = false;
      rejected_any = true;
      std::ostringstream why;
      why.precision(3);
      why << "deviates " << result->frames[k].deviation_arcsec << "\" from the joint estimate (> "
          << config.max_frame_deviation_arcsec << "\")";
      result->frames[k].reason = why.str();
    }
  }
  return rejected_any;
}

// 2. The joint solve; frames far from it are rejected and the solve repeated (at most
// twice). Sets result->status (and reason when not ok).
AttitudeResult SolveJoint(const std::vector<CalibrationFrame>& frames, const Mat3& R_deck_from_dp,
                          const CalibrationConfig& config, std::vector<bool>* accepted, CalibrationResult* result) {
  AttitudeResult joint;
  for (int pass = 0; pass < 3; ++pass) {
    int used_frames = 0;
    const AttitudeInput input = DeckFrameInput(frames, *accepted, R_deck_from_dp, &used_frames);
    if (used_frames < config.min_frames) {
      result->status = CalibrationStatus::kTooFewFrames;
      result->reason = std::to_string(used_frames) + " frames accepted, " + std::to_string(config.min_frames) + " needed";
      break;
    }
    joint = EstimateAttitude(input, config.attitude);
    if (!joint.ok()) {
      result->status = CalibrationStatus::kSolveFailed;
      result->reason = std::string("joint solve: ") + AttitudeStatusReason(joint.status);
      break;
    }
    const bool rejected_any =
        RejectDeviatingFrames(frames, R_deck_from_dp, joint.estimate->R_ref_from_sensor, config, accepted, result);
    result->status = CalibrationStatus::kOk;
    if (!rejected_any) break;
    result->status = CalibrationStatus::kSolveFailed;  // until a pass without rejections
    result->reason = "frames kept deviating from the joint estimate";
  }
  return joint;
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
  const AttitudeResult joint = SolveJoint(frames, R_deck_from_dp, config, &accepted, &result);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    result.frames[k].accepted = accepted[k];
    if (accepted[k]) result.frames[k].reason = "ok";
    accepted[k] ? ++result.frames_used : ++result.frames_rejected;
  }
  if (result.status != CalibrationStatus::kOk) return result;

  result.reason = "ok";
  result.R_deck_from_sensor = joint.estimate->R_ref_from_sensor;
  result.angles = InstallationFromMatrix(result.R_deck_from_sensor);
  result.covariance_sensor = joint.estimate->covariance_sensor;
  result.sigma_arcsec = ToArcsec(InstallationAngleSigmas(result.R_deck_from_sensor, result.covariance_sensor));
  result.stars_used = joint.diagnostics.stars_used;
  result.stars_rejected = joint.diagnostics.stars_rejected;
  result.residual_rms_arcsec = joint.diagnostics.residual_rms_arcsec;
  FrameScatter(&result);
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

InstallationCalibration MakeCalibration(SensorId sensor, const CalibrationResult& result,
                                        const ShipAttitudeAngles& reference, RefractionModel refraction_model) {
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
  calibration.reference_attitude = reference;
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
