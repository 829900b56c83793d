#include "astrodeck/core/cramer_rao.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace astrodeck {
namespace {

constexpr double kInvSqrtPi = 0.56418958354775628;  // 1 / sqrt(pi)

// Pixel window [lo, hi] (clipped to [0, size - 1]) of a PSF centred at `centre`.
bool Window(double centre, double radius, int size, int* lo, int* hi) {
  *lo = static_cast<int>(std::max(std::floor(centre - radius + 0.5), 0.0));
  *hi = static_cast<int>(std::min(std::floor(centre + radius + 0.5), size - 1.0));
  return *lo <= *hi;
}

// One axis of the pixel-integrated Gaussian: fraction[p] in pixel p of [lo, hi] and its
// derivative with respect to the centre, d fraction / d centre.
void AxisProfile(double centre, int lo, int hi, double scale, std::vector<double>* fraction,
                 std::vector<double>* derivative) {
  const std::size_t n = static_cast<std::size_t>(hi - lo + 1);
  fraction->resize(n);
  derivative->resize(n);
  double u = (lo - 0.5 - centre) * scale;
  double edge_erf = std::erf(u), edge_exp = std::exp(-u * u);
  for (std::size_t i = 0; i < n; ++i) {
    u = (lo + static_cast<double>(i) + 0.5 - centre) * scale;
    const double next_erf = std::erf(u), next_exp = std::exp(-u * u);
    (*fraction)[i] = 0.5 * (next_erf - edge_erf);
    (*derivative)[i] = -kInvSqrtPi * scale * (next_exp - edge_exp);
    edge_erf = next_erf;
    edge_exp = next_exp;
  }
}

Eigen::Matrix<double, 2, 3> PixelFromDirection(const PinholeCamera& camera, const Vec3& w_sensor, bool* ok) {
  constexpr double kH = 1e-7;  // rad: the directions are unit vectors
  Eigen::Matrix<double, 2, 3> A;
  *ok = true;
  for (int a = 0; a < 3; ++a) {
    Vec3 step = Vec3::Zero();
    step[a] = kH;
    const Projection plus = camera.SensorToPixel(w_sensor + step);
    const Projection minus = camera.SensorToPixel(w_sensor - step);
    if (plus.status == ProjectionStatus::kBehindCamera || minus.status == ProjectionStatus::kBehindCamera) {
      *ok = false;
      return A;
    }
    A(0, a) = (plus.pixel.col_px - minus.pixel.col_px) / (2 * kH);
    A(1, a) = (plus.pixel.row_px - minus.pixel.row_px) / (2 * kH);
  }
  return A;
}

Mat3 Symmetric(const Mat3& M) { return 0.5 * (M + M.transpose()); }

}  // namespace

