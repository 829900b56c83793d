// Attitude from star vectors: QUEST against the q-method and SVD, near-180-degree rotations,
// the Shuster covariance against Monte Carlo errors, outlier rejection, statuses and the
// frame convention of the returned attitude.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "astrodeck/core/attitude.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/testing/rotation_matchers.hpp"

namespace astrodeck {
namespace {

using testing::DirectionNear;
using testing::QuaternionNear;
using testing::RotationNear;

constexpr double kDeg = kDegToRad;
constexpr double kArcsec = kArcsecToRad;

Quat RandomQuaternion(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Quat q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  return q;
}

Vec3 RandomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  return Vec3(normal(rng), normal(rng), normal(rng)).normalized();
}

// Directions inside a square field of `field_deg` x `field_deg` centred on the boresight
// (sensor X), as a pinhole camera sees them.
std::vector<Vec3> FieldDirections(std::mt19937_64& rng, int n, double field_deg) {
  const double half = std::tan(0.5 * field_deg * kDeg);
  std::uniform_real_distribution<double> uniform(-half, half);
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) out.push_back(Vec3(1.0, uniform(rng), uniform(rng)).normalized());
  return out;
}

// Exact stars: v_ref = R_ref_from_sensor w_sensor.
std::vector<AttitudeStar> ExactStars(const std::vector<Vec3>& w_sensor, const Mat3& R_ref_from_sensor,
                                     double sigma_rad) {
  std::vector<AttitudeStar> stars;
  for (std::size_t i = 0; i < w_sensor.size(); ++i) {
    stars.push_back({static_cast<std::uint32_t>(100 + i), w_sensor[i],
                     (R_ref_from_sensor * w_sensor[i]).normalized(), sigma_rad});
  }
  return stars;
}

// Perturbs a unit vector perpendicular to itself by sigma per axis (QUEST's noise model).
Vec3 Perturb(const Vec3& w, double sigma_rad, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, sigma_rad);
  const Vec3 e1 = w.unitOrthogonal();
  const Vec3 e2 = w.cross(e1);
  return (w + normal(rng) * e1 + normal(rng) * e2).normalized();
}

// Small-angle error d in the sensor frame: R_ref_from_sensor_true = R_est (I + [d]x).
Vec3 SensorFrameError(const Mat3& R_ref_from_sensor_est, const Mat3& R_ref_from_sensor_true) {
  const Eigen::AngleAxisd delta(Mat3(R_ref_from_sensor_est.transpose() * R_ref_from_sensor_true));
  return delta.angle() * delta.axis();
}

Mat3 RotationAbout(const Vec3& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
}

void ExpectAllMethodsRecover(const std::vector<AttitudeStar>& stars, const Mat3& R_ref_from_sensor,
                             double tolerance_arcsec) {
  for (WahbaMethod method : {WahbaMethod::kQuest, WahbaMethod::kQMethod, WahbaMethod::kSvd}) {
    SCOPED_TRACE(WahbaMethodName(method));
    const WahbaSolution solution = SolveWahba(stars, method);
    ASSERT_TRUE(solution.converged);
    EXPECT_THAT(Mat3(solution.R_sensor_from_ref.transpose()), RotationNear(R_ref_from_sensor, tolerance_arcsec));
    EXPECT_THAT(Mat3(solution.q_ref_from_sensor.toRotationMatrix()),
                RotationNear(R_ref_from_sensor, tolerance_arcsec));
    EXPECT_GE(solution.q_ref_from_sensor.w(), 0.0);
    EXPECT_NEAR(solution.lambda_max, 1.0, 1e-12);  // exact data: zero loss
  }
}

TEST(Quest, RecoversExactRandomAttitudesLikeQMethodAndSvd) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    SCOPED_TRACE(trial);
    const Mat3 R_ref_from_sensor = RandomQuaternion(rng).toRotationMatrix();
    // Realistic 8 deg field, and a wide spread (well conditioned in every axis).
    ExpectAllMethodsRecover(ExactStars(FieldDirections(rng, 10, 8.0), R_ref_from_sensor, 3 * kArcsec),
                            R_ref_from_sensor, 1e-5);
    std::vector<Vec3> wide;
    for (int i = 0; i < 6; ++i) wide.push_back(RandomUnitVector(rng));
    ExpectAllMethodsRecover(ExactStars(wide, R_ref_from_sensor, 3 * kArcsec), R_ref_from_sensor, 1e-5);
  }
}

