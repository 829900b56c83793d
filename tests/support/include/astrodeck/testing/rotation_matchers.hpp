// Shared gtest matchers for rotations: angle between rotations in arcsec, sign-aware
// quaternion comparison, vector direction comparison.
#pragma once

#include <gmock/gmock.h>

#include <sstream>

#include "astrodeck/core/frames.hpp"

namespace astrodeck::testing {

// Matches a Mat3 rotation within `tolerance_arcsec` of `expected` (angle of R_exp^T R).
MATCHER_P2(RotationNear, expected, tolerance_arcsec,
           "is a rotation within " + ::testing::PrintToString(tolerance_arcsec) +
               " arcsec of the expected one") {
  const double angle_arcsec = RotationAngleBetween(Mat3(expected), Mat3(arg)) * kRadToArcsec;
  *result_listener << "differs by " << angle_arcsec << " arcsec";
  return angle_arcsec <= tolerance_arcsec;
}

// Matches a quaternion that represents the same rotation as `expected` (q or -q).
MATCHER_P2(QuaternionNear, expected, tolerance_arcsec,
           "is a quaternion within " + ::testing::PrintToString(tolerance_arcsec) +
               " arcsec of the expected rotation") {
  const double angle_arcsec = RotationAngleBetween(Quat(expected), Quat(arg)) * kRadToArcsec;
  *result_listener << "differs by " << angle_arcsec << " arcsec";
  return angle_arcsec <= tolerance_arcsec;
}

// Matches a direction within `tolerance_arcsec` of `expected` (both need not be unit).
MATCHER_P2(DirectionNear, expected, tolerance_arcsec,
           "is a direction within " + ::testing::PrintToString(tolerance_arcsec) +
               " arcsec of the expected one") {
  const Vec3 a = Vec3(expected).normalized();
  const Vec3 b = Vec3(arg).normalized();
  const double angle_arcsec = std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToArcsec;
  *result_listener << "differs by " << angle_arcsec << " arcsec";
  return angle_arcsec <= tolerance_arcsec;
}

}  // namespace astrodeck::testing