Mat2 StarPositionInformation(const StarTrack* tracks, std::size_t track_count, double transparency,
                             const ImagingConfig& imaging, double exposure_s, int width_px, int height_px) {
  assert(imaging.Validate().empty() && exposure_s > 0.0 && width_px > 0 && height_px > 0);
  const double sigma = imaging.psf_sigma_px;
  const double radius = kPsfWindowSigmas * sigma;
  // The star's box: every track's ends, widened by the PSF window.
  double col_min = 1e300, col_max = -1e300, row_min = 1e300, row_max = -1e300, flux = 0.0;
  for (std::size_t t = 0; t < track_count; ++t) {
    for (const PixelCoord& p : {tracks[t].start, tracks[t].end}) {
      col_min = std::min(col_min, p.col_px);
      col_max = std::max(col_max, p.col_px);
      row_min = std::min(row_min, p.row_px);
      row_max = std::max(row_max, p.row_px);
    }
    flux += tracks[t].electrons * transparency;
  }
  int box_col_lo, box_col_hi, box_row_lo, box_row_hi;
  if (!(flux > 0.0) || !Window(0.5 * (col_min + col_max), 0.5 * (col_max - col_min) + radius, width_px, &box_col_lo, &box_col_hi) ||
      !Window(0.5 * (row_min + row_max), 0.5 * (row_max - row_min) + radius, height_px, &box_row_lo, &box_row_hi)) {
    return Mat2::Zero();
  }
  const int box_cols = box_col_hi - box_col_lo + 1, box_rows = box_row_hi - box_row_lo + 1;
  const std::size_t box_size = static_cast<std::size_t>(box_cols) * static_cast<std::size_t>(box_rows);
  std::vector<double> mu(box_size, 0.0), d_col(box_size, 0.0), d_row(box_size, 0.0);
  std::vector<double> col_fraction, col_derivative, row_fraction, row_derivative;
  const double scale = 1.0 / (sigma * std::sqrt(2.0));
  // The renderer's sub-steps (render.cpp AddTrack): equal shares at the midpoints of at most
  // kMaxBlurStepPx long intervals.
  for (std::size_t t = 0; t < track_count; ++t) {
    const StarTrack& track = tracks[t];
    const double dx = track.end.col_px - track.start.col_px, dy = track.end.row_px - track.start.row_px;
    const long steps = std::max(1L, static_cast<long>(std::ceil(std::hypot(dx, dy) / kMaxBlurStepPx)));
    const double step_electrons = track.electrons * transparency / static_cast<double>(steps);
    for (long i = 0; i < steps; ++i) {
      const double f = (static_cast<double>(i) + 0.5) / static_cast<double>(steps);
      const double col = track.start.col_px + f * dx, row = track.start.row_px + f * dy;
      int c_lo, c_hi, r_lo, r_hi;
      if (!Window(col, radius, width_px, &c_lo, &c_hi) || !Window(row, radius, height_px, &r_lo, &r_hi)) continue;
      AxisProfile(col, c_lo, c_hi, scale, &col_fraction, &col_derivative);
      AxisProfile(row, r_lo, r_hi, scale, &row_fraction, &row_derivative);
      for (int r = r_lo; r <= r_hi; ++r) {
        const std::size_t ri = static_cast<std::size_t>(r - r_lo);
        const std::size_t base = static_cast<std::size_t>(r - box_row_lo) * static_cast<std::size_t>(box_cols);
        for (int c = c_lo; c <= c_hi; ++c) {
          const std::size_t ci = static_cast<std::size_t>(c - c_lo);
          const std::size_t k = base + static_cast<std::size_t>(c - box_col_lo);
          mu[k] += step_electrons * col_fraction[ci] * row_fraction[ri];
          d_col[k] += step_electrons * col_derivative[ci] * row_fraction[ri];
          d_row[k] += step_electrons * col_fraction[ci] * row_derivative[ri];
        }
      }
    }
  }
  const double background = (imaging.sky_background_e_per_px_per_s + imaging.dark_current_e_per_px_per_s) * exposure_s;
  const double fixed_variance =
      imaging.read_noise_e * imaging.read_noise_e + imaging.gain_e_per_adu * imaging.gain_e_per_adu / 12.0;
  Mat3 fisher = Mat3::Zero();  // (col, row, flux)
  for (std::size_t k = 0; k < box_size; ++k) {
    const double expected = background + mu[k];
    if (expected > imaging.full_well_e) continue;  // clipped: no information
    const Vec3 gradient(d_col[k], d_row[k], mu[k] / flux);
    fisher += gradient * gradient.transpose() / (expected + fixed_variance);
  }
  if (!(fisher(2, 2) > 0.0)) return Mat2::Zero();
  return fisher.topLeftCorner<2, 2>() - fisher.topRightCorner<2, 1>() * fisher.bottomLeftCorner<1, 2>() / fisher(2, 2);
}

