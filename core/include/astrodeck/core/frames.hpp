// astrodeck frame and rotation conventions. Every other file follows this header;
// docs/conventions.md mirrors it.
//
// FRAMES (all right-handed, orthonormal)
//
//   name     X            Y                          Z
//   DP       north        up (geodetic normal)       east          local horizontal ("INS horizontal")
//   deck     bow          up (normal to the deck)    starboard     ship body frame `b`
//   sensor   boresight    image up (smaller row)     image right (larger column)
//
//   A direction with azimuth A (from north toward east) and elevation E has DP components
//   v_dp = [cos E cos A, sin E, cos E sin A]. The same formula, with the installation azimuth
//   measured from the bow toward starboard and the elevation above the deck plane, gives a
//   direction in the deck frame.
//
// ROTATION MATRICES
//
//   A matrix R_a_from_b maps the components of a vector in frame b to its components in
//   frame a:  v_a = R_a_from_b * v_b.  Composition: R_a_from_c = R_a_from_b * R_b_from_c.
//   Inverse: R_b_from_a = R_a_from_b.transpose().
//
//   Code that works in any frame names it for its role: the attitude solver (attitude.hpp)
//   returns R_ref_from_sensor, "ref" being whatever frame its reference vectors v_ref are in
//   (DP in the pipeline, ICRS in identification, the deck in dock calibration).
//
//   The elementary matrices are frame rotations ("passive", as in the source paper): Rx(t)
//   gives the components in a frame rotated by +t about X, right-handed.
//
//     Rx(t) = [[1, 0, 0], [0, c, s], [0, -s, c]]
//     Ry(t) = [[c, 0, -s], [0, 1, 0], [s, 0, c]]
//     Rz(t) = [[c, s, 0], [-s, c, 0], [0, 0, 1]]        c = cos t, s = sin t
//
//   All three Euler triples in astrodeck share one structure (paper eqs. 2, 3 and 16):
//
//     R_outer_from_inner = Ry(a) * Rz(-b) * Rx(-c)
//
//   installation   R_deck_from_sensor = Ry(A) Rz(-E) Rx(-g)    A azimuth from the bow toward
//                  starboard, E elevation above the deck plane, g roll about the boresight
//   ship attitude  R_dp_from_deck     = Ry(K) Rz(-P) Rx(-R)    K true heading from north toward
//                  east, P pitch (bow up positive), R roll (starboard side down positive)
//   sensor         R_dp_from_sensor   = Ry(A) Rz(-E) Rx(-g)    boresight azimuth/elevation
//                  relative to north/horizon, roll about the boresight
//
//   The first column of R_outer_from_inner is the inner X axis (bow, boresight) in outer
//   components, i.e. [cos b cos a, sin b, cos b sin a]: the angle pair (a, b) is that axis'
//   azimuth and elevation.
//
//   Extraction (paper eq. 18, 1-based R(row, col)):
//     a = atan2(R(3,1), R(1,1))  in [0, 2 pi)
//     b = asin(R(2,1))            in [-pi/2, pi/2]   (computed with atan2 for accuracy)
//     c = atan2(-R(2,3), R(2,2))  in (-pi, pi]
//   At b = +-pi/2 only a -+ c is defined; extraction then reports c = 0 and flags it.
//
// QUATERNIONS
//
//   Eigen::Quaterniond, Hamilton convention, stored (x, y, z, w) by Eigen, written (w, x, y, z)
//   on the wire and in files. q_a_from_b has q_a_from_b.toRotationMatrix() == R_a_from_b.
//   q and -q are the same rotation; comparisons are sign-aware.
//
// UNITS
//
//   Angles are radians in code unless the identifier ends in _deg or _arcsec. Lengths on the
//   focal plane are millimetres (_mm); image coordinates are pixels (_px), (column, row),
//   pixel centres at integer coordinates, row 0 at the top of the image.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace astrodeck {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kArcsecToRad = kPi / (180.0 * 3600.0);
inline constexpr double kRadToArcsec = 180.0 * 3600.0 / kPi;

// Elementary frame rotations (passive), see the header comment.
Mat3 Rx(double angle_rad);
Mat3 Ry(double angle_rad);
Mat3 Rz(double angle_rad);

// Unit vector from azimuth (X toward Z) and elevation (toward Y): [cE cA, sE, cE sA].
Vec3 UnitVectorFromAzEl(double azimuth_rad, double elevation_rad);

