// Image formation: PSF integration and centroids, flux, motion blur and streaks, the detector
// noise model, saturation, hot pixels, transparency, output formats, validation, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/render.hpp"

namespace astrodeck {
namespace {

// Expected values only, no hot pixels; sky, dark and bias at their defaults (subtracted).
ImagingConfig NoiselessConfig() {
  ImagingConfig config;
  config.noise = false;
  config.hot_pixel_count = 0;
  return config;
}

// The uniform level of a frame without objects, in ADU.
double BackgroundAdu(const ImagingConfig& config, double exposure_s) {
  return config.bias_adu +
         (config.sky_background_e_per_px_per_s + config.dark_current_e_per_px_per_s) * exposure_s /
             config.gain_e_per_adu;
}

RenderInput SmallFrame(int width = 64, int height = 64) {
  RenderInput input;
  input.width_px = width;
  input.height_px = height;
  return input;
}

StarTrack StillStar(double col, double row, double electrons) {
  return {{col, row}, {col, row}, electrons};
}

cv::Mat AsDouble(const cv::Mat& image) {
  cv::Mat out;
  image.convertTo(out, CV_64F);
  return out;
}

// Background-subtracted intensity moments over pixels [col_lo, col_hi] x [row_lo, row_hi].
struct Moments {
  double flux = 0.0;
  double col = 0.0;
  double row = 0.0;
  double var_col = 0.0;
  double var_row = 0.0;
  double cov = 0.0;
  // Variance along a unit direction (u_col, u_row).
  double VarianceAlong(double u_col, double u_row) const {
    return u_col * u_col * var_col + 2.0 * u_col * u_row * cov + u_row * u_row * var_row;
  }
};

Moments Measure(const cv::Mat& image, double background, int col_lo, int col_hi, int row_lo,
                int row_hi) {
  const cv::Mat values = AsDouble(image);
  Moments m;
  double s_c = 0, s_r = 0, s_cc = 0, s_rr = 0, s_cr = 0;
  for (int r = row_lo; r <= row_hi; ++r) {
    for (int c = col_lo; c <= col_hi; ++c) {
      const double w = values.at<double>(r, c) - background;
      m.flux += w;
      s_c += w * c;
      s_r += w * r;
      s_cc += w * c * c;
      s_rr += w * r * r;
      s_cr += w * c * r;
    }
  }
  m.col = s_c / m.flux;
  m.row = s_r / m.flux;
  m.var_col = s_cc / m.flux - m.col * m.col;
  m.var_row = s_rr / m.flux - m.row * m.row;
  m.cov = s_cr / m.flux - m.col * m.row;
  return m;
}

Moments MeasureAround(const cv::Mat& image, double background, double col, double row, int half) {
  const int c = static_cast<int>(std::lround(col));
  const int r = static_cast<int>(std::lround(row));
  return Measure(image, background, c - half, c + half, r - half, r + half);
}

RenderedFrame Render(const RenderInput& input, const ImagingConfig& config, std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  return RenderFrame(input, config, rng);
}

double PixelFraction1D(double offset, double sigma) {
  return 0.5 * (std::erf((offset + 0.5) / (sigma * std::sqrt(2.0))) -
                std::erf((offset - 0.5) / (sigma * std::sqrt(2.0))));
}

// ---- PSF and centroids -------------------------------------------------------------------------

TEST(RenderPsf, CentroidWithin0Point02PxOfTruthAtManySubPixelPositions) {
  const ImagingConfig config = NoiselessConfig();
  const double background = BackgroundAdu(config, 0.1);
  std::mt19937_64 positions(2024);
  std::uniform_real_distribution<double> offset(-0.5, 0.5);
  std::vector<std::pair<double, double>> truths;
  for (int i = 0; i < 88; ++i) truths.emplace_back(32.0 + offset(positions), 30.0 + offset(positions));
  // Half-pixel offsets, where the nearest pixel (and so the window) flips.
  for (double d : {0.5, -0.5, 0.4999, -0.4999, 0.5001, -0.5001}) {
    truths.emplace_back(32.0 + d, 30.0 + 0.25);
    truths.emplace_back(32.0 - 0.125, 30.0 + d);
  }
  ASSERT_EQ(truths.size(), 100u);
  double worst = 0.0;
  for (const auto& [col, row] : truths) {
    RenderInput input = SmallFrame();
    input.stars = {StillStar(col, row, 2.0e5)};
    const RenderedFrame frame = Render(input, config);
    ASSERT_EQ(frame.saturated_pixels, 0);
    const Moments m = MeasureAround(frame.image, background, col, row, 4);
    EXPECT_NEAR(m.col, col, 0.02) << "truth (" << col << ", " << row << ")";
    EXPECT_NEAR(m.row, row, 0.02) << "truth (" << col << ", " << row << ")";
    worst = std::max({worst, std::abs(m.col - col), std::abs(m.row - row)});
  }
  RecordProperty("worst_centroid_error_px", std::to_string(worst));
}

TEST(RenderPsf, IntegratedOverThePixelNotPointSampled) {
  ImagingConfig config = NoiselessConfig();
  config.sky_background_e_per_px_per_s = 0.0;
  config.dark_current_e_per_px_per_s = 0.0;
  config.bias_adu = 0.0;
  config.gain_e_per_adu = 2.0;
  const double electrons = 4.0e5;
  RenderInput input = SmallFrame();
  input.stars = {StillStar(20.0, 25.0, electrons)};
  const cv::Mat image = AsDouble(Render(input, config).image);
  const double sigma = config.psf_sigma_px;
  const double centre_integrated = electrons / 2.0 * std::pow(PixelFraction1D(0.0, sigma), 2);
  const double centre_point_sampled = electrons / 2.0 / (2.0 * kPi * sigma * sigma);
  // The two models differ by 13% at sigma 0.8 px; the rendered centre pixel is the integral.
  ASSERT_GT(centre_point_sampled / centre_integrated, 1.1);
  EXPECT_NEAR(image.at<double>(25, 20) / centre_integrated, 1.0, 1e-3);
  const double side = electrons / 2.0 * PixelFraction1D(0.0, sigma) * PixelFraction1D(1.0, sigma);
  EXPECT_NEAR(image.at<double>(25, 21) / side, 1.0, 1e-3);
  EXPECT_NEAR(image.at<double>(24, 20) / side, 1.0, 1e-3);
  // Second moment of a pixel-integrated Gaussian: sigma^2 + 1/12 per axis.
  const Moments m = MeasureAround(Render(input, config).image, 0.0, 20.0, 25.0, 6);
  EXPECT_NEAR(m.var_col, sigma * sigma + 1.0 / 12.0, 0.01);
  EXPECT_NEAR(m.var_row, sigma * sigma + 1.0 / 12.0, 0.01);
}

TEST(RenderFlux, ImageMinusBackgroundSumsToElectronsOverGain) {
  const ImagingConfig config = NoiselessConfig();
  const double background = BackgroundAdu(config, 0.1);
  for (const StarTrack& star : {StillStar(31.3, 30.8, 1.0e5), StillStar(30.5, 29.5, 3.0e4),
                                StarTrack{{26.2, 33.1}, {33.9, 28.4}, 2.0e5}}) {
    RenderInput input = SmallFrame();
    input.stars = {star};
    const RenderedFrame frame = Render(input, config);
    ASSERT_EQ(frame.saturated_pixels, 0);
    const Moments m = Measure(frame.image, background, 10, 53, 10, 53);
    EXPECT_NEAR(m.flux / (star.electrons / config.gain_e_per_adu), 1.0, 0.005)
        << "star at (" << star.start.col_px << ", " << star.start.row_px << ")";
  }
}

TEST(RenderFlux, StarAtTheImageEdgeLosesTheChargeOutside) {
  ImagingConfig config = NoiselessConfig();
  config.sky_background_e_per_px_per_s = 0.0;
  config.dark_current_e_per_px_per_s = 0.0;
  config.bias_adu = 0.0;
  RenderInput input = SmallFrame();
  input.stars = {StillStar(-0.5, 30.0, 1.0e5)};  // on the left edge of column 0: half inside
  const Moments m = Measure(Render(input, config).image, 0.0, 0, 10, 20, 40);
  EXPECT_NEAR(m.flux / (1.0e5 / config.gain_e_per_adu), 0.5, 0.005);
}

// ---- motion blur and streaks -------------------------------------------------------------------

TEST(RenderMotionBlur, BlurredStarCentroidIsTheTrackMidpoint) {
  const ImagingConfig config = NoiselessConfig();
  const double background = BackgroundAdu(config, 0.1);
  std::mt19937_64 draws(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const double angle = 2.0 * kPi * unit(draws);
    const double length = 1.0 + 4.0 * unit(draws);  // a few pixels
    const double mid_col = 32.0 + unit(draws) - 0.5;
    const double mid_row = 32.0 + unit(draws) - 0.5;
    const double half_col = 0.5 * length * std::cos(angle);
    const double half_row = 0.5 * length * std::sin(angle);
    RenderInput input = SmallFrame();
    input.stars = {{{mid_col - half_col, mid_row - half_row},
                    {mid_col + half_col, mid_row + half_row},
                    2.0e5}};
    const Moments m = MeasureAround(Render(input, config).image, background, mid_col, mid_row, 8);
    EXPECT_NEAR(m.col, mid_col, 0.02);
    EXPECT_NEAR(m.row, mid_row, 0.02);
    const double along = m.VarianceAlong(std::cos(angle), std::sin(angle));
    EXPECT_NEAR(along, length * length / 12.0 + 0.64 + 1.0 / 12.0, 0.02) << "length " << length;
  }
}

TEST(RenderStreak, SatelliteStreakCentroidIsItsMidpointAndItsLengthShows) {
  const ImagingConfig config = NoiselessConfig();
  const double background = BackgroundAdu(config, 0.1);
  const PixelCoord start{20.3, 40.7};
  const PixelCoord end{44.1, 28.2};
  const double length = std::hypot(end.col_px - start.col_px, end.row_px - start.row_px);
  const double u_col = (end.col_px - start.col_px) / length;
  const double u_row = (end.row_px - start.row_px) / length;
  RenderInput input = SmallFrame();
  input.false_objects = {{FalseObject::Kind::kSatelliteStreak, start, end, 1.0e6}};
  const RenderedFrame frame = Render(input, config);
  ASSERT_EQ(frame.saturated_pixels, 0);
  const Moments m = Measure(frame.image, background, 14, 50, 22, 47);
  EXPECT_NEAR(m.col, 0.5 * (start.col_px + end.col_px), 0.02);
  EXPECT_NEAR(m.row, 0.5 * (start.row_px + end.row_px), 0.02);
  // A uniform segment of length L smeared by the PSF and the pixel: L^2 / 12 + sigma^2 + 1/12
  // along it, sigma^2 + 1/12 across it.
  const double psf_var = config.psf_sigma_px * config.psf_sigma_px + 1.0 / 12.0;
  EXPECT_NEAR(m.VarianceAlong(u_col, u_row) / (length * length / 12.0 + psf_var), 1.0, 0.01);
  EXPECT_NEAR(m.VarianceAlong(-u_row, u_col), psf_var, 0.02);
  EXPECT_NEAR(m.flux / (1.0e6 / config.gain_e_per_adu), 1.0, 0.005);
}

TEST(RenderStreak, TrackLeavingTheImageKeepsItsChargeDensity) {
  ImagingConfig config = NoiselessConfig();
  config.sky_background_e_per_px_per_s = 0.0;
  config.dark_current_e_per_px_per_s = 0.0;
  config.bias_adu = 0.0;
  RenderInput input = SmallFrame();
  // 1000 px long, horizontal; only columns [-0.5, 63.5] of it are in the image.
  input.false_objects = {{FalseObject::Kind::kSatelliteStreak, {-468.0, 32.0}, {532.0, 32.0}, 1.0e6}};
  const Moments m = Measure(Render(input, config).image, 0.0, 0, 63, 0, 63);
  EXPECT_NEAR(m.flux / (1.0e6 * 64.0 / 1000.0 / config.gain_e_per_adu), 1.0, 0.01);
}

TEST(RenderCosmicRay, DepositIsSharperThanThePsfAndNotDimmedByClouds) {
  ImagingConfig config = NoiselessConfig();
  config.sky_background_e_per_px_per_s = 0.0;
  config.dark_current_e_per_px_per_s = 0.0;
  config.bias_adu = 0.0;
  RenderInput input = SmallFrame();
  input.transparency = 0.0;
  input.false_objects = {{FalseObject::Kind::kCosmicRay, {12.0, 14.0}, {}, 2.0e4}};
  const cv::Mat image = AsDouble(Render(input, config).image);
  const double total = 2.0e4 / config.gain_e_per_adu;
  EXPECT_GT(image.at<double>(14, 12) / total, 0.85);  // a star's centre pixel holds 0.22
  EXPECT_NEAR(cv::sum(image)[0] / total, 1.0, 0.005);
  EXPECT_LE(cv::countNonZero(image > 0.02 * total), 5);
}

TEST(RenderEdgeCases, ObjectsOffTheImageOrInvalidLeaveTheFrameUntouched) {
  const ImagingConfig config = NoiselessConfig();
  RenderInput input = SmallFrame();
  const cv::Mat empty = Render(input, config).image;
  const double nan = std::nan("");
  input.stars = {StillStar(-50.0, 30.0, 1.0e6), StillStar(30.0, 1.0e300, 1.0e6),
                 StillStar(nan, 30.0, 1.0e6), StillStar(30.0, 30.0, -1.0e6),
                 StarTrack{{-1.0e9, -5.0e8}, {-1.0e9 + 1.0, 1.0e9}, 1.0e6}};  // passes left of it
  input.false_objects = {{FalseObject::Kind::kCosmicRay, {100.0, 100.0}, {}, 1.0e5}};
  const RenderedFrame frame = Render(input, config);
  EXPECT_EQ(cv::countNonZero(frame.image != empty), 0);
  EXPECT_EQ(frame.saturated_pixels, 0);
}

// ---- noise ---------------------------------------------------------------------------------------

struct FrameStats {
  double mean = 0.0;
  double variance = 0.0;
  double min = 0.0;
};

FrameStats Stats(const cv::Mat& image) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  double min = 0.0;
  cv::minMaxLoc(image, &min);
  return {mean[0], stddev[0] * stddev[0], min};
}

TEST(RenderNoise, BlankFrameMeanAndVarianceMatchTheDetectorModel) {
  ImagingConfig config;
  config.hot_pixel_count = 0;
  for (double exposure_s : {0.1, 10.0}) {  // Poisson (22 e) and Gaussian (2200 e) shot noise
    RenderInput input = SmallFrame(512, 512);
    input.exposure_s = exposure_s;
    const FrameStats stats = Stats(Render(input, config).image);
    const double g = config.gain_e_per_adu;
    const double electrons =
        (config.sky_background_e_per_px_per_s + config.dark_current_e_per_px_per_s) * exposure_s;
    const double variance =
        (electrons + config.read_noise_e * config.read_noise_e) / (g * g) + 1.0 / 12.0;  // + rounding
    // The mean is known to sqrt(variance / N) ~ 0.01-0.05 ADU.
    EXPECT_NEAR(stats.mean, config.bias_adu + electrons / g, 0.2) << "exposure " << exposure_s;
    EXPECT_NEAR(stats.variance / variance, 1.0, 0.03) << "exposure " << exposure_s;
  }
}

TEST(RenderNoise, LowLevelShotNoiseIsPoissonNotGaussian) {
  ImagingConfig config;
  config.hot_pixel_count = 0;
  config.read_noise_e = 0.0;
  config.gain_e_per_adu = 1.0;
  config.bias_adu = 100.0;
  config.sky_background_e_per_px_per_s = 30.0;
  config.dark_current_e_per_px_per_s = 0.0;
  RenderInput input = SmallFrame(512, 512);  // mean 3 e per pixel
  const cv::Mat image = Render(input, config).image;
  const FrameStats stats = Stats(image);
  EXPECT_EQ(stats.min, 100.0);  // a Gaussian would put 2% of pixels below the bias
  EXPECT_NEAR(stats.mean - 100.0, 3.0, 0.02);
  EXPECT_NEAR(stats.variance / 3.0, 1.0, 0.02);
  const double pixels = 512.0 * 512.0;
  EXPECT_NEAR(cv::countNonZero(image == 100) / pixels / std::exp(-3.0), 1.0, 0.04);
  EXPECT_NEAR(cv::countNonZero(image == 101) / pixels / (3.0 * std::exp(-3.0)), 1.0, 0.03);
}

TEST(RenderNoise, StarPixelsGetShotNoiseOnTheirTotal) {
  // Many frames of one star: the centre pixel's variance is (E + sky + dark + read^2) / g^2.
  ImagingConfig config;
  config.hot_pixel_count = 0;
  const double electrons = 2.0e4;  // centre pixel ~4400 e: Gaussian regime
  RenderInput input = SmallFrame(16, 16);
  input.stars = {StillStar(8.0, 8.0, electrons)};
  std::mt19937_64 rng(5);
  std::vector<double> centre, wing;
  for (int i = 0; i < 4000; ++i) {
    const cv::Mat image = RenderFrame(input, config, rng).image;
    centre.push_back(image.at<std::uint16_t>(8, 8));
    wing.push_back(image.at<std::uint16_t>(8, 10));  // ~500 e: exact Poisson regime
  }
  const double sigma = config.psf_sigma_px;
  const double g = config.gain_e_per_adu;
  const double bg = (config.sky_background_e_per_px_per_s + config.dark_current_e_per_px_per_s) * 0.1;
  for (const auto& [values, fraction] :
       {std::make_pair(&centre, std::pow(PixelFraction1D(0.0, sigma), 2)),
        std::make_pair(&wing, PixelFraction1D(0.0, sigma) * PixelFraction1D(2.0, sigma))}) {
    double mean = 0.0, sq = 0.0;
    for (double v : *values) mean += v;
    mean /= static_cast<double>(values->size());
    for (double v : *values) sq += (v - mean) * (v - mean);
    const double variance = sq / static_cast<double>(values->size() - 1);
    const double e = electrons * fraction + bg;
    EXPECT_NEAR(mean, config.bias_adu + e / g, 0.1 + 4.0 * std::sqrt(variance / 4000.0));
    EXPECT_NEAR(variance / ((e + config.read_noise_e * config.read_noise_e) / (g * g) + 1.0 / 12.0),
                1.0, 0.08);
  }
}

// ---- saturation ---------------------------------------------------------------------------------

TEST(RenderSaturation, BrightStarClipsAtFullWellFaintStarDoesNot) {
  ImagingConfig config;
  config.hot_pixel_count = 0;
  RenderInput input = SmallFrame();
  input.stars = {StillStar(30.2, 31.7, StarElectrons(config, -1.0, 1.0, input.exposure_s))};
  const RenderedFrame bright = Render(input, config);
  double max = 0.0;
  cv::minMaxLoc(bright.image, nullptr, &max);
  // Full well (60000 ADU + bias) comes before the ADC's top code at gain 2; read noise
  // (6 ADU rms) is added after the clip.
  const double full_well_adu = config.full_well_e / config.gain_e_per_adu + config.bias_adu;
  ASSERT_LT(full_well_adu, 65535.0);
  EXPECT_NEAR(max, full_well_adu, 40.0);
  EXPECT_GT(bright.saturated_pixels, 4);
  EXPECT_LT(bright.saturated_pixels, 200);

  input.stars = {StillStar(30.2, 31.7, StarElectrons(config, 6.0, 1.0, input.exposure_s))};
  const RenderedFrame faint = Render(input, config);
  EXPECT_EQ(faint.saturated_pixels, 0);
  cv::minMaxLoc(faint.image, nullptr, &max);
  EXPECT_GT(max, BackgroundAdu(config, 0.1) + 200.0);  // but it is there
}

TEST(RenderSaturation, AdcTopCodeWhenItComesBeforeFullWell) {
  ImagingConfig config = NoiselessConfig();
  config.gain_e_per_adu = 1.0;  // full well 120000 e = 120200 ADU > 65535
  RenderInput input = SmallFrame();
  input.stars = {StillStar(30.0, 30.0, StarElectrons(config, 0.0, 1.0, input.exposure_s))};
  const RenderedFrame frame = Render(input, config);
  double max = 0.0;
  cv::minMaxLoc(frame.image, nullptr, &max);
  EXPECT_EQ(max, 65535.0);
  EXPECT_EQ(frame.saturated_pixels, cv::countNonZero(frame.image == 65535));
  EXPECT_GT(frame.saturated_pixels, 0);
}

// ---- hot pixels -----------------------------------------------------------------------------------

TEST(RenderHotPixels, SamePositionsOnFramesWithDifferentRngStatesWellAboveBackground) {
  ImagingConfig config;
  ASSERT_GT(config.hot_pixel_count, 0);
  const RenderInput input = SmallFrame(256, 256);
  const std::vector<cv::Point> hot = HotPixelPositions(config, 256, 256);
  ASSERT_EQ(hot.size(), static_cast<std::size_t>(config.hot_pixel_count));
  const double noise_adu = std::sqrt(22.0 + 144.0) / config.gain_e_per_adu;
  const double threshold = BackgroundAdu(config, 0.1) + 20.0 * noise_adu;
  std::set<std::pair<int, int>> expected;
  for (const cv::Point& p : hot) expected.insert({p.x, p.y});
  for (std::uint64_t seed : {11u, 12u}) {
    const cv::Mat image = Render(input, config, seed).image;
    std::set<std::pair<int, int>> found;
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        if (image.at<std::uint16_t>(r, c) > threshold) found.insert({c, r});
      }
    }
    EXPECT_EQ(found, expected) << "seed " << seed;
  }
}

