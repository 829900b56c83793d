// Dock calibration of one sensor's installation matrix R_deck_from_sensor.
//
// In dock the ship attitude is known: the theodolite gives the true heading K0 and the level
// the pitch psi0 and roll theta0, so R_dp_from_deck = DpFromDeck(K0, psi0, theta0) (eq. 3).
// Each accepted frame k gives, from its own stars, the sensor attitude R_dp_from_sensor_k
// with its Shuster covariance P_k (sensor axes, pipeline.hpp), hence a per-frame
// installation R_k = R_dp_from_deck^T R_dp_from_sensor_k (paper eq. 17).
//
// TWO LEVELS. A frame's error has two parts: the star noise, seen in its residuals and in
// P_k, and a rotation common to all its stars (the sensor moving in its mount, image motion)
// that no residual shows and that frames close in time share. So:
//   1. stars are judged only against their own frame's solution (the pipeline's outlier
//      rejection); this calibration never rejects single stars;
//   2. the installation R is the weighted mean rotation of the R_k:
//        e_k = log(R^T R_k) (sensor axes),  R <- R exp([sum W_k]^-1 sum W_k e_k),
//        W_k = (P_k + Q)^-1, iterated to convergence,
//      with Q = diag(q) the frame-level variance per sensor axis, estimated from the scatter:
//      q_a = max(0, s_a^2 - mean_k P_k,aa), s_a the robust (MAD) spread of e_k,a;
//   3. a frame is rejected when its e_k is more than frame_outlier_k_sigma robust spreads
//      from the median on any axis, or more than max_frame_deviation_arcsec (a gross error:
//      a wrong identification) from the estimate; then steps 2-3 are repeated.
//
// SIGMAS, WITH FRAMES CORRELATED IN TIME. The frame-level part is modelled per axis as a
// first-order Gauss-Markov (AR(1)) sequence: its lag-1 correlation phi = gamma_1 / q_a
// (gamma_1 the lag-1 autocovariance of e_k,a in time order), averaged over the axes where the
// frame-level part exceeds the star part (one process: the mount settles as one) and
// corrected for its small-sample bias (+ (1 + 3 phi) / N). The variance of the mean of N
// frames of such a sequence is q_a f, exactly
//   f = (1/N) [ (1 + phi) / (1 - phi) - 2 phi (1 - phi^N) / (N (1 - phi)^2) ]
// (-> tau / N, tau = (1 + phi) / (1 - phi), for sessions many correlation times long), so the
// session is worth n = 1 / f independent frames. q_a is the scatter about the session's mean
// minus the star part, divided by (1 - f) (that scatter is low by it). Then
//   var_a = mean_k P_k,aa / N + q_a f nu / (nu - 2),   nu = n - 1
// white star noise averages over all N frames, the frame-level part only over n; and since
// q_a is itself estimated from n independent frames, the error normalised by the plug-in
// sigma has Student-t tails with nu degrees of freedom: the reported sigma is that of the
// predictive distribution (nu floored at 2.5). effective_frames_a = (mean P_aa + q_a) /
// (mean P_aa / N + q_a f) is how many independent frames the session is worth on that axis.
// The covariance (sensor axes, rad^2) is [sum W_k]^-1 with each axis scaled to var_a; without
// a frame-level error it is the joint Shuster covariance of all the stars. A session worth
// fewer than 2 independent frames on an axis gets a warning: its sigma is a rough bound. The
// angle sigmas follow by linearisation (below).
//
// Per frame, R_k's Euler angles give statistics only (the paper's Tables 2 and 3): their
// scatter is reported as a standard deviation of the per-frame angles. The estimate itself
// never comes from averaging Euler angles.
//
// Frames are rejected before the solve when their pipeline solution failed, or when they
// have fewer than min_stars_per_frame used stars or an RMS residual above
// max_frame_residual_arcsec.
//
// SIGMAS OF THE ANGLES. The covariance P (rad^2) is of the small rotation d in the sensor
// frame, R_deck_from_sensor_true = R_deck_from_sensor_est * exp([d]x). The 1-sigma of the
// angles (azimuth, elevation, roll) follows by linearisation: S = J P J^T with J the
// numerical Jacobian of InstallationFromMatrix at the estimate. sigma_azimuth is of the
// azimuth angle itself; times cos(elevation) it is the boresight's horizontal error. The dock
// reference's own error (theodolite, level) is not included: it is common to every frame.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "astrodeck/core/attitude.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/time.hpp"