struct AzimuthElevation {
  double azimuth_rad = 0.0;    // [0, 2 pi)
  double elevation_rad = 0.0;  // [-pi/2, pi/2]
};
// Inverse of UnitVectorFromAzEl. The vector need not be normalised; it must be non-zero.
AzimuthElevation AzElFromVector(const Vec3& v);

// Installation angles of one sensor relative to the deck (paper eq. 2).
struct InstallationAngles {
  double azimuth_rad = 0.0;    // from the bow toward starboard, [0, 2 pi)
  double elevation_rad = 0.0;  // above the deck plane, [-pi/2, pi/2]
  double roll_rad = 0.0;       // about the boresight, (-pi, pi]
};

// Ship attitude relative to DP (paper eq. 3).
struct ShipAttitudeAngles {
  double heading_rad = 0.0;  // true heading, from north toward east, [0, 2 pi)
  double pitch_rad = 0.0;    // bow up positive, [-pi/2, pi/2]
  double roll_rad = 0.0;     // starboard side down positive, (-pi, pi]
};

// Sensor attitude relative to DP: boresight azimuth/elevation and roll, same structure.
struct SensorPointingAngles {
  double azimuth_rad = 0.0;    // from north toward east, [0, 2 pi)
  double elevation_rad = 0.0;  // above the horizon, [-pi/2, pi/2]
  double roll_rad = 0.0;       // about the boresight, (-pi, pi]
};

// The shared Euler structure R = Ry(a) Rz(-b) Rx(-c), and its inverse.
struct EulerAzElRoll {
  double a_rad = 0.0;  // [0, 2 pi)
  double b_rad = 0.0;  // [-pi/2, pi/2]
  double c_rad = 0.0;  // (-pi, pi]
  // True when |b| is within ~1e-7 rad of pi/2: a and c are then not separable and c
  // is reported as 0 (a carries a - c or a + c).
  bool gimbal_lock = false;
};
Mat3 MatrixFromEuler(double a_rad, double b_rad, double c_rad);
// `R` must be a rotation matrix (orthonormal, det +1); asserted in debug builds.
EulerAzElRoll EulerFromMatrix(const Mat3& R);

Mat3 DeckFromSensor(const InstallationAngles& angles);          // R_deck_from_sensor
InstallationAngles InstallationFromMatrix(const Mat3& R_deck_from_sensor);

Mat3 DpFromDeck(const ShipAttitudeAngles& angles);              // R_dp_from_deck
ShipAttitudeAngles ShipAttitudeFromMatrix(const Mat3& R_dp_from_deck);

Mat3 DpFromSensor(const SensorPointingAngles& angles);          // R_dp_from_sensor
SensorPointingAngles SensorPointingFromMatrix(const Mat3& R_dp_from_sensor);

// Wraps to [0, 2 pi).
double WrapTwoPi(double angle_rad);
// Wraps to (-pi, pi].
double WrapPi(double angle_rad);

// Angle of the rotation R_a^T R_b, in radians, in [0, pi]. Well conditioned near 0.
double RotationAngleBetween(const Mat3& R_a, const Mat3& R_b);
// Angle between two directions (need not be unit length), radians; well conditioned at all
// angles (atan2 of |a x b| and a . b).
double AngleBetween(const Vec3& a, const Vec3& b);
double RotationAngleBetween(const Quat& q_a, const Quat& q_b);

// The cross-product matrix: Skew(v) u = v x u.
Mat3 Skew(const Vec3& v);

// The rotation vector maps (axis * angle, radians): ExpRotation(phi) rotates by |phi| about
// phi / |phi| (Eigen's AngleAxis, so R_true = R_est * ExpRotation(d) is the small-error
// convention of attitude.hpp); LogRotation is its inverse for angles in [0, pi].
Mat3 ExpRotation(const Vec3& phi);
Vec3 LogRotation(const Mat3& R);

// 1-sigma of the three angles (a, b, c) of EulerFromMatrix, radians, for a covariance (rad^2)
// of the small rotation d in the INNER frame: R_true = R * exp([d]x). Linearised with a
// numerical Jacobian (central differences of 1e-6 rad; a and c wrapped).
Vec3 EulerAngleSigmas(const Mat3& R_outer_from_inner, const Mat3& covariance_inner);

// Re-orthonormalises a near-rotation matrix (nearest rotation in the Frobenius norm).
Mat3 NearestRotation(const Mat3& M);
// Orthonormality and determinant check with a tolerance on |R^T R - I| (max abs element).
bool IsRotation(const Mat3& R, double tolerance = 1e-9);

}  // namespace astrodeck