TEST(Quest, RecoversRotationsNear180DegreesBySequentialRotation) {
  std::mt19937_64 rng(12);
  std::vector<Vec3> axes = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3(1, 1, 1), Vec3(0, 1, -1)};
  for (int i = 0; i < 40; ++i) axes.push_back(RandomUnitVector(rng));
  for (const Vec3& axis : axes) {
    for (double angle_deg : {179.0, 179.99, 179.9999, 180.0}) {
      SCOPED_TRACE(::testing::Message() << "axis " << axis.transpose() << " angle " << angle_deg);
      const Mat3 R_ref_from_sensor = RotationAbout(axis, angle_deg * kDeg);
      const std::vector<AttitudeStar> stars =
          ExactStars(FieldDirections(rng, 10, 8.0), R_ref_from_sensor, 3 * kArcsec);
      ExpectAllMethodsRecover(stars, R_ref_from_sensor, 1e-5);
      // The unrotated QUEST denominator vanishes here: the method must have rotated.
      EXPECT_GE(SolveWahba(stars, WahbaMethod::kQuest).sequential_rotation_axis, 0);
    }
  }
}

TEST(Quest, SmallRotationsNeedNoSequentialRotation) {
  std::mt19937_64 rng(13);
  // A 10 deg rotation: the unrotated QUEST solution is well conditioned.
  const Mat3 R_small = RotationAbout(RandomUnitVector(rng), 10 * kDeg);
  const WahbaSolution small =
      SolveWahba(ExactStars(FieldDirections(rng, 10, 8.0), R_small, 3 * kArcsec), WahbaMethod::kQuest);
  EXPECT_EQ(small.sequential_rotation_axis, -1);
  EXPECT_THAT(Mat3(small.R_sensor_from_ref.transpose()), RotationNear(R_small, 1e-5));
  // Sensor A1's design pointing relative to DP.
  const Mat3 R_ref_from_sensor = DpFromSensor({185 * kDeg, 40 * kDeg, -0.2 * kDeg});
  const WahbaSolution a1 = SolveWahba(ExactStars(FieldDirections(rng, 10, 8.0), R_ref_from_sensor, 3 * kArcsec),
                                      WahbaMethod::kQuest);
  EXPECT_THAT(Mat3(a1.R_sensor_from_ref.transpose()), RotationNear(R_ref_from_sensor, 1e-5));
}

TEST(Quest, AgreesWithQMethodAndSvdOnNoisyStars) {
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 100; ++trial) {
    SCOPED_TRACE(trial);
    const Mat3 R_ref_from_sensor = RandomQuaternion(rng).toRotationMatrix();
    std::vector<AttitudeStar> stars = ExactStars(FieldDirections(rng, 10, 8.0), R_ref_from_sensor, 3 * kArcsec);
    for (AttitudeStar& star : stars) star.w_sensor = Perturb(star.w_sensor, 3 * kArcsec, rng);
    const WahbaSolution quest = SolveWahba(stars, WahbaMethod::kQuest);
    const WahbaSolution q_method = SolveWahba(stars, WahbaMethod::kQMethod);
    const WahbaSolution svd = SolveWahba(stars, WahbaMethod::kSvd);
    ASSERT_TRUE(quest.converged);
    EXPECT_LE(quest.newton_iterations, 3);  // quadratic convergence from lambda = 1
    EXPECT_THAT(quest.q_ref_from_sensor, QuaternionNear(q_method.q_ref_from_sensor, 1e-5));
    EXPECT_THAT(quest.q_ref_from_sensor, QuaternionNear(svd.q_ref_from_sensor, 1e-5));
    EXPECT_NEAR(quest.lambda_max, q_method.lambda_max, 1e-13);
    EXPECT_NEAR(quest.lambda_max, svd.lambda_max, 1e-13);
    EXPECT_LT(quest.lambda_max, 1.0);  // noisy: positive loss
    // And the noise moved the attitude by about the noise level, not by nothing.
    EXPECT_GT(RotationAngleBetween(Mat3(quest.R_sensor_from_ref.transpose()), R_ref_from_sensor), 0.01 * kArcsec);
  }
}

TEST(Quest, TwoExactStarsDetermineTheAttitude) {
  const Mat3 R_ref_from_sensor = DpFromSensor({275 * kDeg, 35 * kDeg, 0.08 * kDeg});
  const std::vector<Vec3> w = {Vec3(1, 0.03, -0.02).normalized(), Vec3(1, -0.04, 0.05).normalized()};
  AttitudeConfig config;
  config.min_stars = 2;
  const AttitudeResult result = EstimateAttitude({ExactStars(w, R_ref_from_sensor, 3 * kArcsec)}, config);
  ASSERT_EQ(result.status, AttitudeStatus::kOk) << AttitudeStatusReason(result.status);
  EXPECT_THAT(result.estimate->R_ref_from_sensor, RotationNear(R_ref_from_sensor, 1e-5));
}

