// Pinhole model (paper eq. 4) on the paper's Table 1 sensors.
#include <gtest/gtest.h>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/testing/rotation_matchers.hpp"

namespace astrodeck {
namespace {

using testing::DirectionNear;

CameraConfig TableOneA1() { return CameraConfig{}; }  // defaults are Table 1 A1

CameraConfig TableOneA2() {
  CameraConfig config;
  config.focal_length_mm = 94.948;
  config.principal_point_col_px = 508.235;
  config.principal_point_row_px = 460.915;
  return config;
}

TEST(Camera, TableOneSensorsHaveAn8Point02DegreeField) {
  for (const CameraConfig& config : {TableOneA1(), TableOneA2()}) {
    const PinholeCamera camera(config);
    EXPECT_NEAR(camera.FieldOfViewWidthRad() * kRadToDeg, 8.02, 0.005);
    EXPECT_NEAR(camera.FieldOfViewHeightRad() * kRadToDeg, 8.02, 0.005);
    EXPECT_NEAR(camera.PlateScaleArcsecPerPx(), 28.24, 0.02);
  }
}

TEST(Camera, PrincipalPointIsTheBoresight) {
  const PinholeCamera camera(TableOneA1());
  EXPECT_THAT(camera.PixelToSensor({512.556, 497.985}), DirectionNear(Vec3(1, 0, 0), 1e-9));
}

TEST(Camera, MatchesPaperEquation4) {
  const CameraConfig config = TableOneA2();
  const PinholeCamera camera(config);
  const double col = 900.25, row = 100.75;
  const double f = config.focal_length_mm, D = config.pixel_pitch_mm;
  const Vec3 expected(f, -(row - config.principal_point_row_px) * D,
                      (col - config.principal_point_col_px) * D);
  const Vec3 w = camera.PixelToSensor({col, row});
  EXPECT_NEAR(w.norm(), 1.0, 1e-15);
  EXPECT_THAT(w, DirectionNear(expected, 1e-9));
  EXPECT_GT(w.y(), 0.0);  // row above cy: image up
  EXPECT_GT(w.z(), 0.0);  // col right of cx: image right
}

TEST(Camera, PixelToVectorAndBackRoundTrips) {
  CameraConfig distorted = TableOneA1();
  distorted.distortion = {0.8, -3.0, 10.0, 2e-4, -3e-4};
  for (const CameraConfig& config : {TableOneA1(), distorted}) {
    const PinholeCamera camera(config);
    for (double col = -0.49; col < 1023.5; col += 63.7) {
      for (double row = -0.49; row < 1023.5; row += 58.3) {
        const Projection back = camera.SensorToPixel(camera.PixelToSensor({col, row}));
        ASSERT_EQ(back.status, ProjectionStatus::kOk);
        ASSERT_NEAR(back.pixel.col_px, col, 1e-8);
        ASSERT_NEAR(back.pixel.row_px, row, 1e-8);
      }
    }
  }
}

TEST(Camera, PositiveRadialDistortionPushesStarsOutward) {
  CameraConfig config = TableOneA1();
  const PinholeCamera pinhole(config);
  config.distortion.k1 = 0.5;
  const PinholeCamera distorted(config);
  const Vec3 w = Vec3(1.0, 0.05, 0.05).normalized();  // toward the upper right corner
  const Projection a = pinhole.SensorToPixel(w);
  const Projection b = distorted.SensorToPixel(w);
  EXPECT_GT(b.pixel.col_px, a.pixel.col_px + 0.5);  // k1 r^3 f / D = 0.91 px here
  EXPECT_LT(b.pixel.row_px, a.pixel.row_px - 0.5);
}

TEST(Camera, RejectsDirectionsBehindOrOutsideTheField) {
  const PinholeCamera camera(TableOneA1());
  EXPECT_EQ(camera.SensorToPixel(Vec3(-1, 0, 0)).status, ProjectionStatus::kBehindCamera);
  EXPECT_EQ(camera.SensorToPixel(Vec3(0, 1, 0)).status, ProjectionStatus::kBehindCamera);
  // 5 deg off-axis is outside a 4 deg half field.
  EXPECT_EQ(camera.SensorToPixel(Vec3(1, 0, std::tan(5 * kDegToRad))).status,
            ProjectionStatus::kOutsideImage);
  EXPECT_EQ(camera.SensorToPixel(Vec3(1, 0, std::tan(3.5 * kDegToRad))).status,
            ProjectionStatus::kOk);
}

}  // namespace
}  // namespace astrodeck
