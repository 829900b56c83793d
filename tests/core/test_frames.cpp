// Frame conventions: physical meaning first, round trips second.
#include <gtest/gtest.h>

#include <random>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/testing/rotation_matchers.hpp"

namespace astrodeck {
namespace {

using testing::DirectionNear;
using testing::RotationNear;

constexpr double kDeg = kDegToRad;
const Vec3 kNorth(1, 0, 0), kUp(0, 1, 0), kEast(0, 0, 1);

TEST(ElementaryRotation, RotatesTheFrameNotTheVector) {
  // Rz(+90 deg): the new frame's X is the old Y, so the old X axis has components -Y'.
  EXPECT_THAT(Rz(90 * kDeg) * Vec3(1, 0, 0), DirectionNear(Vec3(0, -1, 0), 1e-9));
  EXPECT_THAT(Ry(90 * kDeg) * Vec3(0, 0, 1), DirectionNear(Vec3(-1, 0, 0), 1e-9));
  EXPECT_THAT(Rx(90 * kDeg) * Vec3(0, 1, 0), DirectionNear(Vec3(0, 0, -1), 1e-9));
  EXPECT_NEAR(Rx(0.3).determinant(), 1.0, 1e-15);
}

TEST(UnitVector, AzimuthFromNorthTowardEast) {
  EXPECT_THAT(UnitVectorFromAzEl(0, 0), DirectionNear(kNorth, 1e-9));
  EXPECT_THAT(UnitVectorFromAzEl(90 * kDeg, 0), DirectionNear(kEast, 1e-9));
  EXPECT_THAT(UnitVectorFromAzEl(0, 90 * kDeg), DirectionNear(kUp, 1e-9));
  const AzimuthElevation az_el = AzElFromVector(UnitVectorFromAzEl(300 * kDeg, -20 * kDeg));
  EXPECT_NEAR(az_el.azimuth_rad, 300 * kDeg, 1e-14);
  EXPECT_NEAR(az_el.elevation_rad, -20 * kDeg, 1e-14);
}

TEST(ShipAttitude, Heading90PutsTheBowEast) {
  const Mat3 R_dp_from_deck = DpFromDeck({90 * kDeg, 0, 0});
  EXPECT_THAT(Vec3(R_dp_from_deck.col(0)), DirectionNear(kEast, 1e-6));
  // Starboard then points south.
  EXPECT_THAT(Vec3(R_dp_from_deck.col(2)), DirectionNear(-kNorth, 1e-6));
}

TEST(ShipAttitude, PositivePitchRaisesTheBow) {
  const Mat3 R_dp_from_deck = DpFromDeck({30 * kDeg, 2 * kDeg, 0});
  const Vec3 bow_dp = R_dp_from_deck.col(0);
  EXPECT_NEAR(bow_dp.y(), std::sin(2 * kDeg), 1e-15);
  EXPECT_NEAR(AzElFromVector(bow_dp).azimuth_rad, 30 * kDeg, 1e-14);
}

TEST(ShipAttitude, PositiveRollLowersTheStarboardSide) {
  const Mat3 R_dp_from_deck = DpFromDeck({0, 0, 3 * kDeg});
  const Vec3 starboard_dp = R_dp_from_deck.col(2);
  EXPECT_NEAR(starboard_dp.y(), -std::sin(3 * kDeg), 1e-15);
  // The bow stays level under pure roll.
  EXPECT_NEAR(Vec3(R_dp_from_deck.col(0)).y(), 0.0, 1e-15);
}

TEST(Installation, A1DesignAnglesPointAsternAnd40DegreesUp) {
  const Mat3 R_deck_from_sensor = DeckFromSensor({185 * kDeg, 40 * kDeg, 0});
  const Vec3 boresight_deck = R_deck_from_sensor.col(0);
  EXPECT_LT(boresight_deck.x(), -0.75);  // astern: against the bow axis
  EXPECT_NEAR(boresight_deck.y(), std::sin(40 * kDeg), 1e-15);
  EXPECT_LT(boresight_deck.z(), 0.0);  // 5 deg past astern toward port
  EXPECT_NEAR(std::atan2(-boresight_deck.z(), -boresight_deck.x()), 5 * kDeg, 1e-14);
}

TEST(Installation, A2DesignAnglesPointToPort) {
  const Mat3 R_deck_from_sensor = DeckFromSensor({275 * kDeg, 35 * kDeg, 0});
  const Vec3 boresight_deck = R_deck_from_sensor.col(0);
  EXPECT_LT(boresight_deck.z(), -0.8);  // port is -Z (Z is starboard)
  EXPECT_GT(boresight_deck.x(), 0.0);   // 5 deg forward of the beam
  EXPECT_NEAR(boresight_deck.y(), std::sin(35 * kDeg), 1e-15);
}

TEST(Installation, ZeroRollKeepsImageUpInTheVerticalPlaneOfTheBoresight) {
  const Mat3 R_deck_from_sensor = DeckFromSensor({185 * kDeg, 40 * kDeg, 0});
  const Vec3 boresight = R_deck_from_sensor.col(0);
  const Vec3 image_up = R_deck_from_sensor.col(1);
  const Vec3 image_right = R_deck_from_sensor.col(2);
  EXPECT_NEAR(image_right.y(), 0.0, 1e-15);  // image right is horizontal
  EXPECT_GT(image_up.y(), 0.0);              // image up points skyward
  EXPECT_NEAR(image_up.dot(boresight), 0.0, 1e-15);
}

TEST(Installation, EulerStructureIsRyRzRx) {
  const double A = 185.1093 * kDeg, E = 39.3734 * kDeg, g = -0.2262 * kDeg;
  const Mat3 expected = Ry(A) * Rz(-E) * Rx(-g);
  EXPECT_THAT(DeckFromSensor({A, E, g}), RotationNear(expected, 1e-9));
}

TEST(Installation, ComposesFromShipAndSensorAttitudes) {
  // Paper eq. 17: R_deck_from_sensor = R_dp_from_deck^T R_dp_from_sensor.
  const Mat3 R_dp_from_deck = DpFromDeck({(46 + 28 / 60.0 + 28.51 / 3600.0) * kDeg, 0.01, -0.02});
  const Mat3 R_deck_from_sensor = DeckFromSensor({185.1 * kDeg, 39.4 * kDeg, -0.2 * kDeg});
  const Mat3 R_dp_from_sensor = R_dp_from_deck * R_deck_from_sensor;
  EXPECT_THAT(Mat3(R_dp_from_deck.transpose() * R_dp_from_sensor),
              RotationNear(R_deck_from_sensor, 1e-9));
}

TEST(Extraction, RollSignMatchesTheMatrix) {
  // Eq. 18 needs the minus sign on R(2,3): a +1 deg roll must come back as +1 deg.
  const InstallationAngles angles = InstallationFromMatrix(DeckFromSensor({185 * kDeg, 40 * kDeg, 1 * kDeg}));
  EXPECT_NEAR(angles.roll_rad, 1 * kDeg, 1e-14);
  EXPECT_NEAR(angles.azimuth_rad, 185 * kDeg, 1e-14);
  EXPECT_NEAR(angles.elevation_rad, 40 * kDeg, 1e-14);
}

TEST(Extraction, RangesAreHeading0To360PitchPlusMinus90RollPlusMinus180) {
  std::mt19937_64 rng(20130315);
  std::uniform_real_distribution<double> heading(-720 * kDeg, 720 * kDeg);
  std::uniform_real_distribution<double> pitch(-90 * kDeg, 90 * kDeg);
  std::uniform_real_distribution<double> roll(-540 * kDeg, 540 * kDeg);
  for (int i = 0; i < 20000; ++i) {
    const ShipAttitudeAngles in{heading(rng), pitch(rng), roll(rng)};
    const Mat3 R = DpFromDeck(in);
    const ShipAttitudeAngles out = ShipAttitudeFromMatrix(R);
    ASSERT_GE(out.heading_rad, 0.0);
    ASSERT_LT(out.heading_rad, 2 * kPi);
    ASSERT_GE(out.pitch_rad, -kPi / 2);
    ASSERT_LE(out.pitch_rad, kPi / 2);
    ASSERT_GT(out.roll_rad, -kPi);
    ASSERT_LE(out.roll_rad, kPi);
    ASSERT_THAT(DpFromDeck(out), RotationNear(R, 1e-6)) << "case " << i;
    // Away from the pole the angles themselves come back (modulo the wraps).
    if (std::abs(in.pitch_rad) < 89 * kDeg) {
      ASSERT_NEAR(WrapPi(out.heading_rad - in.heading_rad), 0.0, 1e-12);
      ASSERT_NEAR(out.pitch_rad, in.pitch_rad, 1e-12);
      ASSERT_NEAR(WrapPi(out.roll_rad - in.roll_rad), 0.0, 1e-12);
    }
  }
}

TEST(Extraction, RollOfExactly180IsReportedAsPlus180) {
  EXPECT_DOUBLE_EQ(ShipAttitudeFromMatrix(DpFromDeck({0.5, 0.1, -kPi})).roll_rad, kPi);
  EXPECT_DOUBLE_EQ(ShipAttitudeFromMatrix(DpFromDeck({0.5, 0.1, kPi})).roll_rad, kPi);
}

TEST(Extraction, HeadingJustBelow360StaysBelow360) {
  const double heading = 2 * kPi - 1e-12;
  const double out = ShipAttitudeFromMatrix(DpFromDeck({heading, 0, 0})).heading_rad;
  EXPECT_LT(out, 2 * kPi);
  EXPECT_NEAR(WrapPi(out - heading), 0.0, 1e-14);
}

TEST(Extraction, WellBehavedNearPlusMinus90Elevation) {
  for (double elevation_deg : {89.9, 89.999, 89.99999, -89.9, -89.999, -89.99999}) {
    const InstallationAngles in{123 * kDeg, elevation_deg * kDeg, 17 * kDeg};
    const Mat3 R = DeckFromSensor(in);
    const EulerAzElRoll e = EulerFromMatrix(R);
    EXPECT_FALSE(e.gimbal_lock) << elevation_deg;
    EXPECT_NEAR(e.b_rad, in.elevation_rad, 1e-12) << elevation_deg;
    // Rounding in R is ~1e-16 absolute; a and c degrade only as 1e-16 / cos(b).
    const double tolerance = 1e-15 / std::cos(in.elevation_rad);
    EXPECT_NEAR(e.a_rad, in.azimuth_rad, tolerance) << elevation_deg;
    EXPECT_NEAR(e.c_rad, in.roll_rad, tolerance) << elevation_deg;
  }
}

TEST(Extraction, ExactlyAtTheZenithFlagsGimbalLockAndStillReconstructs) {
  for (double elevation : {kPi / 2, -kPi / 2}) {
    const Mat3 R = MatrixFromEuler(40 * kDeg, elevation, 25 * kDeg);
    const EulerAzElRoll e = EulerFromMatrix(R);
    EXPECT_TRUE(e.gimbal_lock);
    EXPECT_EQ(e.c_rad, 0.0);
    EXPECT_THAT(MatrixFromEuler(e.a_rad, e.b_rad, e.c_rad), RotationNear(R, 1e-6));
  }
}

TEST(Camera, StarJustAboveTheBoresightImagesAboveThePrincipalPoint) {
  // A1 with design angles on a level ship at the paper's dock heading.
  CameraConfig camera_config;  // Table 1, A1
  const PinholeCamera camera(camera_config);
  const Mat3 R_dp_from_deck = DpFromDeck({46.4746 * kDeg, 0, 0});
  const Mat3 R_deck_from_sensor = DeckFromSensor({185 * kDeg, 40 * kDeg, 0});
  const Mat3 R_dp_from_sensor = R_dp_from_deck * R_deck_from_sensor;
  const AzimuthElevation boresight = AzElFromVector(R_dp_from_sensor.col(0));

  const Vec3 above_dp = UnitVectorFromAzEl(boresight.azimuth_rad, boresight.elevation_rad + 0.5 * kDeg);
  const Projection above = camera.SensorToPixel(R_dp_from_sensor.transpose() * above_dp);
  ASSERT_EQ(above.status, ProjectionStatus::kOk);
  EXPECT_LT(above.pixel.row_px, camera_config.principal_point_row_px - 50.0);
  EXPECT_NEAR(above.pixel.col_px, camera_config.principal_point_col_px, 1e-6);

  // A star further clockwise in azimuth (seen from above) is to the image right.
  const Vec3 right_dp = UnitVectorFromAzEl(boresight.azimuth_rad + 0.5 * kDeg, boresight.elevation_rad);
  const Projection right = camera.SensorToPixel(R_dp_from_sensor.transpose() * right_dp);
  ASSERT_EQ(right.status, ProjectionStatus::kOk);
  EXPECT_GT(right.pixel.col_px, camera_config.principal_point_col_px + 20.0);
}

TEST(RotationAngle, SignAwareForQuaternions) {
  const Quat q(Eigen::AngleAxisd(0.001, Vec3(1, 2, 3).normalized()));
  const Quat minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_NEAR(RotationAngleBetween(q, minus_q), 0.0, 1e-15);
  EXPECT_NEAR(RotationAngleBetween(Quat::Identity(), q), 0.001, 1e-15);
  EXPECT_NEAR(RotationAngleBetween(Mat3::Identity(), q.toRotationMatrix()), 0.001, 1e-15);
}

TEST(RotationAngle, AccurateNear180Degrees) {
  const Mat3 R = Eigen::AngleAxisd(kPi - 1e-6, Vec3(0, 1, 0)).toRotationMatrix();
  EXPECT_NEAR(RotationAngleBetween(Mat3::Identity(), R), kPi - 1e-6, 1e-9);
}

TEST(NearestRotation, RestoresOrthonormality) {
  Mat3 M = DeckFromSensor({1.0, 0.5, 0.2});
  M(0, 1) += 1e-6;
  EXPECT_FALSE(IsRotation(M, 1e-9));
  const Mat3 R = NearestRotation(M);
  EXPECT_TRUE(IsRotation(R, 1e-12));
  EXPECT_THAT(R, RotationNear(DeckFromSensor({1.0, 0.5, 0.2}), 0.5));
}

}  // namespace
}  // namespace astrodeck