TEST(Attitude, ReturnedMatrixMapsSensorDirectionsToDp) {
  // Physical expectations, not DpFromSensor: the boresight looks at (A, E); image up (+Y) at
  // zero roll points 90 deg higher in the same vertical plane; image right (+Z) is
  // horizontal at azimuth A + 90 deg (looking north with up up, east is on the right).
  const double A = 200 * kDeg, E = 40 * kDeg;
  const Vec3 boresight_dp = UnitVectorFromAzEl(A, E);
  const Vec3 up_dp(-std::sin(E) * std::cos(A), std::cos(E), -std::sin(E) * std::sin(A));
  const Vec3 right_dp = UnitVectorFromAzEl(A + 90 * kDeg, 0.0);
  const std::vector<AttitudeStar> stars = {{1, Vec3::UnitX(), boresight_dp, 3 * kArcsec},
                                           {2, Vec3::UnitY(), up_dp, 3 * kArcsec},
                                           {3, Vec3::UnitZ(), right_dp, 3 * kArcsec}};
  const AttitudeResult result = EstimateAttitude({stars});
  ASSERT_EQ(result.status, AttitudeStatus::kOk) << AttitudeStatusReason(result.status);
  const AttitudeEstimate& estimate = *result.estimate;
  EXPECT_THAT(Vec3(estimate.R_ref_from_sensor * Vec3::UnitY()), DirectionNear(up_dp, 1e-6));
  EXPECT_THAT(Vec3(estimate.R_ref_from_sensor * Vec3::UnitX()), DirectionNear(boresight_dp, 1e-6));
  EXPECT_THAT(Vec3(estimate.R_sensor_from_ref * up_dp), DirectionNear(Vec3::UnitY(), 1e-6));
  EXPECT_THAT(estimate.R_ref_from_sensor, RotationNear(DpFromSensor({A, E, 0.0}), 1e-6));
  EXPECT_THAT(Mat3(estimate.q_ref_from_sensor.toRotationMatrix()), RotationNear(estimate.R_ref_from_sensor, 1e-9));
  const SensorPointingAngles angles = SensorPointingFromMatrix(estimate.R_ref_from_sensor);
  EXPECT_NEAR(angles.azimuth_rad, A, 1e-12);
  EXPECT_NEAR(angles.elevation_rad, E, 1e-12);
  EXPECT_NEAR(angles.roll_rad, 0.0, 1e-12);
  for (const StarResidual& residual : result.diagnostics.residuals) EXPECT_LT(residual.residual_arcsec, 1e-6);
}

