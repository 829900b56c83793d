#include "astrodeck/core/frames.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace astrodeck {

Mat3 Rx(double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  Mat3 R;
  R << 1, 0, 0,  //
      0, c, s,   //
      0, -s, c;
  return R;
}

Mat3 Ry(double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  Mat3 R;
  R << c, 0, -s,  //
      0, 1, 0,    //
      s, 0, c;
  return R;
}

Mat3 Rz(double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  Mat3 R;
  R << c, s, 0,  //
      -s, c, 0,  //
      0, 0, 1;
  return R;
}

double WrapTwoPi(double angle_rad) {
  double wrapped = std::fmod(angle_rad, 2.0 * kPi);
  if (wrapped < 0.0) wrapped += 2.0 * kPi;
  // fmod of a tiny negative number plus 2 pi can round to exactly 2 pi.
  if (wrapped >= 2.0 * kPi) wrapped = 0.0;
  return wrapped;
}

double WrapPi(double angle_rad) {
  double wrapped = std::fmod(angle_rad, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  if (wrapped > kPi) wrapped -= 2.0 * kPi;
  return wrapped;
}

Vec3 UnitVectorFromAzEl(double azimuth_rad, double elevation_rad) {
  const double ce = std::cos(elevation_rad);
  return {ce * std::cos(azimuth_rad), std::sin(elevation_rad), ce * std::sin(azimuth_rad)};
}

AzimuthElevation AzElFromVector(const Vec3& v) {
  assert(v.norm() > 0.0);
  const double horizontal = std::hypot(v.x(), v.z());
  AzimuthElevation out;
  out.elevation_rad = std::atan2(v.y(), horizontal);
  out.azimuth_rad = horizontal > 0.0 ? WrapTwoPi(std::atan2(v.z(), v.x())) : 0.0;
  return out;
}

Mat3 MatrixFromEuler(double a_rad, double b_rad, double c_rad) {
  return Ry(a_rad) * Rz(-b_rad) * Rx(-c_rad);
}

EulerAzElRoll EulerFromMatrix(const Mat3& R) {
  assert(IsRotation(R, 1e-6));
  // Column 0 = [cb ca, sb, cb sa]; row 1 = [sb, cb cc, -cb sc] (see frames.hpp).
  const double cb = std::hypot(R(0, 0), R(2, 0));
  EulerAzElRoll out;
  out.b_rad = std::atan2(R(1, 0), cb);
  // Below ~1e-7 rad from the pole, the a and c estimates are dominated by rounding in R
  // (relative error ~1e-16 / cb), so they are not separately meaningful.
  constexpr double kLockCos = 1e-7;
  if (cb > kLockCos) {
    out.a_rad = WrapTwoPi(std::atan2(R(2, 0), R(0, 0)));
    out.c_rad = WrapPi(std::atan2(-R(1, 2), R(1, 1)));
  } else {
    // With c = 0 the remaining matrix is Ry(a) Rz(-b): column 2 is [-sa, 0, ca].
    out.gimbal_lock = true;
    out.a_rad = WrapTwoPi(std::atan2(-R(0, 2), R(2, 2)));
    out.c_rad = 0.0;
  }
  return out;
}

Mat3 DeckFromSensor(const InstallationAngles& angles) {
  return MatrixFromEuler(angles.azimuth_rad, angles.elevation_rad, angles.roll_rad);
}

InstallationAngles InstallationFromMatrix(const Mat3& R_deck_from_sensor) {
  const EulerAzElRoll e = EulerFromMatrix(R_deck_from_sensor);
  return {e.a_rad, e.b_rad, e.c_rad};
}

Mat3 DpFromDeck(const ShipAttitudeAngles& angles) {
  return MatrixFromEuler(angles.heading_rad, angles.pitch_rad, angles.roll_rad);
}

ShipAttitudeAngles ShipAttitudeFromMatrix(const Mat3& R_dp_from_deck) {
  const EulerAzElRoll e = EulerFromMatrix(R_dp_from_deck);
  return {e.a_rad, e.b_rad, e.c_rad};
}

Mat3 DpFromSensor(const SensorPointingAngles& angles) {
  return MatrixFromEuler(angles.azimuth_rad, angles.elevation_rad, angles.roll_rad);
}

SensorPointingAngles SensorPointingFromMatrix(const Mat3& R_dp_from_sensor) {
  const EulerAzElRoll e = EulerFromMatrix(R_dp_from_sensor);
  return {e.a_rad, e.b_rad, e.c_rad};
}

double RotationAngleBetween(const Mat3& R_a, const Mat3& R_b) {
  // atan2 of (|axis part|, trace part) avoids acos' loss of precision near 0 and pi.
  const Mat3 D = R_a.transpose() * R_b;
  const Vec3 axis_part(D(2, 1) - D(1, 2), D(0, 2) - D(2, 0), D(1, 0) - D(0, 1));
  const double sin_part = 0.5 * axis_part.norm();
  const double cos_part = 0.5 * (D.trace() - 1.0);
  return std::atan2(sin_part, cos_part);
}

double RotationAngleBetween(const Quat& q_a, const Quat& q_b) {
  const Quat d = q_a.conjugate() * q_b;
  // |w| makes q and -q equivalent.
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

double AngleBetween(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

Mat3 Skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Mat3 ExpRotation(const Vec3& phi) {
  const double angle = phi.norm();
  if (angle < 1e-15) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

Vec3 LogRotation(const Mat3& R) {
  const Eigen::AngleAxisd angle_axis(R);
  return angle_axis.axis() * angle_axis.angle();
}

Vec3 EulerAngleSigmas(const Mat3& R_outer_from_inner, const Mat3& covariance_inner) {
  const EulerAzElRoll base = EulerFromMatrix(R_outer_from_inner);
  auto difference = [&](const EulerAzElRoll& e) {
    return Vec3(WrapPi(e.a_rad - base.a_rad), e.b_rad - base.b_rad, WrapPi(e.c_rad - base.c_rad));
  };
  constexpr double kStep = 1e-6;  // rad: small against the angles, large against rounding
  Mat3 J;
  for (int k = 0; k < 3; ++k) {
    Vec3 d = Vec3::Zero();
    d[k] = kStep;
    const EulerAzElRoll plus = EulerFromMatrix(R_outer_from_inner * ExpRotation(d));
    const EulerAzElRoll minus = EulerFromMatrix(R_outer_from_inner * ExpRotation(-d));
    J.col(k) = (difference(plus) - difference(minus)) / (2 * kStep);
  }
  const Mat3 S = J * covariance_inner * J.transpose();
  return Vec3(std::sqrt(std::max(S(0, 0), 0.0)), std::sqrt(std::max(S(1, 1), 0.0)), std::sqrt(std::max(S(2, 2), 0.0)));
}

Mat3 NearestRotation(const Mat3& M) {
  const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

bool IsRotation(const Mat3& R, double tolerance) {
  if (!R.allFinite()) return false;
  const double orth_error = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
  return orth_error <= tolerance && std::abs(R.determinant() - 1.0) <= 3.0 * tolerance;
}

}  // namespace astrodeck