TEST(RenderHotPixels, PositionsAreDistinctInsideAndDependOnSeedAndSize) {
  ImagingConfig config;
  config.hot_pixel_count = 500;
  const std::vector<cv::Point> a = HotPixelPositions(config, 100, 60);
  ASSERT_EQ(a.size(), 500u);
  std::set<std::pair<int, int>> distinct;
  for (const cv::Point& p : a) {
    EXPECT_TRUE(p.x >= 0 && p.x < 100 && p.y >= 0 && p.y < 60);
    distinct.insert({p.x, p.y});
  }
  EXPECT_EQ(distinct.size(), 500u);
  EXPECT_EQ(HotPixelPositions(config, 100, 60), a);
  EXPECT_NE(HotPixelPositions(config, 60, 100), a);
  config.hot_pixel_seed += 1;
  EXPECT_NE(HotPixelPositions(config, 100, 60), a);
  config.hot_pixel_count = 10000;  // more than the pixels: every pixel, once
  EXPECT_EQ(HotPixelPositions(config, 20, 10).size(), 200u);
}

// ---- transparency, output, validation, determinism ---------------------------------------------

TEST(RenderTransparency, ZeroLeavesNoStarHalfHalvesIt) {
  const ImagingConfig config = NoiselessConfig();
  RenderInput input = SmallFrame();
  const cv::Mat empty = Render(input, config).image;
  input.stars = {StillStar(20.4, 30.6, 1.0e5), StarTrack{{40.0, 40.0}, {44.0, 42.0}, 1.0e5}};
  input.false_objects = {{FalseObject::Kind::kSatelliteStreak, {5.0, 5.0}, {50.0, 10.0}, 1.0e5}};
  input.transparency = 0.0;
  EXPECT_EQ(cv::countNonZero(Render(input, config).image != empty), 0);

  const double background = BackgroundAdu(config, 0.1);
  input.false_objects.clear();
  input.transparency = 1.0;
  const double clear = Measure(Render(input, config).image, background, 10, 55, 20, 52).flux;
  input.transparency = 0.5;
  const double half = Measure(Render(input, config).image, background, 10, 55, 20, 52).flux;
  EXPECT_NEAR(half / clear, 0.5, 0.002);
}

