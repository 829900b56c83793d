#include "astrodeck/core/camera.hpp"

#include <Eigen/LU>
#include <cassert>
#include <cmath>

namespace astrodeck {

PinholeCamera::PinholeCamera(const CameraConfig& config)
    : config_(config), focal_px_(config.focal_length_mm / config.pixel_pitch_mm) {
  assert(config.Validate().empty());
}

Eigen::Vector2d PinholeCamera::Distort(const Eigen::Vector2d& xy) const {
  const DistortionConfig& d = config_.distortion;
  const double x = xy.x();
  const double y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
          y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y};
}

Eigen::Vector2d PinholeCamera::Undistort(const Eigen::Vector2d& xy_distorted) const {
  const DistortionConfig& d = config_.distortion;
  if (d.IsZero()) return xy_distorted;
  // Newton on Distort(xy) = xy_distorted, starting from the distorted point; the model is
  // smooth and near identity over a star-camera field, so a few steps reach 1e-15.
  Eigen::Vector2d xy = xy_distorted;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const double x = xy.x();
    const double y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    const double dradial_dr2 = d.k1 + r2 * (2.0 * d.k2 + 3.0 * r2 * d.k3);
    Eigen::Matrix2d J;
    J(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * d.p1 * y + 6.0 * d.p2 * x;
    J(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
    J(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
    J(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
    const Eigen::Vector2d step = J.inverse() * (Distort(xy) - xy_distorted);
    xy -= step;
    if (step.lpNorm<Eigen::Infinity>() < 1e-16) break;
  }
  return xy;
}

Vec3 PinholeCamera::PixelToSensor(const PixelCoord& pixel) const {
  const Eigen::Vector2d xy_distorted((pixel.col_px - config_.principal_point_col_px) / focal_px_,
                                     (pixel.row_px - config_.principal_point_row_px) / focal_px_);
  const Eigen::Vector2d xy = Undistort(xy_distorted);
  // x is right (+Z sensor), y is down (-Y sensor).
  return Vec3(1.0, -xy.y(), xy.x()).normalized();
}

Projection PinholeCamera::SensorToPixel(const Vec3& w_sensor) const {
  Projection out;
  if (!(w_sensor.x() > 0.0)) {
    out.status = ProjectionStatus::kBehindCamera;
    return out;
  }
  const Eigen::Vector2d xy(w_sensor.z() / w_sensor.x(), -w_sensor.y() / w_sensor.x());
  const Eigen::Vector2d xy_distorted = Distort(xy);
  out.pixel.col_px = config_.principal_point_col_px + focal_px_ * xy_distorted.x();
  out.pixel.row_px = config_.principal_point_row_px + focal_px_ * xy_distorted.y();
  out.status = Contains(out.pixel) ? ProjectionStatus::kOk : ProjectionStatus::kOutsideImage;
  return out;
}

bool PinholeCamera::Contains(const PixelCoord& pixel) const {
  return pixel.col_px >= -0.5 && pixel.col_px < config_.width_px - 0.5 && pixel.row_px >= -0.5 &&
         pixel.row_px < config_.height_px - 0.5;
}

double PinholeCamera::FieldOfViewWidthRad() const {
  const Vec3 left = PixelToSensor({-0.5, config_.principal_point_row_px});
  const Vec3 right = PixelToSensor({config_.width_px - 0.5, config_.principal_point_row_px});
  return std::atan2(left.cross(right).norm(), left.dot(right));
}

double PinholeCamera::FieldOfViewHeightRad() const {
  const Vec3 top = PixelToSensor({config_.principal_point_col_px, -0.5});
  const Vec3 bottom = PixelToSensor({config_.principal_point_col_px, config_.height_px - 0.5});
  return std::atan2(top.cross(bottom).norm(), top.dot(bottom));
}

double PinholeCamera::FieldOfViewDiagonalRad() const {
  const Vec3 a = PixelToSensor({-0.5, -0.5});
  const Vec3 b = PixelToSensor({config_.width_px - 0.5, config_.height_px - 0.5});
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double PinholeCamera::PlateScaleArcsecPerPx() const { return std::atan(1.0 / focal_px_) * kRadToArcsec; }

}  // namespace astrodeck
