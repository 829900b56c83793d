// Dock calibration of one sensor's installation matrix R_deck_from_sensor.
//
// In dock the ship attitude is known: the theodolite gives the true heading K0 and the level
// the pitch psi0 and roll theta0, so R_dp_from_deck = DpFromDeck(K0, psi0, theta0) (eq. 3).
// Each identified star of each accepted frame gives an observation w_sensor and a reference
// v_dp (refraction-corrected apparent place, DP); its reference in the deck frame is
// v_deck = R_dp_from_deck^T v_dp. One Wahba problem over all stars of all accepted frames,
//     min sum_i a_i |w_i - R_sensor_from_deck v_deck_i|^2,
// solved by QUEST (attitude.hpp) with outlier rejection, gives R_deck_from_sensor and its
// Shuster covariance. Stars that are seen in many frames enter many times: the frames are
// independent exposures (centroid noise, seeing), so that is what the data says.
//
// Per frame, R_deck_from_sensor_k = R_dp_from_deck^T R_dp_from_sensor_k gives installation
// angles for statistics only (the paper's Tables 2 and 3): their scatter is reported as a
// standard deviation of the per-frame angles. The estimate itself never comes from averaging
// Euler angles.
//
// Frames are rejected when their pipeline solution failed, when they have fewer than
// min_stars_per_frame identified stars, an RMS residual above max_frame_residual_arcsec, or
// a per-frame installation more than max_frame_deviation_arcsec (rotation angle) from the
// joint estimate (then the joint estimate is solved again without them).
//
// SIGMAS. The covariance P (rad^2) is of the small rotation d in the sensor frame,
// R_deck_from_sensor_true = R_deck_from_sensor_est * exp([d]x). The 1-sigma of the angles
// (azimuth, elevation, roll) follows by linearisation: S = J P J^T with J the numerical
// Jacobian of InstallationFromMatrix at the estimate. sigma_azimuth is of the azimuth angle
// itself; times cos(elevation) it is the boresight's horizontal error.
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

struct CalibrationConfig {
  int min_frames = 3;
  int min_stars_per_frame = 5;
  double max_frame_residual_arcsec = 10.0;
  double max_frame_deviation_arcsec = 60.0;
  AttitudeConfig attitude;  // the joint solve (its outlier rejection works on single stars)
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
  std::vector<AttitudeStar> stars;  // used stars: w_sensor, and v_ref = the star's v_dp
};

// A frame's pipeline result as calibration input: its attitude and the stars the attitude
// used (those rejected as outliers are left out). `reason` is "status: reason".
CalibrationFrame CalibrationFrameFrom(const FrameSolution& solution, const std::string& label, const UtcTime& utc);

// Per-angle values in arcsec.
struct AngleTripleArcsec {
  double azimuth = 0.0;
  double elevation = 0.0;
  double roll = 0.0;
};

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
  int stars_used = 0;
  int stars_rejected = 0;
  double residual_rms_arcsec = 0.0;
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
  ShipAttitudeAngles reference_attitude;  // the dock reference used
  RefractionModel refraction_model = RefractionModel::kErfa;
  UtcTime first_utc;
  UtcTime last_utc;
  // Empty when consistent; else what is wrong (not a rotation, angles disagree with the matrix).
  std::string Check() const;
};

InstallationCalibration MakeCalibration(SensorId sensor, const CalibrationResult& result,
                                        const ShipAttitudeAngles& reference, RefractionModel refraction_model);

}  // namespace astrodeck