namespace astrodeck {

// Per-angle values in arcsec.
struct AngleTripleArcsec {
  double azimuth = 0.0;
  double elevation = 0.0;
  double roll = 0.0;
};

struct CalibrationConfig {
  int min_frames = 3;
  int min_stars_per_frame = 5;
  double max_frame_residual_arcsec = 10.0;
  // Gross errors only (a wrong identification moves a frame by degrees): the mount motion of
  // a real dock moves frames by a minute of roll.
  double max_frame_deviation_arcsec = 600.0;
  // Frames further than this many robust spreads from the median, on any axis, are rejected.
  double frame_outlier_k_sigma = 5.0;
  // The accuracy wanted; a larger sigma prints a warning with the session length needed.
  AngleTripleArcsec target_sigma_arcsec{1.0, 1.0, 5.0};
  ConfigIssues Validate() const;
};

// One frame's contribution: its pipeline result reduced to what calibration needs.
struct CalibrationFrame {
  std::string label;   // e.g. the image file, for the table
  UtcTime utc;
  bool solved = false;  // the frame's own attitude solution was ok
  std::string reason;   // the pipeline's reason when not solved
  Mat3 R_dp_from_sensor = Mat3::Identity();  // when solved
  double residual_rms_arcsec = 0.0;
  Mat3 covariance_sensor = Mat3::Zero();  // of the frame's attitude, rad^2 (attitude.hpp)
  std::vector<AttitudeStar> stars;  // used stars: w_sensor, and v_ref = the star's v_dp
};

// A frame's pipeline result as calibration input: its attitude and the stars the attitude
// used (those rejected as outliers are left out). `reason` is "status: reason".
CalibrationFrame CalibrationFrameFrom(const FrameSolution& solution, const std::string& label, const UtcTime& utc);

struct CalibrationFrameReport {
  std::string label;
  UtcTime utc;
  bool accepted = false;
  std::string reason;  // "ok" or why rejected
  int stars = 0;
  double residual_rms_arcsec = 0.0;
  InstallationAngles angles;  // per-frame installation (when solved)
  double deviation_arcsec = 0.0;  // rotation angle from the joint estimate
};

// Per sensor axis (roll about the boresight X, cross Y, cross Z), see TWO LEVELS and SIGMAS.
struct FrameErrorModel {
  Vec3 star_variance = Vec3::Zero();        // mean_k P_k,aa, rad^2
  Vec3 frame_variance = Vec3::Zero();       // q_a (scatter minus star part, unbiased), rad^2
  Vec3 lag1_correlation = Vec3::Zero();     // phi, bias-corrected
  Vec3 effective_frames = Vec3::Zero();     // (mean P_aa + q_a) / (mean P_aa / N + q_a f)
  double predictive_factor = 1.0;           // nu / (nu - 2), on the frame-level variance
};

enum class CalibrationStatus {
  kOk,
  kTooFewFrames,  // fewer than min_frames accepted
  kSolveFailed,   // the joint Wahba solution failed (see reason)
  kInvalidConfig,
};
const char* CalibrationStatusName(CalibrationStatus status);

struct CalibrationResult {
  CalibrationStatus status = CalibrationStatus::kTooFewFrames;
  std::string reason;
  Mat3 R_deck_from_sensor = Mat3::Identity();
  InstallationAngles angles;
  Mat3 covariance_sensor = Mat3::Zero();  // rad^2, of d (see SIGMAS)
  AngleTripleArcsec sigma_arcsec;  // uncertainty of the estimate
  AngleTripleArcsec std_arcsec;    // scatter of the per-frame angles
  // Mean of (per-frame angle - joint angle): a check that the frames agree with the joint
  // estimate (a diagnostic, not the estimate).
  AngleTripleArcsec mean_frame_offset_arcsec;
  int frames_used = 0;
  int frames_rejected = 0;
  int stars_used = 0;             // in the accepted frames
  double residual_rms_arcsec = 0.0;  // RMS star residual of the accepted frames (own solutions)
  FrameErrorModel error_model;
  // Effective independent frames per angle (azimuth, elevation, roll): of the sensor axes
  // that dominate each angle (Y, Z, roll X).
  AngleTripleArcsec effective_frames;
  double session_s = 0.0;             // first to last accepted frame
  std::vector<std::string> warnings;  // e.g. the session is too short for the target sigma
  std::vector<CalibrationFrameReport> frames;  // input order
  bool ok() const { return status == CalibrationStatus::kOk; }
};

CalibrationResult CalibrateInstallation(const std::vector<CalibrationFrame>& frames, const Mat3& R_dp_from_deck,
                                        const CalibrationConfig& config = {});

// estimate - reference per angle, arcsec: the azimuth difference times cos(elevation of the
// estimate) (the boresight's horizontal error), the elevation difference, the roll
// difference (azimuth and roll wrapped to (-180, 180] deg first).
AngleTripleArcsec InstallationDifferenceArcsec(const InstallationAngles& estimate, const InstallationAngles& reference);

// Sigmas of (azimuth, elevation, roll), radians, for a covariance of d about R_deck_from_sensor.
Vec3 InstallationAngleSigmas(const Mat3& R_deck_from_sensor, const Mat3& covariance_sensor);

// A calibration as stored and exchanged (calibration file, DDS). R_deck_from_sensor is the
// authority; the angles restate it.
struct InstallationCalibration {
  SensorId sensor = SensorId::kA1;
  Mat3 R_deck_from_sensor = Mat3::Identity();
  InstallationAngles angles;
  AngleTripleArcsec std_arcsec;
  AngleTripleArcsec sigma_arcsec;
  Mat3 covariance_sensor = Mat3::Zero();
  int frames_used = 0;
  int frames_rejected = 0;
  int stars_used = 0;
  AngleTripleArcsec effective_frames;  // CalibrationResult::effective_frames
  ShipAttitudeAngles reference_attitude;  // the dock reference used
  // 1 sigma of that reference (theodolite heading; level pitch and roll), arcsec; 0: not
  // given. Common to every head calibrated against it; not in covariance_sensor, which is
  // statistical only. Fusion adds it (fusion.hpp).
  double reference_sigma_heading_arcsec = 0.0;
  double reference_sigma_level_arcsec = 0.0;
  RefractionModel refraction_model = RefractionModel::kErfa;
  UtcTime first_utc;
  UtcTime last_utc;
  // Empty when consistent; else what is wrong (not a rotation, angles disagree with the matrix).
  std::string Check() const;
};

// How far a new calibration moved from the one in use: the angle of the rotation between the
// two R_deck_from_sensor, and each installation angle's change (next - active, wrapped), arcsec.
// A re-calibration in the same dock agrees to its sigmas; arcminutes mean a moved mount or a
// wrong reference, which an operator must look at before the new one is used.
struct CalibrationChange {
  double rotation_arcsec = 0.0;
  AngleTripleArcsec angles_arcsec;
};
CalibrationChange CompareCalibrations(const InstallationCalibration& active, const InstallationCalibration& next);

// The dock reference a calibration is solved against: the theodolite heading and the level's
// pitch and roll, with their 1 sigma (0: not given).
struct DockReference {
  DockReference() = default;
  DockReference(const ShipAttitudeAngles& attitude_in) : attitude(attitude_in) {}  // NOLINT: sigmas unknown
  ShipAttitudeAngles attitude;
  double sigma_heading_arcsec = 0.0;
  double sigma_level_arcsec = 0.0;
};

InstallationCalibration MakeCalibration(SensorId sensor, const CalibrationResult& result, const DockReference& reference,
                                        RefractionModel refraction_model);

}  // namespace astrodeck