TEST(Attitude, MonteCarloErrorsMatchTheShusterCovariance) {
  // N = 10 stars in an 8 deg field, 3" per axis on each w_i, 2000 trials.
  constexpr int kTrials = 2000;
  constexpr int kStars = 10;
  constexpr double kSigma = 3 * kArcsec;
  std::mt19937_64 rng(15);
  const std::vector<Vec3> field = FieldDirections(rng, kStars, 8.0);
  double sum_sq_cross = 0.0, sum_sq_roll = 0.0, sum_var_cross = 0.0, sum_var_roll = 0.0;
  double sum_mahalanobis = 0.0, sum_two_loss = 0.0, sum_residual_rms = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Mat3 R_ref_from_sensor = RandomQuaternion(rng).toRotationMatrix();
    std::vector<AttitudeStar> stars = ExactStars(field, R_ref_from_sensor, kSigma);
    for (AttitudeStar& star : stars) star.w_sensor = Perturb(star.w_sensor, kSigma, rng);
    const AttitudeResult result = EstimateAttitude({stars});
    ASSERT_EQ(result.status, AttitudeStatus::kOk) << AttitudeStatusReason(result.status);
    const AttitudeEstimate& estimate = *result.estimate;
    const Vec3 d = SensorFrameError(estimate.R_ref_from_sensor, R_ref_from_sensor);
    sum_sq_roll += d.x() * d.x();
    sum_sq_cross += 0.5 * (d.y() * d.y() + d.z() * d.z());
    sum_var_roll += std::pow(estimate.sigma_roll_arcsec * kArcsec, 2);
    sum_var_cross += std::pow(estimate.sigma_cross_arcsec * kArcsec, 2);
    sum_mahalanobis += d.dot(estimate.covariance_sensor.inverse() * d);
    sum_two_loss += 2.0 * result.diagnostics.loss;
    sum_residual_rms += result.diagnostics.residual_rms_arcsec;
  }
  const double rms_cross = std::sqrt(sum_sq_cross / kTrials) * kRadToArcsec;
  const double rms_roll = std::sqrt(sum_sq_roll / kTrials) * kRadToArcsec;
  const double predicted_cross = std::sqrt(sum_var_cross / kTrials) * kRadToArcsec;
  const double predicted_roll = std::sqrt(sum_var_roll / kTrials) * kRadToArcsec;
  double sum_r2 = 0.0;
  for (const Vec3& w : field) sum_r2 += 1.0 - w.x() * w.x();
  const double inverse_rms_radius = 1.0 / std::sqrt(sum_r2 / kStars);
  std::cout << "[ info     ] cross-boresight RMS " << rms_cross << "\" predicted " << predicted_cross
            << "\"; roll RMS " << rms_roll << "\" predicted " << predicted_roll << "\"; ratio "
            << predicted_roll / predicted_cross << " (1 / rms radius " << inverse_rms_radius
            << "); mean d^T P^-1 d " << sum_mahalanobis / kTrials << " (3); mean 2 loss "
            << sum_two_loss / kTrials << " (" << 2 * kStars - 3 << "); mean residual RMS "
            << sum_residual_rms / kTrials << "\"\n";

  EXPECT_NEAR(rms_cross / predicted_cross, 1.0, 0.10);
  EXPECT_NEAR(rms_roll / predicted_roll, 1.0, 0.10);
  // Physics: cross ~ sigma / sqrt(N); roll worse by ~ 1 / (rms radial distance).
  EXPECT_NEAR(predicted_cross, 3.0 / std::sqrt(kStars), 0.15 * 3.0 / std::sqrt(kStars));
  // (Stars off-centre couple roll with the cross axes, which raises the marginal roll sigma
  // above the 1 / rms radius estimate.)
  EXPECT_GT(predicted_roll / predicted_cross, inverse_rms_radius);
  EXPECT_LT(predicted_roll / predicted_cross, 1.2 * inverse_rms_radius);
  EXPECT_NEAR(sum_mahalanobis / kTrials, 3.0, 0.3);
  EXPECT_NEAR(sum_two_loss / kTrials, 2 * kStars - 3, 0.05 * (2 * kStars - 3));
}

// Trails along sensor Z (as at sea, when the deck's motion smears every star the same
// way): 1" across, 10" along.
std::vector<AttitudeStar> TrailStars(const std::vector<Vec3>& field, const Mat3& R_ref_from_sensor, double across_rad,
                                     double along_rad, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  std::vector<AttitudeStar> stars = ExactStars(field, R_ref_from_sensor, across_rad);
  for (AttitudeStar& star : stars) {
    const Vec3& w = star.w_sensor;
    star.along_sensor = (Vec3::UnitZ() - w.z() * w).normalized();
    star.sigma_along_rad = along_rad;
    const Vec3 across = w.cross(star.along_sensor);
    star.w_sensor = (w + along_rad * normal(rng) * star.along_sensor + across_rad * normal(rng) * across).normalized();
    star.along_sensor = (star.along_sensor - star.along_sensor.dot(star.w_sensor) * star.w_sensor).normalized();
  }
  return stars;
}