TEST(RenderOutput, SixteenAndEightBitTypesAndRange) {
  ImagingConfig config;
  config.hot_pixel_count = 0;
  RenderInput input = SmallFrame();
  input.stars = {StillStar(30.0, 30.0, StarElectrons(config, 2.0, 1.0, 0.1))};
  EXPECT_EQ(Render(input, config).image.type(), CV_16UC1);

  config.gain_e_per_adu = 20.0;  // 8 bit: 255 ADU = ~5000 e above the bias
  config.bias_adu = 10.0;
  input.bit_depth = 8;
  const RenderedFrame frame = Render(input, config);
  ASSERT_EQ(frame.image.type(), CV_8UC1);
  EXPECT_EQ(frame.image.rows, 64);
  EXPECT_EQ(frame.image.cols, 64);
  double min = 0.0, max = 0.0;
  cv::minMaxLoc(frame.image, &min, &max);
  EXPECT_EQ(max, 255.0);  // the V = 2 star's core clips at the 8-bit top code
  EXPECT_EQ(frame.saturated_pixels, cv::countNonZero(frame.image == 255));
  EXPECT_GT(frame.saturated_pixels, 0);
  EXPECT_GE(min, 0.0);
  const double level = cv::mean(frame.image(cv::Rect(0, 0, 16, 16)))[0];
  EXPECT_NEAR(level, 10.0 + 22.0 / 20.0, 0.15);  // background, noisy, rounded
}