Mat3 StarAttitudeInformation(const PinholeCamera& camera, const PixelCoord& pixel, const Mat2& position_information,
                             double seeing_rad) {
  const double det = position_information.determinant();
  if (!(det > 0.0) || !std::isfinite(det)) return Mat3::Zero();
  const Vec3 w_sensor = camera.PixelToSensor(pixel).normalized();
  bool ok = false;
  const Eigen::Matrix<double, 2, 3> A = PixelFromDirection(camera, w_sensor, &ok);
  if (!ok) return Mat3::Zero();
  const Mat2 C = position_information.inverse() +
                 seeing_rad * seeing_rad * A * (Mat3::Identity() - w_sensor * w_sensor.transpose()) * A.transpose();
  // The rotation error d moves the direction by w x d (to first order; the sign does not
  // change the information).
  const Eigen::Matrix<double, 2, 3> B = A * Skew(w_sensor);
  return Symmetric(B.transpose() * C.inverse() * B);
}

Mat3 FusedAttitudeBound(const std::vector<HeadBoundInput>& heads, const Mat3& reference_covariance_deck) {
  assert(!heads.empty());
  Mat3 information_deck = Mat3::Zero();
  for (const HeadBoundInput& head : heads) {
    const Mat3& R = head.R_deck_from_sensor;
    const Mat3 G = head.common_covariance_sensor + R.transpose() * head.common_covariance_deck * R;
    const Mat3 F = Symmetric((Mat3::Identity() + head.information_sensor * G).inverse() * head.information_sensor);
    information_deck += R * F * R.transpose();
  }
  return Symmetric(information_deck.inverse()) + reference_covariance_deck;
}

Mat3 FusedStarWeightedCovariance(const std::vector<HeadBoundInput>& heads, const Mat3& reference_covariance_deck) {
  assert(!heads.empty());
  Mat3 information_deck = Mat3::Zero();
  for (const HeadBoundInput& head : heads) {
    information_deck += head.R_deck_from_sensor * head.information_sensor * head.R_deck_from_sensor.transpose();
  }
  const Mat3 P_stars = Symmetric(information_deck.inverse());
  Mat3 common = Mat3::Zero();
  for (const HeadBoundInput& head : heads) {
    const Mat3& R = head.R_deck_from_sensor;
    const Mat3 I_deck = R * head.information_sensor * R.transpose();
    const Mat3 G_deck = R * head.common_covariance_sensor * R.transpose() + head.common_covariance_deck;
    common += I_deck * G_deck * I_deck;
  }
  return Symmetric(P_stars + P_stars * common * P_stars) + reference_covariance_deck;
}

Mat3 CalibrationBound(const std::vector<double>& times_s, const std::vector<Mat3>& informations_sensor,
                      const Vec3& mount_sigma_rad, double correlation_time_s) {
  assert(!times_s.empty() && times_s.size() == informations_sensor.size() && correlation_time_s > 0.0);
  const Eigen::Index n = static_cast<Eigen::Index>(times_s.size());
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  const Vec3 mount_variance = mount_sigma_rad.cwiseProduct(mount_sigma_rad);
  for (Eigen::Index i = 0; i < n; ++i) {
    S.block<3, 3>(3 * i, 3 * i) = Symmetric(informations_sensor[static_cast<std::size_t>(i)].inverse());
    for (Eigen::Index j = 0; j < n; ++j) {
      const double rho = std::exp(-std::abs(times_s[static_cast<std::size_t>(i)] - times_s[static_cast<std::size_t>(j)]) /
                                  correlation_time_s);
      for (int a = 0; a < 3; ++a) S(3 * i + a, 3 * j + a) += mount_variance[a] * rho;
    }
  }
  Eigen::MatrixXd A(3 * n, 3);
  for (Eigen::Index i = 0; i < n; ++i) A.block<3, 3>(3 * i, 0) = Mat3::Identity();
  const Eigen::MatrixXd X = S.llt().solve(A);
  const Mat3 information = A.transpose() * X;
  return Symmetric(information.inverse());
}

}  // namespace astrodeck