TEST(Attitude, TrailsAlongOneAxisGiveHonestSigmasOnEveryAxis) {
  constexpr int kTrials = 2000;
  constexpr int kStars = 12;
  std::mt19937_64 rng(27);
  const std::vector<Vec3> field = FieldDirections(rng, kStars, 8.0);
  Vec3 sum_sq_error = Vec3::Zero(), sum_variance = Vec3::Zero(), sum_sq_error_isotropic = Vec3::Zero(),
       sum_variance_isotropic = Vec3::Zero();
  double sum_mahalanobis = 0.0, sum_two_loss = 0.0;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Mat3 R_ref_from_sensor = RandomQuaternion(rng).toRotationMatrix();
    const std::vector<AttitudeStar> stars = TrailStars(field, R_ref_from_sensor, 1.0 * kArcsec, 10.0 * kArcsec, rng);
    const AttitudeResult result = EstimateAttitude({stars});
    ASSERT_EQ(result.status, AttitudeStatus::kOk) << AttitudeStatusReason(result.status);
    const Vec3 d = SensorFrameError(result.estimate->R_ref_from_sensor, R_ref_from_sensor);
    sum_sq_error += d.cwiseAbs2();
    sum_variance += result.estimate->covariance_sensor.diagonal();
    sum_mahalanobis += d.dot(result.estimate->covariance_sensor.inverse() * d);
    sum_two_loss += 2.0 * result.diagnostics.loss;
    // The same stars with one isotropic sigma each (the RMS of the two): what a per-star
    // scalar model reports.
    std::vector<AttitudeStar> isotropic = stars;
    for (AttitudeStar& star : isotropic) {
      star.sigma_rad = std::sqrt(0.5 * (star.sigma_rad * star.sigma_rad + star.sigma_along_rad * star.sigma_along_rad));
      star.along_sensor = Vec3::Zero();
      star.sigma_along_rad = 0.0;
    }
    const AttitudeResult plain = EstimateAttitude({isotropic});
    ASSERT_TRUE(plain.ok());
    sum_sq_error_isotropic += SensorFrameError(plain.estimate->R_ref_from_sensor, R_ref_from_sensor).cwiseAbs2();
    sum_variance_isotropic += plain.estimate->covariance_sensor.diagonal();
  }
  const Vec3 ratio = sum_sq_error.cwiseQuotient(sum_variance).cwiseSqrt();
  const Vec3 ratio_isotropic = sum_sq_error_isotropic.cwiseQuotient(sum_variance_isotropic).cwiseSqrt();
  std::cout << "[ info     ] RMS error / RMS sigma (roll, Y, Z): anisotropic " << ratio.transpose()
            << ", isotropic " << ratio_isotropic.transpose() << "; RMS error Y "
            << std::sqrt(sum_sq_error.y() / kTrials) * kRadToArcsec << "\" vs "
            << std::sqrt(sum_sq_error_isotropic.y() / kTrials) * kRadToArcsec << "\", Z "
            << std::sqrt(sum_sq_error.z() / kTrials) * kRadToArcsec << "\" vs "
            << std::sqrt(sum_sq_error_isotropic.z() / kTrials) * kRadToArcsec << "\"\n";
  for (int axis = 0; axis < 3; ++axis) EXPECT_NEAR(ratio[axis], 1.0, 0.08) << "axis " << axis;
  EXPECT_NEAR(sum_mahalanobis / kTrials, 3.0, 0.3);
  EXPECT_NEAR(sum_two_loss / kTrials, 2 * kStars - 3, 0.05 * (2 * kStars - 3));
  // Rotation about Y moves the stars along Z, the trails' bad direction: Y is the weak axis.
  EXPECT_GT(sum_variance.y(), 20.0 * sum_variance.z());
  // One isotropic sigma per star puts the error on the wrong axes: far too small on Y, too
  // large on Z. And the weighted solution is better on Z than the isotropic one.
  EXPECT_GT(ratio_isotropic.y(), 1.3);
  EXPECT_LT(ratio_isotropic.z(), 0.7);
  EXPECT_LT(sum_sq_error.z(), 0.7 * sum_sq_error_isotropic.z());  // measured 0.56
}

TEST(Attitude, SolveWeightedIsWahbaForIsotropicStarsAndRefinesTrails) {
  std::mt19937_64 rng(28);
  const std::vector<Vec3> field = FieldDirections(rng, 10, 8.0);
  const Mat3 R_ref_from_sensor = RandomQuaternion(rng).toRotationMatrix();
  std::vector<AttitudeStar> stars = ExactStars(field, R_ref_from_sensor, 2.0 * kArcsec);
  for (AttitudeStar& star : stars) star.w_sensor = Perturb(star.w_sensor, 2.0 * kArcsec, rng);
  const WahbaSolution wahba = SolveWahba(stars, WahbaMethod::kQuest);
  const WahbaSolution weighted = SolveWeighted(stars, WahbaMethod::kQuest);
  EXPECT_EQ(wahba.R_sensor_from_ref, weighted.R_sensor_from_ref);  // bit for bit
  // Exact trails: the refinement keeps the exact attitude.
  std::vector<AttitudeStar> exact = ExactStars(field, R_ref_from_sensor, 1.0 * kArcsec);
  for (AttitudeStar& star : exact) {
    star.along_sensor = star.w_sensor.unitOrthogonal();
    star.sigma_along_rad = 30.0 * kArcsec;
  }
  EXPECT_THAT(Mat3(SolveWeighted(exact, WahbaMethod::kQuest).R_sensor_from_ref.transpose()),
              RotationNear(R_ref_from_sensor, 1e-6));
  // The information of a trail: the along sigma limits the rotation about w x along.
  const AttitudeStar& star = exact.front();
  const Mat3 F = StarInformation(star);
  const Vec3 c = star.w_sensor.cross(star.along_sensor);
  EXPECT_NEAR(c.dot(F * c), 1.0 / std::pow(30.0 * kArcsec, 2), 1e-6 / std::pow(30.0 * kArcsec, 2));
  EXPECT_NEAR(star.along_sensor.dot(F * star.along_sensor), 1.0 / std::pow(kArcsec, 2), 1e-6 / std::pow(kArcsec, 2));
  EXPECT_NEAR(star.w_sensor.dot(F * star.w_sensor), 0.0, 1e-6);
}

