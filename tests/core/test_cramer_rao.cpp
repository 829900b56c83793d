// Cramer-Rao bounds (core/cramer_rao.hpp) against their closed-form limits: a bright star's
// centroid (Poisson only), a faint one on a bright sky, a trail across and along, the star's
// information about the attitude, the fused bound of several heads and a calibration from
// correlated frames.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

#include "astrodeck/core/cramer_rao.hpp"

namespace astrodeck {
namespace {

// A detector with only the star's own shot noise (no sky, dark, read noise; a fine ADC).
ImagingConfig ShotNoiseOnly(double psf_sigma_px) {
  ImagingConfig imaging;
  imaging.psf_sigma_px = psf_sigma_px;
  imaging.sky_background_e_per_px_per_s = 0.0;
  imaging.dark_current_e_per_px_per_s = 0.0;
  imaging.read_noise_e = 0.0;
  imaging.gain_e_per_adu = 1e-3;
  imaging.full_well_e = 1e8;
  return imaging;
}

Mat2 PointInformation(const ImagingConfig& imaging, double electrons, double col = 100.3, double row = 90.7) {
  const StarTrack star{{col, row}, {col, row}, electrons};
  return StarPositionInformation(&star, 1, 1.0, imaging, 0.1, 256, 256);
}

TEST(StarPositionBound, BrightStarIsFluxOverPixelatedVariance) {
  // Shot noise only: the information per axis is F / (sigma^2 + 1/12) for a PSF much wider
  // than a pixel (the pixel's box adds 1/12 px^2 to the variance).
  const double sigma = 3.0, flux = 1e6;
  const Mat2 I = PointInformation(ShotNoiseOnly(sigma), flux);
  const double expected = flux / (sigma * sigma + 1.0 / 12.0);
  EXPECT_NEAR(I(0, 0), expected, 0.005 * expected);
  EXPECT_NEAR(I(1, 1), expected, 0.005 * expected);
  EXPECT_NEAR(I(0, 1), 0.0, 1e-3 * expected);
}

TEST(StarPositionBound, FaintStarOnBrightSkyFollowsTheBackgroundLimit) {
  // Background-limited: I = F^2 sum (dg/dx)^2 / b -> F^2 / (8 pi sigma^4 b).
  ImagingConfig imaging = ShotNoiseOnly(3.0);
  imaging.sky_background_e_per_px_per_s = 1e6;  // 1e5 e per pixel in 0.1 s
  const double flux = 1000.0, background = 1e5;
  const Mat2 I = PointInformation(imaging, flux);
  const double expected = flux * flux / (8.0 * M_PI * std::pow(3.0, 4) * background);
  EXPECT_NEAR(I(0, 0), expected, 0.02 * expected);
  // Read noise adds to every pixel's variance, so it can only lower the information.
  imaging.read_noise_e = 200.0;
  EXPECT_LT(PointInformation(imaging, flux)(0, 0), 0.8 * I(0, 0));
}

TEST(StarPositionBound, TrailKeepsItsWidthButLosesAlongItsLength) {
  const ImagingConfig imaging = ShotNoiseOnly(0.8);
  const double flux = 1e5;
  const Mat2 point = PointInformation(imaging, flux);
  const StarTrack trail{{80.2, 90.4}, {100.2, 90.4}, flux};  // 20 px along the columns
  const Mat2 I = StarPositionInformation(&trail, 1, 1.0, imaging, 0.1, 256, 256);
  EXPECT_NEAR(I(1, 1), point(1, 1), 0.03 * point(1, 1));  // across: the PSF's width
  EXPECT_LT(I(0, 0), 0.1 * point(0, 0));                 // along: only the trail's ends tell
  // The same trail given in two pieces is the same star.
  const StarTrack pieces[2] = {{{80.2, 90.4}, {90.2, 90.4}, flux / 2}, {{90.2, 90.4}, {100.2, 90.4}, flux / 2}};
  const Mat2 split = StarPositionInformation(pieces, 2, 1.0, imaging, 0.1, 256, 256);
  EXPECT_NEAR(split(0, 0), I(0, 0), 0.01 * I(0, 0));
  EXPECT_NEAR(split(1, 1), I(1, 1), 0.01 * I(1, 1));
}

// The expected electrons of `tracks` shifted by (dx, dy), times `scale`, in pixel (c, r): the
// renderer's sub-steps, written out again here without the derivatives.
double Expected(const std::vector<StarTrack>& tracks, double dx, double dy, double scale, double sigma, int c, int r) {
  double mu = 0.0;
  const double k = 1.0 / (sigma * std::sqrt(2.0));
  for (const StarTrack& t : tracks) {
    const double lx = t.end.col_px - t.start.col_px, ly = t.end.row_px - t.start.row_px;
    const long steps = std::max(1L, static_cast<long>(std::ceil(std::hypot(lx, ly) / kMaxBlurStepPx)));
    for (long i = 0; i < steps; ++i) {
      const double f = (i + 0.5) / static_cast<double>(steps);
      const double x = t.start.col_px + f * lx + dx, y = t.start.row_px + f * ly + dy;
      const double fx = 0.5 * (std::erf((c + 0.5 - x) * k) - std::erf((c - 0.5 - x) * k));
      const double fy = 0.5 * (std::erf((r + 0.5 - y) * k) - std::erf((r - 0.5 - y) * k));
      mu += scale * t.electrons / static_cast<double>(steps) * fx * fy;
    }
  }
  return mu;
}

TEST(StarPositionBound, MatchesABruteForceFisherWithTheFluxUnknown) {
  // An uneven trail (three quarters of the light in its first half) on a sky with read noise,
  // starting off the image's left edge: part of its light is cut off, so the position and the
  // flux are correlated and the Schur complement matters.
  ImagingConfig imaging = ShotNoiseOnly(0.9);
  imaging.sky_background_e_per_px_per_s = 2000.0;
  imaging.read_noise_e = 10.0;
  imaging.gain_e_per_adu = 2.0;
  const std::vector<StarTrack> tracks = {{{-2.0, 50.2}, {2.8, 52.6}, 3000.0}, {{2.8, 52.6}, {7.6, 55.0}, 1000.0}};
  const Mat2 I = StarPositionInformation(tracks.data(), tracks.size(), 1.0, imaging, 0.1, 128, 128);
  // Finite differences of the expected image; variance b + mu + read^2 + gain^2 / 12.
  const double background = 200.0, fixed = 100.0 + 4.0 / 12.0, h = 1e-4;
  Mat3 fisher = Mat3::Zero();
  for (int r = 35; r < 70; ++r) {
    for (int c = 0; c < 25; ++c) {
      const double mu = Expected(tracks, 0, 0, 1, 0.9, c, r);
      const Vec3 g((Expected(tracks, h, 0, 1, 0.9, c, r) - Expected(tracks, -h, 0, 1, 0.9, c, r)) / (2 * h),
                   (Expected(tracks, 0, h, 1, 0.9, c, r) - Expected(tracks, 0, -h, 1, 0.9, c, r)) / (2 * h),
                   (Expected(tracks, 0, 0, 1 + h, 0.9, c, r) - Expected(tracks, 0, 0, 1 - h, 0.9, c, r)) / (2 * h * 4000.0));
      fisher += g * g.transpose() / (background + mu + fixed);
    }
  }
  const Mat2 known_flux = fisher.topLeftCorner<2, 2>();
  const Mat2 expected = known_flux - fisher.topRightCorner<2, 1>() * fisher.bottomLeftCorner<1, 2>() / fisher(2, 2);
  EXPECT_TRUE(I.isApprox(expected, 1e-5)) << I << "\nexpected\n" << expected;
  // Knowing the flux would tell more across the edge: the unknown flux costs information.
  EXPECT_LT(I(0, 0), 0.99 * known_flux(0, 0));
}

TEST(StarPositionBound, SaturatedOrCloudedStarsCarryNothing) {
  ImagingConfig imaging = ShotNoiseOnly(0.8);
  // A core above full well gives nothing, but its wings still do.
  imaging.full_well_e = 1e4;
  const Mat2 clipped = PointInformation(imaging, 1e6);
  EXPECT_GT(clipped(0, 0), 0.0);
  EXPECT_LT(clipped(0, 0), 0.5 * PointInformation(ShotNoiseOnly(0.8), 1e6)(0, 0));
  imaging.sky_background_e_per_px_per_s = 1e3;  // 100 e per pixel in 0.1 s: every pixel clips
  imaging.full_well_e = 10.0;
  EXPECT_EQ(PointInformation(imaging, 1e5).norm(), 0.0);
  const StarTrack star{{50.0, 50.0}, {50.0, 50.0}, 1e5};
  EXPECT_EQ(StarPositionInformation(&star, 1, 0.0, ShotNoiseOnly(0.8), 0.1, 256, 256).norm(), 0.0);
  // Transparency scales the flux: half the light, half the information (shot noise only).
  const Mat2 clear = StarPositionInformation(&star, 1, 1.0, ShotNoiseOnly(0.8), 0.1, 256, 256);
  const Mat2 half = StarPositionInformation(&star, 1, 0.5, ShotNoiseOnly(0.8), 0.1, 256, 256);
  EXPECT_NEAR(half(0, 0), 0.5 * clear(0, 0), 1e-9 * clear(0, 0));
}

CameraConfig TestCamera() {
  CameraConfig camera;  // defaults: the bundled 1024 x 1024, 8 deg field
  return camera;
}

TEST(StarAttitudeBound, BoresightStarConstrainsTheTwoCrossAxesOnly) {
  const PinholeCamera camera(TestCamera());
  const double focal_px = camera.config().focal_length_mm / camera.config().pixel_pitch_mm;
  const PixelCoord centre{camera.config().principal_point_col_px, camera.config().principal_point_row_px};
  const double a = 4.0;  // px^-2: 0.5 px 1 sigma
  const Mat3 I = StarAttitudeInformation(camera, centre, a * Mat2::Identity(), 0.0);
  EXPECT_NEAR(I(0, 0), 0.0, 1e-6 * a * focal_px * focal_px);  // about the line of sight: nothing
  EXPECT_NEAR(I(1, 1), a * focal_px * focal_px, 1e-5 * a * focal_px * focal_px);
  EXPECT_NEAR(I(2, 2), a * focal_px * focal_px, 1e-5 * a * focal_px * focal_px);
  // Seeing adds its variance to the centroid's, in angle.
  const double seeing = 3.0 * kArcsecToRad;
  const Mat3 with_seeing = StarAttitudeInformation(camera, centre, a * Mat2::Identity(), seeing);
  const double expected = 1.0 / (1.0 / (a * focal_px * focal_px) + seeing * seeing);
  EXPECT_NEAR(with_seeing(1, 1), expected, 1e-5 * expected);
  // Off axis, against the image motion of a small attitude error worked out from the camera
  // model: R_true = R_est exp([d]x) moves the star's direction to exp(-[d]x) w.
  const PixelCoord corner{900.0, 120.0};
  const Vec3 w = camera.PixelToSensor(corner);
  const Mat3 off = StarAttitudeInformation(camera, corner, a * Mat2::Identity(), 0.0);
  Eigen::Matrix<double, 2, 3> B;
  for (int k = 0; k < 3; ++k) {
    const Vec3 d = 1e-7 * Vec3::Unit(k);
    const Projection plus = camera.SensorToPixel(ExpRotation(-d) * w), minus = camera.SensorToPixel(ExpRotation(d) * w);
    B(0, k) = (plus.pixel.col_px - minus.pixel.col_px) / 2e-7;
    B(1, k) = (plus.pixel.row_px - minus.pixel.row_px) / 2e-7;
  }
  const Mat3 expected_off = a * B.transpose() * B;
  EXPECT_TRUE(off.isApprox(expected_off, 1e-5)) << off << "\nexpected\n" << expected_off;
  EXPECT_EQ(StarAttitudeInformation(camera, corner, Mat2::Zero(), seeing).norm(), 0.0);
}

// A head's star information: stars within `radius` of the boresight, 1" each.
Mat3 HeadInformation(int stars, double radius_deg, std::mt19937& rng) {
  std::uniform_real_distribution<double> offset(-radius_deg * kDegToRad, radius_deg * kDegToRad);
  const double weight = 1.0 / std::pow(kArcsecToRad, 2);
  Mat3 I = Mat3::Zero();
  for (int i = 0; i < stars; ++i) {
    const Vec3 w = Vec3(1.0, offset(rng), offset(rng)).normalized();
    I += weight * (Mat3::Identity() - w * w.transpose());
  }
  return I;
}

// A1 astern and A2 to port, 50 stars each, no common errors yet.
std::vector<HeadBoundInput> TwoHeads(unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<HeadBoundInput> heads(2);
  heads[0].R_deck_from_sensor = DeckFromSensor({185.0 * kDegToRad, 39.0 * kDegToRad, 0.0});
  heads[1].R_deck_from_sensor = DeckFromSensor({275.0 * kDegToRad, 35.0 * kDegToRad, 0.0});
  for (HeadBoundInput& head : heads) head.information_sensor = HeadInformation(50, 4.0, rng);
  return heads;
}

TEST(FusedBound, WithoutCommonErrorsItIsTheJointStarBound) {
  const std::vector<HeadBoundInput> heads = TwoHeads(3);
  const Mat3 joint = (heads[0].R_deck_from_sensor * heads[0].information_sensor * heads[0].R_deck_from_sensor.transpose() +
                      heads[1].R_deck_from_sensor * heads[1].information_sensor * heads[1].R_deck_from_sensor.transpose())
                         .inverse();
  EXPECT_TRUE(FusedAttitudeBound(heads, Mat3::Zero()).isApprox(joint, 1e-9));
  EXPECT_TRUE(FusedStarWeightedCovariance(heads, Mat3::Zero()).isApprox(joint, 1e-9));
  const Mat3 reference = 1e-10 * Mat3::Identity();
  EXPECT_TRUE(FusedAttitudeBound(heads, reference).isApprox(joint + reference, 1e-9));
}

TEST(FusedBound, CommonErrorsAreWeighedOutByTheBoundNotByTheStarWeights) {
  std::vector<HeadBoundInput> heads = TwoHeads(4);
  // Head 0 moves in its mount: 60" about its boresight, 7" across; head 1 has a 0.1 s clock
  // error at 0.1 deg/s about the deck's bow axis.
  heads[0].common_covariance_sensor = Vec3(60.0, 7.0, 7.0).cwiseProduct(Vec3(60.0, 7.0, 7.0)).asDiagonal();
  heads[0].common_covariance_sensor *= kArcsecToRad * kArcsecToRad;
  const Vec3 alignment = Vec3(0.1 * kDegToRad * 0.1, 0.0, 0.0);
  heads[1].common_covariance_deck = alignment * alignment.transpose();
  const Mat3 bound = FusedAttitudeBound(heads, Mat3::Zero());
  const Mat3 weighted = FusedStarWeightedCovariance(heads, Mat3::Zero());
  // The bound is never above what the star-weighted solve achieves: weighted - bound >= 0.
  const Eigen::SelfAdjointEigenSolver<Mat3> difference(weighted - bound);
  EXPECT_GT(difference.eigenvalues().minCoeff(), -1e-12 * bound.norm());
  // Each head alone: the bound with both is below either.
  for (int k = 0; k < 2; ++k) {
    const Mat3 alone = FusedAttitudeBound({heads[static_cast<std::size_t>(k)]}, Mat3::Zero());
    const Eigen::SelfAdjointEigenSolver<Mat3> gain(alone - bound);
    EXPECT_GT(gain.eigenvalues().minCoeff(), 0.0);
  }
  // One head alone is its stars' covariance plus its common error, moved to deck axes.
  const Mat3& R = heads[0].R_deck_from_sensor;
  const Mat3 single = R * (heads[0].information_sensor.inverse() + heads[0].common_covariance_sensor) * R.transpose();
  EXPECT_TRUE(FusedAttitudeBound({heads[0]}, Mat3::Zero()).isApprox(single, 1e-7));
  // And the time alignment's error (deck axes) adds to it as it is.
  const Mat3& R1 = heads[1].R_deck_from_sensor;
  const Mat3 single1 = R1 * heads[1].information_sensor.inverse() * R1.transpose() + heads[1].common_covariance_deck;
  EXPECT_TRUE(FusedAttitudeBound({heads[1]}, Mat3::Zero()).isApprox(single1, 1e-7));
}

TEST(CalibrationBound, IndependentFramesAverageAndCorrelatedOnesDoNot) {
  const int n = 100;
  std::vector<double> times(n);
  std::vector<Mat3> informations(n);
  const Vec3 star_sigma(20.0 * kArcsecToRad, 1.0 * kArcsecToRad, 1.0 * kArcsecToRad);
  for (int i = 0; i < n; ++i) {
    times[static_cast<std::size_t>(i)] = 0.1 * i;
    informations[static_cast<std::size_t>(i)] = star_sigma.cwiseProduct(star_sigma).cwiseInverse().asDiagonal();
  }
  const Vec3 mount(60.0 * kArcsecToRad, 7.0 * kArcsecToRad, 5.0 * kArcsecToRad);
  // No mount motion: the stars' bound over N frames.
  const Mat3 still = CalibrationBound(times, informations, Vec3::Zero(), 2.0);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(still(a, a), star_sigma[a] * star_sigma[a] / n, 1e-9 * still(a, a));
  // Mount motion much faster than the frames: independent, (star^2 + mount^2) / N.
  const Mat3 fast = CalibrationBound(times, informations, mount, 1e-6);
  for (int a = 0; a < 3; ++a) {
    const double expected = (star_sigma[a] * star_sigma[a] + mount[a] * mount[a]) / n;
    EXPECT_NEAR(fast(a, a), expected, 1e-6 * expected);
  }
  // Far slower than the session: one draw of the mount for all frames, mount^2 + star^2 / N.
  const Mat3 frozen = CalibrationBound(times, informations, mount, 1e7);
  for (int a = 0; a < 3; ++a) {
    const double expected = mount[a] * mount[a] + star_sigma[a] * star_sigma[a] / n;
    EXPECT_NEAR(frozen(a, a), expected, 1e-4 * expected);
  }
  // A 2 s correlation over a 10 s session: in between (a few independent frames).
  const Mat3 paper = CalibrationBound(times, informations, mount, 2.0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(paper(a, a), fast(a, a));
    EXPECT_LT(paper(a, a), frozen(a, a));
  }
}

}  // namespace
}  // namespace astrodeck