bool HasIssue(const ConfigIssues& issues, const std::string& key) {
  return std::any_of(issues.begin(), issues.end(),
                     [&](const ConfigIssue& issue) { return issue.key == key; });
}

TEST(RenderConfigValidate, DefaultsAreValid) { EXPECT_TRUE(ImagingConfig{}.Validate().empty()); }

TEST(RenderConfigValidate, NegativePsfSigmaNamesKeyValueAndRange) {
  ImagingConfig config;
  config.psf_sigma_px = -0.8;
  const ConfigIssues issues = config.Validate();
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "psf_sigma_px");
  EXPECT_EQ(issues[0].value, "-0.8");
  EXPECT_EQ(issues[0].allowed, "(0, 20] px");
}

TEST(RenderConfigValidate, RejectsEachBadValueWithItsKey) {
  ImagingConfig config;
  config.gain_e_per_adu = 0.0;
  config.read_noise_e = std::nan("");
  config.full_well_e = -1.0;
  config.sky_background_e_per_px_per_s = -5.0;
  config.dark_current_e_per_px_per_s = -1.0;
  config.zero_point_e_per_s = 0.0;
  config.hot_pixel_count = -3;
  config.hot_pixel_e_per_s = -1.0;
  config.bias_adu = 70000.0;
  config.extinction_mag_per_airmass = -0.1;
  const ConfigIssues issues = config.Validate();
  EXPECT_EQ(issues.size(), 10u);
  for (const char* key :
       {"gain_e_per_adu", "read_noise_e", "full_well_e", "sky_background_e_per_px_per_s",
        "dark_current_e_per_px_per_s", "zero_point_e_per_s", "hot_pixel_count",
        "hot_pixel_e_per_s", "bias_adu", "extinction_mag_per_airmass"}) {
    EXPECT_TRUE(HasIssue(issues, key)) << key;
  }
}

