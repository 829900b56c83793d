// Sensor attitude from identified stars: Wahba's problem, solved by QUEST (Shuster & Oh
// 1981) with the q-method (Davenport) and the SVD method (Markley 1988) as cross-checks;
// per-star residuals, iterative outlier rejection and the Shuster attitude covariance.
//
// THE REFERENCE FRAME ("ref"). The solver is frame-agnostic: it returns the rotation from
// the sensor frame to whatever frame the reference vectors are given in. Its callers:
//   - the per-frame pipeline feeds DP vectors (refraction-corrected apparent places), so
//     R_ref_from_sensor is R_dp_from_sensor (pipeline.hpp);
//   - identification feeds ICRS catalog directions, so it is R_icrs_from_sensor;
//   - dock calibration feeds deck vectors, so it is R_deck_from_sensor (calibration.hpp).
//
// MEASUREMENT MODEL (source paper eq. 16)
//
//   w_i = R_sensor_from_ref * v_i + noise,   i = 1..N
//
//   w_i  unit observation vector of star i in the SENSOR frame (camera model)
//   v_i  unit reference vector of the same star in the reference frame
//   the noise is perpendicular to w_i with standard deviation sigma_i per axis (radians),
//   i.e. covariance sigma_i^2 (I - w_i w_i^T): the QUEST measurement model.
//
//   Wahba's loss, minimised over rotations:  L(R) = 1/2 sum_i a_i |w_i - R v_i|^2, with
//   a_i = 1 / sigma_i^2 (1/rad^2). The solvers normalise the weights to sum 1 internally;
//   AttitudeDiagnostics::loss is reported with the unnormalised a_i, so for correct sigmas
//   2 * loss is chi-square distributed with 2N - 3 degrees of freedom.
//
// ANISOTROPIC STARS (motion-blur trails). A trail's centroid is much worse along the trail
// than across it, and at sea every trail of a frame runs about the same way: one isotropic
// sigma per star then puts the error on the wrong attitude axes (measured 1.3-1.9x too small
// on one cross axis and too large on the other). A star may therefore give a unit tangent
// direction u_i (along_sensor, perpendicular to w_i) with its own sigma_along_i >= sigma_i:
//   covariance  sigma_i^2 c_i c_i^T + sigma_along_i^2 u_i u_i^T,   c_i = w_i x u_i,
//   weight      W_i = c_i c_i^T / sigma_i^2 + u_i u_i^T / sigma_along_i^2,
//   loss        1/2 sum_i r_i^T W_i r_i,  r_i = w_i - R v_i,
//   information u_i u_i^T / sigma_i^2 + c_i c_i^T / sigma_along_i^2 (a rotation about c_i
//               moves the star along u_i, so the along-trail sigma limits that axis).
// EstimateAttitude and SolveWeighted start from the Wahba solution (weights
// 1 / (sigma_i sigma_along_i)) and minimise this loss by Gauss-Newton on the rotation (two
// or three steps: the start is within a fraction of the sigmas). Stars without along_sensor
// are isotropic and give exactly the Wahba solution and loss above.
//
// RETURNED ATTITUDE (frame names are the convention)
//
//   R_sensor_from_ref  maps reference components to sensor components: w = R_sensor_from_ref v.
//   R_ref_from_sensor  its transpose: v = R_ref_from_sensor * w. The first column is the
//                      boresight in the reference frame (with DP: SensorPointingFromMatrix()
//                      gives azimuth/elevation/roll).
//   q_ref_from_sensor  Hamilton quaternion (Eigen), q_ref_from_sensor.toRotationMatrix() ==
//                      R_ref_from_sensor; sign chosen with w >= 0. Its (w, x, y, z) components
//                      equal Shuster's (q4, q1, q2, q3) for his attitude matrix A =
//                      R_sensor_from_ref (Shuster's quaternions follow the JPL convention).
//
// COVARIANCE (Shuster)
//
//   P = [ sum_i sigma_i^-2 (I - w_i w_i^T) ]^-1 over the used stars, rad^2, with the
//   observation vectors w_i in the SENSOR frame (an anisotropic star adds its information
//   above instead). P is the covariance of the small-angle
//   error d in the sensor frame, defined by
//       R_ref_from_sensor_true = R_ref_from_sensor_est * (I + [d]x)
//   (the convention of idl/sensor.idl SensorAttitude.covariance_sensor). d.x() is roll
//   about the boresight (sensor X); d.y(), d.z() are the cross-boresight errors.
//
// STATUSES
//
//   Programmer errors (non-finite or non-unit vectors, sigma <= 0, an invalid config) are
//   asserted. Data failures return a status; an estimate is present only for kOk and
//   kHighResidual (never a sentinel attitude).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "astrodeck/core/config.hpp"
#include "astrodeck/core/frames.hpp"

