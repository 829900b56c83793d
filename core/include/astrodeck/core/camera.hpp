// Pinhole star-camera model (paper eqs. 4-5) with optional OpenCV-style distortion.
//
// Frames: sensor frame X = boresight, Y = image up (toward smaller row), Z = image right
// (toward larger column); see core/frames.hpp. Pixels are (column, row), centres at integer
// coordinates, row 0 at the top. For an undistorted camera a star imaged at (col, row) has
//
//   w_sensor = [f, -(row - cy) D, (col - cx) D] / norm
//
// with f the focal length and D the pixel pitch, both in mm.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "astrodeck/core/config.hpp"
#include "astrodeck/core/frames.hpp"

namespace astrodeck {

struct PixelCoord {
  double col_px = 0.0;
  double row_px = 0.0;
};

enum class ProjectionStatus {
  kOk,
  kBehindCamera,  // angle from the boresight >= 90 deg
  kOutsideImage,  // projects, but outside [-0.5, size - 0.5)
};

struct Projection {
  ProjectionStatus status = ProjectionStatus::kBehindCamera;
  PixelCoord pixel;  // valid unless kBehindCamera
};

class PinholeCamera {
 public:
  // `config` must satisfy config.Validate().empty(); asserted in debug builds.
  explicit PinholeCamera(const CameraConfig& config);

  // Unit vector in the sensor frame of the ray through `pixel`. Distortion is removed by
  // iteration (converges to < 1e-10 px for the distortion levels Validate() accepts).
  Vec3 PixelToSensor(const PixelCoord& pixel) const;

  // Pixel of direction `w_sensor` (need not be unit length).
  Projection SensorToPixel(const Vec3& w_sensor) const;

  bool Contains(const PixelCoord& pixel) const;

  // Full field of view across the image width / height, and the diagonal, in radians.
  double FieldOfViewWidthRad() const;
  double FieldOfViewHeightRad() const;
  double FieldOfViewDiagonalRad() const;
  // Angle subtended by one pixel at the principal point, in arcsec.
  double PlateScaleArcsecPerPx() const;

  const CameraConfig& config() const { return config_; }

 private:
  // Normalised image coordinates (x right, y down) <-> distorted ones.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d Undistort(const Eigen::Vector2d& xy_distorted) const;

  CameraConfig config_;
  double focal_px_;  // focal length in pixels, f / D
};

}  // namespace astrodeck