TEST(Attitude, RollIsTenToTwentyTimesWeakerThanCrossBoresightInAnEightDegreeField) {
  // Over many random 10-star fields in 8 x 8 deg (the paper's sensors): sigma_roll /
  // sigma_cross from the Shuster covariance. The paper notes expect ~18x.
  std::mt19937_64 rng(22);
  std::vector<double> ratios, crosses;
  for (int field = 0; field < 2000; ++field) {
    const AttitudeResult result =
        EstimateAttitude({ExactStars(FieldDirections(rng, 10, 8.0), Mat3::Identity(), 3 * kArcsec)});
    ASSERT_TRUE(result.ok());
    ratios.push_back(result.estimate->sigma_roll_arcsec / result.estimate->sigma_cross_arcsec);
    // Cross-boresight: never better than sigma / sqrt(N) (each axis' information is at most
    // N sigma^-2; stars off-centre add roll coupling on top).
    EXPECT_GE(result.estimate->sigma_cross_arcsec, 3.0 / std::sqrt(10.0) * (1.0 - 1e-12));
    crosses.push_back(result.estimate->sigma_cross_arcsec);
  }
  std::sort(crosses.begin(), crosses.end());
  EXPECT_NEAR(crosses[crosses.size() / 2], 3.0 / std::sqrt(10.0), 0.1 * 3.0 / std::sqrt(10.0));
  std::sort(ratios.begin(), ratios.end());
  const auto percentile = [&](double p) { return ratios[static_cast<std::size_t>(p * (ratios.size() - 1))]; };
  std::cout << "[ info     ] sigma_roll / sigma_cross over 2000 fields: 5% " << percentile(0.05) << ", 25% "
            << percentile(0.25) << ", median " << percentile(0.5) << ", 75% " << percentile(0.75) << ", 95% "
            << percentile(0.95) << "; median sigma_cross " << crosses[crosses.size() / 2] << "\" (3\" / sqrt(10) = "
            << 3.0 / std::sqrt(10.0) << "\")\n";
  EXPECT_GT(percentile(0.5), 10.0);
  EXPECT_LT(percentile(0.5), 20.0);
  EXPECT_GT(percentile(0.05), 10.0);
}

TEST(Attitude, CovarianceIsInTheSensorFrameIndependentOfAttitude) {
  std::mt19937_64 rng(16);
  const std::vector<Vec3> field = FieldDirections(rng, 10, 8.0);
  const AttitudeResult a = EstimateAttitude({ExactStars(field, Mat3::Identity(), 3 * kArcsec)});
  const AttitudeResult b =
      EstimateAttitude({ExactStars(field, RandomQuaternion(rng).toRotationMatrix(), 3 * kArcsec)});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT((a.estimate->covariance_sensor - b.estimate->covariance_sensor).norm(),
            1e-9 * a.estimate->covariance_sensor.norm());
  // Roll about the boresight (sensor X) is the weak axis.
  const Mat3& P = a.estimate->covariance_sensor;
  EXPECT_GT(P(0, 0), 50.0 * P(1, 1));
  EXPECT_GT(P(0, 0), 50.0 * P(2, 2));
  EXPECT_GE(a.estimate->sigma_cross_max_arcsec, a.estimate->sigma_cross_arcsec);
}