TEST(RenderDeterminism, SameSeedSameImageOtherSeedOtherImage) {
  ImagingConfig config;
  RenderInput input = SmallFrame(128, 96);
  input.stars = {StillStar(40.3, 50.1, 3.0e4), StarTrack{{80.0, 20.0}, {83.0, 22.0}, 1.0e4}};
  input.false_objects = {{FalseObject::Kind::kCosmicRay, {10.0, 10.0}, {}, 5.0e3}};
  const RenderedFrame a = Render(input, config, 42);
  const RenderedFrame b = Render(input, config, 42);
  EXPECT_EQ(cv::countNonZero(a.image != b.image), 0);
  EXPECT_EQ(a.saturated_pixels, b.saturated_pixels);
  EXPECT_GT(cv::countNonZero(a.image != Render(input, config, 43).image), 128 * 96 / 2);
  // Consecutive frames from one engine differ too.
  std::mt19937_64 rng(42);
  const cv::Mat first = RenderFrame(input, config, rng).image;
  EXPECT_EQ(cv::countNonZero(first != a.image), 0);
  EXPECT_GT(cv::countNonZero(RenderFrame(input, config, rng).image != first), 128 * 96 / 2);
}

TEST(RenderDeterminism, NoiselessFrameDoesNotUseTheEngine) {
  const ImagingConfig config = NoiselessConfig();
  std::mt19937_64 rng(3);
  const std::mt19937_64 before = rng;
  RenderInput input = SmallFrame();
  input.stars = {StillStar(30.0, 30.0, 1.0e4)};
  (void)RenderFrame(input, config, rng);
  EXPECT_TRUE(rng == before);
}