namespace astrodeck {

// One identified star: observation, reference and the direction's 1 sigma per axis.
struct AttitudeStar {
  std::uint32_t id = 0;   // e.g. the Hipparcos number; reported back in the diagnostics
  Vec3 w_sensor = Vec3::UnitX();  // unit observation vector, sensor frame
  Vec3 v_ref = Vec3::UnitX();     // unit reference vector, reference frame (see the top)
  double sigma_rad = 0.0;         // > 0; weight a_i = 1 / sigma_rad^2 (across the trail)
  // Optional (ANISOTROPIC STARS above): unit, perpendicular to w_sensor, and the 1 sigma
  // along it (>= sigma_rad). Zero: isotropic.
  Vec3 along_sensor = Vec3::Zero();
  double sigma_along_rad = 0.0;
  bool anisotropic() const { return sigma_along_rad > 0.0 && !along_sensor.isZero(); }
};

struct AttitudeInput {
  std::vector<AttitudeStar> stars;
};

enum class WahbaMethod {
  kQuest,    // Shuster & Oh: Newton on the characteristic equation, sequential rotations
  kQMethod,  // Davenport: largest eigenvector of the 4x4 K matrix (SelfAdjointEigenSolver)
  kSvd,      // Markley: SVD of the attitude profile matrix B
};
const char* WahbaMethodName(WahbaMethod method);

struct AttitudeConfig {
  WahbaMethod method = WahbaMethod::kQuest;
  // Fewer stars than this: kTooFewStars. Rejection never goes below it. >= 2.
  int min_stars = 3;
  // Outlier test: a used star with residual > outlier_k_sigma * its own sigma_rad (for an
  // anisotropic star, sqrt(r^T W r) > outlier_k_sigma) is an outlier. The worst one (largest residual / sigma) is rejected and the attitude solved
  // again, while at least min_stars would remain.
  bool reject_outliers = true;
  double outlier_k_sigma = 5.0;
  // QUEST Newton iterations on the characteristic equation, per solve.
  int max_newton_iterations = 20;
  // Degenerate geometry: smallest / largest eigenvalue of the information matrix
  // sum sigma_i^-2 (I - w_i w_i^T) below this. Two stars rho apart give rho^2 / 4: the
  // default 1e-10 is rho ~ 4 arcsec. Collinear or identical directions give ~0.
  double degenerate_information_ratio = 1e-10;
  ConfigIssues Validate() const;
};

enum class AttitudeStatus {
  kOk,
  kTooFewStars,          // fewer input stars than min_stars (or than 2)
  kDegenerateGeometry,   // used directions (nearly) collinear: the covariance is singular
  kNoConvergence,        // QUEST Newton iteration did not converge
  kHighResidual,         // a used star is still above outlier_k_sigma: rejection disabled
                         // or stopped at min_stars. Estimate present but not trustworthy.
};
// Short machine-friendly reason, e.g. "too_few_stars".
const char* AttitudeStatusReason(AttitudeStatus status);

struct AttitudeEstimate {
  Mat3 R_sensor_from_ref = Mat3::Identity();
  Mat3 R_ref_from_sensor = Mat3::Identity();
  Quat q_ref_from_sensor = Quat::Identity();
  // Shuster covariance of d (see the header comment), rad^2, sensor frame.
  Mat3 covariance_sensor = Mat3::Zero();
  // Cross-boresight 1 sigma, RMS of the two cross axes: sqrt((P_yy + P_zz) / 2), arcsec.
  // This is the expected per-axis error of the boresight direction ("each cross axis").
  double sigma_cross_arcsec = 0.0;
  // Worst cross-boresight direction: sqrt of the larger eigenvalue of the YZ block, arcsec.
  double sigma_cross_max_arcsec = 0.0;
  // Roll about the boresight (sensor X), marginal 1 sigma: sqrt(P_xx), arcsec.
  double sigma_roll_arcsec = 0.0;
};

struct StarResidual {
  std::uint32_t id = 0;
  // Angle between w_i and R_sensor_from_ref * v_i with the final attitude, arcsec.
  double residual_arcsec = 0.0;
  double normalized = 0.0;  // residual / sigma_i; sqrt(r^T W r) for an anisotropic star
  bool rejected = false;
};

struct AttitudeDiagnostics {
  int stars_input = 0;
  int stars_used = 0;
  int stars_rejected = 0;
  std::vector<std::uint32_t> rejected_ids;  // in rejection order
  // One entry per input star, in input order (empty when no attitude was solved).
  std::vector<StarResidual> residuals;
  double residual_rms_arcsec = 0.0;  // RMS residual over the used stars
  // Wahba loss 1/2 sum a_i |w_i - R v_i|^2 over the used stars, a_i = sigma_i^-2.
  double loss = 0.0;
  double lambda_max = 0.0;        // largest eigenvalue of K, normalised weights (<= 1)
  int newton_iterations = 0;      // QUEST, last solve
  int solves = 0;                 // Wahba solutions computed (1 + rejections)
  int sequential_rotation_axis = -1;  // QUEST, last solve: -1 none, else 0/1/2 = X/Y/Z
};

struct AttitudeResult {
  AttitudeStatus status = AttitudeStatus::kTooFewStars;
  std::optional<AttitudeEstimate> estimate;  // kOk and kHighResidual only
  AttitudeDiagnostics diagnostics;
  bool ok() const { return status == AttitudeStatus::kOk; }
};

// The whole step: geometry check, solve, residuals, outlier rejection, covariance.
// `config` must be valid (asserted).
AttitudeResult EstimateAttitude(const AttitudeInput& input, const AttitudeConfig& config = {});

// Sets the covariance and the sigmas derived from it (sigma_cross, sigma_cross_max,
// sigma_roll, as described on AttitudeEstimate).
void SetCovariance(const Mat3& covariance_sensor, AttitudeEstimate* estimate);

// The variance factor the residuals support: chi2 / dof with chi2 = 2 * loss over the used
// stars and dof = 2 N - 3, shrunk toward 1 by a prior worth `prior_dof` degrees of freedom:
// (prior_dof + chi2) / (prior_dof + dof). 1 when nothing was solved.
double ChiSquarePerDof(const AttitudeResult& result, double prior_dof);

// --- Wahba solvers on their own (all stars used, no rejection, no covariance) -------------

struct WahbaSolution {
  bool converged = false;          // false only for QUEST Newton failure
  Mat3 R_sensor_from_ref = Mat3::Identity();
  Quat q_ref_from_sensor = Quat::Identity();  // w >= 0
  double lambda_max = 0.0;         // normalised weights
  int newton_iterations = 0;       // QUEST only
  int sequential_rotation_axis = -1;  // QUEST only: -1 none, else 0/1/2
};

// Solve Wahba's problem for the given stars (at least 2, not collinear: the caller checks;
// degenerate input gives an arbitrary but finite rotation or converged = false).
WahbaSolution SolveWahba(const std::vector<AttitudeStar>& stars, WahbaMethod method,
                         int max_newton_iterations = 20);

// Wahba's solution refined to the anisotropic loss (ANISOTROPIC STARS above); the plain
// Wahba solution when every star is isotropic. Same preconditions as SolveWahba.
WahbaSolution SolveWeighted(const std::vector<AttitudeStar>& stars, WahbaMethod method,
                            int max_newton_iterations = 20);

// One star's r^T W r against R_sensor_from_ref (the isotropic a |r|^2, or the anisotropic
// form above): its share of chi-square, 2 x its loss.
double StarChiSquare(const AttitudeStar& star, const Mat3& R_sensor_from_ref);

// One star's information about the rotation error d, 1/rad^2, in the axes of w_sensor:
// sigma^-2 (I - w w^T), or the anisotropic form above.
Mat3 StarInformation(const AttitudeStar& star);

// Shuster information matrix F = sum_i StarInformation(star_i), 1/rad^2, sensor frame;
// the covariance is F^-1. F is singular for collinear directions.
Mat3 ShusterInformationMatrix(const std::vector<AttitudeStar>& stars);

}  // namespace astrodeck