// Ten noisy stars with star `bad` (if >= 0) matched to a catalogue star 0.5 deg away.
struct OutlierCase {
  Mat3 R_ref_from_sensor;
  std::vector<AttitudeStar> stars;
};
OutlierCase MakeOutlierCase(std::mt19937_64& rng, int n, const std::vector<int>& bad) {
  OutlierCase out{RandomQuaternion(rng).toRotationMatrix(), {}};
  out.stars = ExactStars(FieldDirections(rng, n, 8.0), out.R_ref_from_sensor, 3 * kArcsec);
  for (AttitudeStar& star : out.stars) star.w_sensor = Perturb(star.w_sensor, 3 * kArcsec, rng);
  for (int i : bad) {
    const Vec3 perpendicular = out.stars[i].v_ref.cross(RandomUnitVector(rng)).normalized();
    out.stars[i].v_ref = RotationAbout(perpendicular, 0.5 * kDeg) * out.stars[i].v_ref;
  }
  return out;
}

TEST(Attitude, RejectsAFalseMatchHalfADegreeAway) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 50; ++trial) {
    SCOPED_TRACE(trial);
    const int bad = trial % 10;
    const OutlierCase c = MakeOutlierCase(rng, 10, {bad});
    const AttitudeResult result = EstimateAttitude({c.stars});
    ASSERT_EQ(result.status, AttitudeStatus::kOk) << AttitudeStatusReason(result.status);
    EXPECT_EQ(result.diagnostics.stars_used, 9);
    EXPECT_EQ(result.diagnostics.stars_rejected, 1);
    ASSERT_EQ(result.diagnostics.rejected_ids.size(), 1u);
    EXPECT_EQ(result.diagnostics.rejected_ids[0], c.stars[bad].id);
    EXPECT_TRUE(result.diagnostics.residuals[bad].rejected);
    EXPECT_NEAR(result.diagnostics.residuals[bad].residual_arcsec, 1800.0, 60.0);
    EXPECT_EQ(result.diagnostics.solves, 2);
    // Recovered to noise level: Mahalanobis distance within the 99.9% chi-square(3) bound.
    const AttitudeEstimate& estimate = *result.estimate;
    const Vec3 d = SensorFrameError(estimate.R_ref_from_sensor, c.R_ref_from_sensor);
    EXPECT_LT(d.dot(estimate.covariance_sensor.inverse() * d), 16.27);
    EXPECT_LT(result.diagnostics.residual_rms_arcsec, 3 * 3.0);
  }
}

TEST(Attitude, FalseMatchWithoutRejectionIsFlaggedAndCorruptsTheAttitude) {
  std::mt19937_64 rng(18);
  const OutlierCase c = MakeOutlierCase(rng, 10, {4});
  AttitudeConfig config;
  config.reject_outliers = false;
  const AttitudeResult result = EstimateAttitude({c.stars}, config);
  ASSERT_EQ(result.status, AttitudeStatus::kHighResidual);
  ASSERT_TRUE(result.estimate.has_value());
  EXPECT_EQ(result.diagnostics.stars_rejected, 0);
  EXPECT_GT(RotationAngleBetween(result.estimate->R_ref_from_sensor, c.R_ref_from_sensor), 60 * kArcsec);
}

TEST(Attitude, TooManyFalseMatchesStopAtMinStarsAndAreFlagged) {
  std::mt19937_64 rng(19);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(trial);
    const OutlierCase c = MakeOutlierCase(rng, 4, {0, 2});  // 2 of 4 false, min_stars 3
    const AttitudeResult result = EstimateAttitude({c.stars});
    EXPECT_EQ(result.status, AttitudeStatus::kHighResidual) << AttitudeStatusReason(result.status);
    EXPECT_FALSE(result.ok());
    EXPECT_EQ(result.diagnostics.stars_used, 3);
    EXPECT_EQ(result.diagnostics.stars_rejected, 1);
    EXPECT_GT(result.diagnostics.residual_rms_arcsec, 100.0);
  }
}

TEST(Attitude, OneStarIsTooFew) {
  const AttitudeResult result = EstimateAttitude({{{7, Vec3::UnitX(), Vec3::UnitY(), 3 * kArcsec}}});
  EXPECT_EQ(result.status, AttitudeStatus::kTooFewStars);
  EXPECT_FALSE(result.estimate.has_value());
  EXPECT_EQ(result.diagnostics.stars_input, 1);
  AttitudeConfig two;
  two.min_stars = 2;
  EXPECT_EQ(EstimateAttitude({{{7, Vec3::UnitX(), Vec3::UnitY(), 3 * kArcsec}}}, two).status,
            AttitudeStatus::kTooFewStars);
  // Two good stars are below the default minimum of 3.
  const std::vector<Vec3> w = {Vec3(1, 0.03, 0).normalized(), Vec3(1, 0, 0.03).normalized()};
  EXPECT_EQ(EstimateAttitude({ExactStars(w, Mat3::Identity(), 3 * kArcsec)}).status,
            AttitudeStatus::kTooFewStars);
}