// ---- photometry ------------------------------------------------------------------------------------

TEST(StarElectrons, FiveMagnitudesIsAFactorOf100AndExposureScalesLinearly) {
  const ImagingConfig config;
  const double v6 = StarElectrons(config, 6.0, 1.0, 0.1);
  EXPECT_NEAR(StarElectrons(config, 1.0, 1.0, 0.1) / v6, 100.0, 1e-9);
  EXPECT_NEAR(StarElectrons(config, 6.0, 1.0, 0.3) / v6, 3.0, 1e-12);
  // V = 0 above the atmosphere in 1 s is the zero point.
  EXPECT_NEAR(StarElectrons(config, 0.0, 0.0, 1.0), config.zero_point_e_per_s, 1e-6);
  // The documented operating point: a V = 6 star gives ~6600 e in 0.1 s at the zenith.
  EXPECT_NEAR(v6, 2.0e6 * std::pow(10.0, -0.4 * 6.2), 1e-6);
}

TEST(StarElectrons, ExtinctionDimsByKMagnitudesPerAirmass) {
  const ImagingConfig config;
  const double ratio = StarElectrons(config, 5.0, 2.0, 0.1) / StarElectrons(config, 5.0, 1.0, 0.1);
  EXPECT_NEAR(ratio, std::pow(10.0, -0.4 * config.extinction_mag_per_airmass), 1e-12);
}