TEST(Attitude, CollinearDirectionsAreDegenerate) {
  AttitudeConfig config;
  config.min_stars = 2;
  const Mat3 R = DpFromSensor({185 * kDeg, 40 * kDeg, 0});
  const Vec3 w = Vec3(1, 0.01, 0.02).normalized();
  const AttitudeResult identical = EstimateAttitude({ExactStars({w, w}, R, 3 * kArcsec)}, config);
  EXPECT_EQ(identical.status, AttitudeStatus::kDegenerateGeometry);
  EXPECT_FALSE(identical.estimate.has_value());
  EXPECT_EQ(EstimateAttitude({ExactStars({w, w, -w}, R, 3 * kArcsec)}).status,
            AttitudeStatus::kDegenerateGeometry);
  // Two stars 1" apart are below the default ratio (rho^2 / 4 < 1e-10 <=> rho < ~4");
  // 10" apart they are not.
  const Vec3 w_1arcsec = RotationAbout(Vec3::UnitY(), 1 * kArcsec) * w;
  const Vec3 w_10arcsec = RotationAbout(Vec3::UnitY(), 10 * kArcsec) * w;
  EXPECT_EQ(EstimateAttitude({ExactStars({w, w_1arcsec}, R, 3 * kArcsec)}, config).status,
            AttitudeStatus::kDegenerateGeometry);
  EXPECT_EQ(EstimateAttitude({ExactStars({w, w_10arcsec}, R, 3 * kArcsec)}, config).status,
            AttitudeStatus::kOk);
}

TEST(Attitude, NewtonIterationLimitReportsNoConvergence) {
  std::mt19937_64 rng(20);
  const OutlierCase c = MakeOutlierCase(rng, 10, {});
  AttitudeConfig config;
  config.max_newton_iterations = 1;  // noisy data: lambda_max < 1 needs more than one step
  const AttitudeResult result = EstimateAttitude({c.stars}, config);
  EXPECT_EQ(result.status, AttitudeStatus::kNoConvergence);
  EXPECT_FALSE(result.estimate.has_value());
  const AttitudeResult normal = EstimateAttitude({c.stars});
  EXPECT_EQ(normal.status, AttitudeStatus::kOk);
  EXPECT_GE(normal.diagnostics.newton_iterations, 2);
}

TEST(Attitude, AllMethodsGiveTheSameEstimate) {
  std::mt19937_64 rng(21);
  const OutlierCase c = MakeOutlierCase(rng, 30, {3});
  AttitudeConfig config;
  const AttitudeResult quest = EstimateAttitude({c.stars}, config);
  config.method = WahbaMethod::kQMethod;
  const AttitudeResult q_method = EstimateAttitude({c.stars}, config);
  config.method = WahbaMethod::kSvd;
  const AttitudeResult svd = EstimateAttitude({c.stars}, config);
  ASSERT_TRUE(quest.ok() && q_method.ok() && svd.ok());
  EXPECT_THAT(q_method.estimate->R_ref_from_sensor, RotationNear(quest.estimate->R_ref_from_sensor, 1e-5));
  EXPECT_THAT(svd.estimate->R_ref_from_sensor, RotationNear(quest.estimate->R_ref_from_sensor, 1e-5));
  EXPECT_EQ(q_method.diagnostics.rejected_ids, quest.diagnostics.rejected_ids);
  EXPECT_EQ(svd.diagnostics.rejected_ids, quest.diagnostics.rejected_ids);
}

TEST(AttitudeConfig, DefaultsAreValidAndBadValuesNameTheirKey) {
  EXPECT_TRUE(AttitudeConfig{}.Validate().empty());
  AttitudeConfig bad;
  bad.min_stars = 1;
  bad.outlier_k_sigma = std::nan("");
  bad.max_newton_iterations = 0;
  bad.degenerate_information_ratio = 0.0;
  const ConfigIssues issues = bad.Validate();
  ASSERT_EQ(issues.size(), 4u);
  EXPECT_EQ(issues[0].key, "min_stars");
  EXPECT_EQ(issues[0].allowed, "[2, 1000]");
  EXPECT_EQ(issues[1].key, "outlier_k_sigma");
  EXPECT_EQ(issues[2].key, "max_newton_iterations");
  EXPECT_EQ(issues[3].key, "degenerate_information_ratio");
}

}  // namespace
}  // namespace astrodeck