TEST(Airmass, KastenYoungValues) {
  EXPECT_NEAR(Airmass(90.0 * kDegToRad), 1.0, 5e-4);
  // Plane-parallel sec(z) is good at moderate zenith distances.
  EXPECT_NEAR(Airmass(30.0 * kDegToRad), 2.0, 0.01);
  EXPECT_NEAR(Airmass(60.0 * kDegToRad), 1.0 / std::sin(60.0 * kDegToRad), 0.002);
  // Far below sec(z) near the horizon: ~10.3 at 5 deg, ~38 at 0 deg.
  EXPECT_NEAR(Airmass(5.0 * kDegToRad), 10.3, 0.15);
  EXPECT_NEAR(Airmass(0.0), 37.9, 0.2);
}

TEST(Airmass, MonotonicAndFiniteAtAndBelowTheHorizon) {
  double previous = Airmass(90.0 * kDegToRad);
  for (double elevation_deg = 89.0; elevation_deg >= 0.0; elevation_deg -= 1.0) {
    const double x = Airmass(elevation_deg * kDegToRad);
    EXPECT_GT(x, previous) << elevation_deg;
    previous = x;
  }
  EXPECT_TRUE(std::isfinite(Airmass(-10.0 * kDegToRad)));
  EXPECT_EQ(Airmass(-10.0 * kDegToRad), Airmass(0.0));
}

}  // namespace
}  // namespace astrodeck
