// Star extraction on simulated frames (core/render.hpp) with known truth: centroid accuracy
// against SNR (and against the Cramer-Rao bound), background gradients and moonlight glow,
// hot pixels (listed and learned), cosmic rays, saturation, streaks, bad input, completeness
// and false detections.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "astrodeck/core/extraction.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/render.hpp"

namespace astrodeck {
namespace {

constexpr double kExposureS = 0.1;  // RenderInput default

// ---- truth helpers ---------------------------------------------------------------------------

// Background variance per pixel, electrons^2: sky + dark shot noise plus read noise.
double BackgroundVarianceE(const ImagingConfig& imaging, double extra_background_e = 0.0) {
  return (imaging.sky_background_e_per_px_per_s + imaging.dark_current_e_per_px_per_s) * kExposureS +
         extra_background_e + imaging.read_noise_e * imaging.read_noise_e;
}

// Noise-equivalent area of the pixel-integrated Gaussian PSF, 4 pi (sigma^2 + 1/12).
double NoiseArea(const ImagingConfig& imaging) {
  return 4.0 * kPi * (imaging.psf_sigma_px * imaging.psf_sigma_px + 1.0 / 12.0);
}

// The truth SNR of a point source of `electrons`: S / sqrt(S + A var_background).
double TruthSnr(const ImagingConfig& imaging, double electrons, double extra_background_e = 0.0) {
  return electrons / std::sqrt(electrons + NoiseArea(imaging) * BackgroundVarianceE(imaging, extra_background_e));
}

// Electrons giving a truth SNR of `snr` (inverse of TruthSnr).
double ElectronsForSnr(const ImagingConfig& imaging, double snr, double extra_background_e = 0.0) {
  const double s2 = snr * snr;
  const double b = NoiseArea(imaging) * BackgroundVarianceE(imaging, extra_background_e);
  return 0.5 * (s2 + std::sqrt(s2 * s2 + 4.0 * s2 * b));
}

ExtractionConfig ConfigFor(const ImagingConfig& imaging) {
  ExtractionConfig config;
  config.psf_sigma_px = imaging.psf_sigma_px;
  config.gain_e_per_adu = imaging.gain_e_per_adu;
  return config;
}

StarTrack StillStar(double col, double row, double electrons) {
  return {{col, row}, {col, row}, electrons};
}

// Stars on a jittered grid (no blends): `count` cells of `spacing` px from `origin`.
std::vector<StarTrack> GridStars(int count, int columns, double spacing, double origin,
                                 const std::vector<double>& electrons, std::mt19937_64& layout) {
  std::uniform_real_distribution<double> jitter(-3.0, 3.0);
  std::vector<StarTrack> stars;
  for (int i = 0; i < count; ++i) {
    const double col = origin + spacing * (i % columns) + jitter(layout);
    const double row = origin + spacing * (i / columns) + jitter(layout);
    stars.push_back(StillStar(col, row, electrons[static_cast<std::size_t>(i) % electrons.size()]));
  }
  return stars;
}

PixelCoord Midpoint(const StarTrack& track) {
  return {0.5 * (track.start.col_px + track.end.col_px), 0.5 * (track.start.row_px + track.end.row_px)};
}

double Distance(const PixelCoord& a, const PixelCoord& b) {
  return std::hypot(a.col_px - b.col_px, a.row_px - b.row_px);
}

// For each truth position the index of the nearest detection within `radius` (or -1), and
// the number of detections matching no truth position.
struct Matching {
  std::vector<int> detection_of_truth;
  int matched = 0;
  int unmatched_detections = 0;
};

Matching Match(const std::vector<DetectedStar>& stars, const std::vector<PixelCoord>& truth,
               double radius) {
  Matching m;
  m.detection_of_truth.assign(truth.size(), -1);
  std::vector<bool> used(stars.size(), false);
  for (std::size_t t = 0; t < truth.size(); ++t) {
    double best = radius;
    for (std::size_t s = 0; s < stars.size(); ++s) {
      const double d = Distance(stars[s].centroid, truth[t]);
      if (d < best && !used[s]) {
        best = d;
        m.detection_of_truth[t] = static_cast<int>(s);
      }
    }
    if (m.detection_of_truth[t] >= 0) {
      used[static_cast<std::size_t>(m.detection_of_truth[t])] = true;
      ++m.matched;
    }
  }
  m.unmatched_detections = static_cast<int>(std::count(used.begin(), used.end(), false));
  return m;
}

std::vector<PixelCoord> TruthPositions(const std::vector<StarTrack>& stars) {
  std::vector<PixelCoord> truth;
  for (const StarTrack& s : stars) truth.push_back(Midpoint(s));
  return truth;
}

// Radial RMS centroid error of the matched truth stars, and the matched fraction.
struct Accuracy {
  double rms_px = 0.0;
  double detection_rate = 0.0;
  int matched = 0;
};

Accuracy MeasureAccuracy(const std::vector<DetectedStar>& stars, const std::vector<PixelCoord>& truth,
                         double radius = 1.5) {
  const Matching m = Match(stars, truth, radius);
  Accuracy a;
  double sum2 = 0.0;
  for (std::size_t t = 0; t < truth.size(); ++t) {
    const int s = m.detection_of_truth[t];
    if (s < 0) continue;
    const double d = Distance(stars[static_cast<std::size_t>(s)].centroid, truth[t]);
    sum2 += d * d;
  }
  a.matched = m.matched;
  a.rms_px = m.matched > 0 ? std::sqrt(sum2 / m.matched) : 0.0;
  a.detection_rate = static_cast<double>(m.matched) / static_cast<double>(truth.size());
  return a;
}

// Cramer-Rao bound (known flux and background) on the radial centroid error of a still star
// of `electrons` at (col, row): the pixel-integrated Gaussian PSF, Poisson + read noise.
double CramerRaoRadialPx(const ImagingConfig& imaging, double electrons, double col, double row) {
  const double s = imaging.psf_sigma_px;
  const double background_var = BackgroundVarianceE(imaging);
  auto fraction = [s](int p, double mu, double* d_mu) {
    const double hi = (p + 0.5 - mu) / s, lo = (p - 0.5 - mu) / s;
    *d_mu = (std::exp(-0.5 * lo * lo) - std::exp(-0.5 * hi * hi)) / (std::sqrt(2.0 * kPi) * s);
    return 0.5 * (std::erf(hi / std::sqrt(2.0)) - std::erf(lo / std::sqrt(2.0)));
  };
  double info_c = 0.0, info_r = 0.0;
  const int c0 = static_cast<int>(std::lround(col)), r0 = static_cast<int>(std::lround(row));
  for (int r = r0 - 6; r <= r0 + 6; ++r) {
    double dy;
    const double fy = fraction(r, row, &dy);
    for (int c = c0 - 6; c <= c0 + 6; ++c) {
      double dx;
      const double fx = fraction(c, col, &dx);
      const double var = electrons * fx * fy + background_var;
      info_c += std::pow(electrons * dx * fy, 2) / var;
      info_r += std::pow(electrons * fx * dy, 2) / var;
    }
  }
  return std::sqrt(1.0 / info_c + 1.0 / info_r);
}

RenderInput Input(int width, int height, std::vector<StarTrack> stars) {
  RenderInput input;
  input.width_px = width;
  input.height_px = height;
  input.stars = std::move(stars);
  return input;
}

bool NearAny(const PixelCoord& p, const std::vector<cv::Point>& points, double radius) {
  for (const cv::Point& q : points) {
    if (std::hypot(p.col_px - q.x, p.row_px - q.y) < radius) return true;
  }
  return false;
}

// ---- configuration and input -------------------------------------------------------------------

TEST(ExtractionConfig, DefaultsAreValid) {
  EXPECT_TRUE(ExtractionConfig{}.Validate().empty());
  EXPECT_TRUE(HotPixelLearnerConfig{}.Validate().empty());
}

TEST(ExtractionConfig, IssuesNameTheKeyAndRange) {
  ExtractionConfig config;
  config.threshold_sigma = 0.5;
  config.psf_sigma_px = std::nan("");
  config.min_area_px = 50;
  config.max_area_px = 10;
  config.background_tile_px = 4;
  config.background_row_step = 0;
  const ConfigIssues issues = config.Validate();
  std::set<std::string> keys;
  for (const ConfigIssue& issue : issues) keys.insert(issue.key);
  EXPECT_EQ(keys, (std::set<std::string>{"threshold_sigma", "psf_sigma_px", "max_area_px",
                                         "background_tile_px", "background_row_step"}));
  for (const ConfigIssue& issue : issues) {
    if (issue.key == "threshold_sigma") {
      EXPECT_EQ(issue.allowed, "[1.5, 1000] sigma");
    }
  }
  // An extractor with an invalid config refuses to run.
  const cv::Mat image(64, 64, CV_16UC1, cv::Scalar(100));
  EXPECT_EQ(ExtractStars(image, config).status, ExtractionStatus::kInvalidConfig);
}

TEST(ExtractionInput, EmptyImageIsBad) {
  const ExtractionResult result = ExtractStars(cv::Mat(), ExtractionConfig{});
  EXPECT_EQ(result.status, ExtractionStatus::kBadImage);
  EXPECT_EQ(result.reason, BadImageReason::kEmpty);
  EXPECT_TRUE(result.stars.empty());
}

TEST(ExtractionInput, WrongTypesAreBad) {
  for (const int type : {CV_16UC3, CV_8UC3, CV_32FC1, CV_16SC1}) {
    const cv::Mat image(64, 64, type, cv::Scalar::all(100));
    const ExtractionResult result = ExtractStars(image, ExtractionConfig{});
    EXPECT_EQ(result.status, ExtractionStatus::kBadImage) << type;
    EXPECT_EQ(result.reason, BadImageReason::kWrongType) << type;
  }
}

TEST(ExtractionInput, WrongSizeIsBad) {
  ExtractionConfig config;
  config.expected_width_px = 1024;
  config.expected_height_px = 1024;
  const cv::Mat image(1024, 1000, CV_16UC1, cv::Scalar(200));
  const ExtractionResult result = ExtractStars(image, config);
  EXPECT_EQ(result.status, ExtractionStatus::kBadImage);
  EXPECT_EQ(result.reason, BadImageReason::kWrongSize);
  const cv::Mat right(1024, 1024, CV_16UC1, cv::Scalar(200));
  EXPECT_TRUE(ExtractStars(right, config).Ok());
}

TEST(ExtractionInput, AllZeroImageIsOkWithoutStars) {
  const cv::Mat image = cv::Mat::zeros(512, 512, CV_16UC1);
  const ExtractionResult result = ExtractStars(image, ExtractionConfig{});
  EXPECT_TRUE(result.Ok());
  EXPECT_TRUE(result.stars.empty());
  EXPECT_EQ(result.candidates, 0);
  EXPECT_EQ(result.background_level_adu, 0.0);
}

TEST(ExtractionInput, SaturatedFrameIsBad) {
  cv::Mat image(256, 256, CV_16UC1, cv::Scalar(210));
  image(cv::Rect(0, 0, 256, 40)).setTo(65535);  // 15.6% of the frame at the top code
  const ExtractionResult result = ExtractStars(image, ExtractionConfig{});
  EXPECT_EQ(result.status, ExtractionStatus::kBadImage);
  EXPECT_EQ(result.reason, BadImageReason::kSaturated);
  EXPECT_EQ(result.saturated_pixels, 256 * 40);
  // A few saturated pixels (a bright star) are no reason to drop the frame.
  image.setTo(210);
  image(cv::Rect(100, 100, 5, 5)).setTo(65535);
  EXPECT_TRUE(ExtractStars(image, ExtractionConfig{}).Ok());
}

// ---- centroid accuracy -------------------------------------------------------------------------

TEST(CentroidAccuracy, NoiselessStarsHaveNoPixelPhaseBias) {
  ImagingConfig imaging;
  imaging.noise = false;
  imaging.hot_pixel_count = 0;
  std::mt19937_64 layout(3);
  const std::vector<StarTrack> stars = GridStars(64, 8, 48.0, 40.0, {5000.0}, layout);
  std::mt19937_64 rng(1);
  const RenderedFrame frame = RenderFrame(Input(420, 420, stars), imaging, rng);
  for (const bool fit : {false, true}) {
    ExtractionConfig config = ConfigFor(imaging);
    config.gaussian_fit = fit;
    const ExtractionResult result = ExtractStars(frame.image, config);
    ASSERT_TRUE(result.Ok());
    const std::vector<PixelCoord> truth = TruthPositions(stars);
    const Matching m = Match(result.stars, truth, 1.0);
    ASSERT_EQ(m.matched, 64);
    double worst = 0.0;
    for (std::size_t t = 0; t < truth.size(); ++t) {
      worst = std::max(worst, Distance(result.stars[static_cast<std::size_t>(m.detection_of_truth[t])].centroid, truth[t]));
    }
    // Rounding to integer ADU (gain 2 e/ADU) alone moves a 5000 e star by ~1e-3 px; weights
    // as narrow as the spot (centroid_weight_scale 1) would give ~0.01 px.
    EXPECT_LT(worst, 0.005) << "gaussian_fit " << fit;
  }
}

TEST(CentroidAccuracy, ThreeHundredStarsAtSnr50To100Within005PxRms) {
  const ImagingConfig imaging;  // noise, hot pixels
  std::mt19937_64 layout(11);
  std::uniform_real_distribution<double> snr(50.0, 100.0);
  std::vector<double> electrons;
  for (int i = 0; i < 300; ++i) electrons.push_back(ElectronsForSnr(imaging, snr(layout)));
  const std::vector<StarTrack> stars = GridStars(300, 20, 48.0, 40.0, electrons, layout);
  const std::vector<cv::Point> hot = HotPixelPositions(imaging, 1024, 1024);
  std::mt19937_64 rng(5);
  const RenderedFrame frame = RenderFrame(Input(1024, 1024, stars), imaging, rng);
  const std::vector<PixelCoord> truth = TruthPositions(stars);

  for (const bool fit : {false, true}) {
    ExtractionConfig config = ConfigFor(imaging);
    config.gaussian_fit = fit;
    const ExtractionResult result = ExtractStars(frame.image, config, hot);
    ASSERT_TRUE(result.Ok());
    const Accuracy accuracy = MeasureAccuracy(result.stars, truth);
    std::printf("SNR 50-100, gaussian_fit %d: RMS %.4f px over %d stars\n", fit, accuracy.rms_px,
                accuracy.matched);
    EXPECT_EQ(accuracy.matched, 300);
    EXPECT_LT(accuracy.rms_px, 0.05) << "gaussian_fit " << fit;
    // Every truth star's electrons, SNR and peak are measured without bias.
    const Matching m = Match(result.stars, truth, 1.5);
    std::vector<double> flux_ratio, snr_ratio;
    for (std::size_t t = 0; t < truth.size(); ++t) {
      const DetectedStar& star = result.stars[static_cast<std::size_t>(m.detection_of_truth[t])];
      ASSERT_TRUE(star.flux_e.has_value());
      flux_ratio.push_back(*star.flux_e / stars[t].electrons);
      snr_ratio.push_back(star.snr / TruthSnr(imaging, stars[t].electrons));
      EXPECT_FALSE(star.saturated);
      EXPECT_FALSE(star.elongated);
      EXPECT_EQ(star.method, fit ? CentroidMethod::kGaussianFit : CentroidMethod::kWeighted);
    }
    std::sort(flux_ratio.begin(), flux_ratio.end());
    std::sort(snr_ratio.begin(), snr_ratio.end());
    EXPECT_NEAR(flux_ratio[150], 1.0, 0.02);
    EXPECT_NEAR(snr_ratio[150], 1.0, 0.1);
  }
}

// The curve of centroid error against SNR (docs/extraction.md): 300 stars per SNR value.
TEST(CentroidAccuracy, ErrorCurveAgainstSnrApproachesTheCramerRaoBound) {
  const ImagingConfig imaging;
  const std::vector<double> snrs = {5, 10, 20, 50, 100, 200, 500};
  std::printf("\n| SNR | electrons | detected | RMS error (px) | RMS, Gaussian fit (px) | Cramer-Rao (px) |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|\n");
  double previous_rms = 1e9;
  for (std::size_t k = 0; k < snrs.size(); ++k) {
    const double electrons = ElectronsForSnr(imaging, snrs[k]);
    std::mt19937_64 layout(100 + k);
    const std::vector<StarTrack> stars = GridStars(300, 20, 48.0, 40.0, {electrons}, layout);
    std::mt19937_64 rng(200 + k);
    const RenderedFrame frame = RenderFrame(Input(1024, 1024, stars), imaging, rng);
    const std::vector<cv::Point> hot = HotPixelPositions(imaging, 1024, 1024);
    const std::vector<PixelCoord> truth = TruthPositions(stars);
    ExtractionConfig config = ConfigFor(imaging);
    const ExtractionResult result = ExtractStars(frame.image, config, hot);
    config.gaussian_fit = true;
    const ExtractionResult fitted = ExtractStars(frame.image, config, hot);
    ASSERT_TRUE(result.Ok());
    const Accuracy a = MeasureAccuracy(result.stars, truth);
    const Accuracy f = MeasureAccuracy(fitted.stars, truth);
    double crlb2 = 0.0;
    for (const PixelCoord& p : truth) crlb2 += std::pow(CramerRaoRadialPx(imaging, electrons, p.col_px, p.row_px), 2);
    const double crlb = std::sqrt(crlb2 / static_cast<double>(truth.size()));
    std::printf("| %.0f | %.0f | %.1f%% | %.4f | %.4f | %.4f |\n", snrs[k], electrons,
                100.0 * a.detection_rate, a.rms_px, f.rms_px, crlb);
    // Detections more than 3 px from every star (at SNR 5 a real one may be 1.5 px off).
    const int false_detections = Match(result.stars, truth, 3.0).unmatched_detections;
    EXPECT_LE(false_detections, 1) << "SNR " << snrs[k];
    if (snrs[k] >= 20) {
      EXPECT_GE(a.detection_rate, 0.99) << "SNR " << snrs[k];
      // Nothing beats the bound; both estimators stay within a factor 1.6 of it.
      EXPECT_GT(a.rms_px, 0.9 * crlb) << "SNR " << snrs[k];
      EXPECT_LT(a.rms_px, 1.6 * crlb) << "SNR " << snrs[k];
      EXPECT_LT(f.rms_px, 1.6 * crlb) << "SNR " << snrs[k];
      EXPECT_LT(a.rms_px, previous_rms) << "SNR " << snrs[k];
    }
    if (snrs[k] >= 50) {
      EXPECT_LT(a.rms_px, 0.05) << "SNR " << snrs[k];
    }
    if (a.matched > 0) previous_rms = a.rms_px;
  }
}

// ---- background ----------------------------------------------------------------------------------

// Adds a smooth background (electrons per pixel, with its shot noise) to a rendered frame.
template <typename Fn>
void AddBackground(cv::Mat& image, const ImagingConfig& imaging, Fn electrons_at, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int r = 0; r < image.rows; ++r) {
    auto* row = image.ptr<std::uint16_t>(r);
    for (int c = 0; c < image.cols; ++c) {
      const double e = electrons_at(c, r);
      const double adu = (e + std::sqrt(e) * normal(rng)) / imaging.gain_e_per_adu;
      row[c] = static_cast<std::uint16_t>(std::clamp(std::lround(row[c] + adu), 0L, 65535L));
    }
  }
}

TEST(ExtractionBackground, GradientAndMoonGlowGiveNoSpuriousDetections) {
  const ImagingConfig imaging;
  // Moonlight glow centred just off the top-left corner (8000 e/px there, ~30x the sky) and
  // a gradient of 0..600 e/px across the frame.
  auto glow_e = [](int c, int r) {
    const double dc = c + 60.0, dr = r + 60.0;
    return 8000.0 * std::exp(-(dc * dc + dr * dr) / (2.0 * 250.0 * 250.0));
  };
  auto extra_e = [&glow_e](int c, int r) { return glow_e(c, r) + 600.0 * c / 1023.0; };
  // 49 stars on a 7 x 7 grid, each at SNR 20 for its LOCAL noise (sky + glow + gradient).
  std::mt19937_64 layout(21);
  std::uniform_real_distribution<double> jitter(-3.0, 3.0);
  std::vector<StarTrack> stars;
  for (int i = 0; i < 49; ++i) {
    const double col = 40.0 + 150.0 * (i % 7) + jitter(layout);
    const double row = 40.0 + 150.0 * (i / 7) + jitter(layout);
    const double extra = extra_e(static_cast<int>(col), static_cast<int>(row));
    stars.push_back(StillStar(col, row, ElectronsForSnr(imaging, 20.0, extra)));
  }
  std::mt19937_64 rng(8);
  RenderedFrame frame = RenderFrame(Input(1024, 1024, stars), imaging, rng);
  AddBackground(frame.image, imaging, extra_e, rng);
  const std::vector<PixelCoord> truth = TruthPositions(stars);
  const std::vector<cv::Point> hot = HotPixelPositions(imaging, 1024, 1024);

  const ExtractionResult result = ExtractStars(frame.image, ConfigFor(imaging), hot);
  ASSERT_TRUE(result.Ok());
  const Matching m = Match(result.stars, truth, 1.5);
  EXPECT_GE(m.matched, 48);
  // Noise alone gives ~1 false detection in 50 frames anywhere; none may come from the glow.
  EXPECT_LE(m.unmatched_detections, 1);
  for (const DetectedStar& star : result.stars) {
    const bool real = std::any_of(truth.begin(), truth.end(),
                                  [&star](const PixelCoord& t) { return Distance(star.centroid, t) < 1.5; });
    EXPECT_TRUE(real || glow_e(static_cast<int>(star.centroid.col_px), static_cast<int>(star.centroid.row_px)) < 100.0)
        << "spurious detection in the glow at " << star.centroid.col_px << ", " << star.centroid.row_px;
  }
  for (const DetectedStar& star : result.stars) {
    // The background under each star is the true one to a small fraction of the noise.
    const int c = static_cast<int>(std::lround(star.centroid.col_px));
    const int r = static_cast<int>(std::lround(star.centroid.row_px));
    const double true_level = imaging.bias_adu +
                              ((imaging.sky_background_e_per_px_per_s + imaging.dark_current_e_per_px_per_s) *
                                   kExposureS + extra_e(c, r)) / imaging.gain_e_per_adu;
    EXPECT_NEAR(star.background_adu, true_level, 0.3 * star.noise_adu) << c << ", " << r;
    // ... and so is the noise: sqrt(background variance) / gain.
    EXPECT_NEAR(star.noise_adu, std::sqrt(BackgroundVarianceE(imaging, extra_e(c, r))) / imaging.gain_e_per_adu,
                0.1 * star.noise_adu);
  }
  // Control: one tile for the whole frame cannot follow the glow.
  ExtractionConfig flat = ConfigFor(imaging);
  flat.background_tile_px = 1024;
  const ExtractionResult flat_result = ExtractStars(frame.image, flat, hot);
  const Matching flat_match = Match(flat_result.stars, truth, 1.5);
  std::printf("tiles: %d of 49 stars, %d false; one tile: %d of 49 stars, %d false\n", m.matched,
              m.unmatched_detections, flat_match.matched, flat_match.unmatched_detections);
  EXPECT_LT(flat_match.matched, 48);
  EXPECT_GT(flat_match.unmatched_detections, 1);
}

// A whole frame's level and noise from every 4th row (the default background_row_step) are
// those of every row to a small part of the noise: the same stars, the same centroids; and
// the saturated pixels are still counted on every row.
TEST(ExtractionBackground, EveryFourthRowGivesTheLevelAndNoiseOfEveryRow) {
  const ImagingConfig imaging;
  std::mt19937_64 layout(33);
  std::uniform_real_distribution<double> position(20.0, 1004.0);
  std::vector<StarTrack> stars;
  for (int i = 0; i < 40; ++i) stars.push_back(StillStar(position(layout), position(layout), ElectronsForSnr(imaging, 25.0)));
  std::mt19937_64 rng(34);
  RenderedFrame frame = RenderFrame(Input(1024, 1024, stars), imaging, rng);
  frame.image(cv::Rect(500, 601, 7, 3)).setTo(65535);  // rows 601-603: three of every 4th row skipped
  ExtractionConfig every_row = ConfigFor(imaging);
  every_row.background_row_step = 1;
  ExtractionConfig fourth_row = ConfigFor(imaging);
  ASSERT_EQ(fourth_row.background_row_step, 4);
  const ExtractionResult a = ExtractStars(frame.image, every_row);
  const ExtractionResult b = ExtractStars(frame.image, fourth_row);
  ASSERT_TRUE(a.Ok());
  ASSERT_TRUE(b.Ok());
  EXPECT_EQ(a.saturated_pixels, b.saturated_pixels);
  EXPECT_GE(b.saturated_pixels, 21);
  EXPECT_NEAR(b.background_noise_adu, a.background_noise_adu, 0.03 * a.background_noise_adu);
  EXPECT_NEAR(b.background_level_adu, a.background_level_adu, 0.1 * a.background_noise_adu);
  int same = 0;
  for (const DetectedStar& sa : a.stars) {
    for (const DetectedStar& sb : b.stars) {
      if (Distance(sa.centroid, sb.centroid) > 0.5) continue;
      ++same;
      EXPECT_LT(Distance(sa.centroid, sb.centroid), 0.02) << sa.centroid.col_px << ", " << sa.centroid.row_px;
      EXPECT_NEAR(sb.background_adu, sa.background_adu, 0.2 * sa.noise_adu);
      EXPECT_NEAR(sb.noise_adu, sa.noise_adu, 0.1 * sa.noise_adu);
    }
  }
  EXPECT_GE(same, static_cast<int>(a.stars.size()) - 1);
  EXPECT_LE(std::abs(static_cast<int>(a.stars.size()) - static_cast<int>(b.stars.size())), 1);
}

// ---- hot pixels ---------------------------------------------------------------------------------

struct HotPixelScene {
  ImagingConfig imaging;
  std::vector<cv::Point> hot;
  std::vector<StarTrack> stars;  // away from hot pixels, plus one star 1 px from hot[0]
};

HotPixelScene MakeHotPixelScene() {
  HotPixelScene scene;
  scene.hot = HotPixelPositions(scene.imaging, 1024, 1024);
  std::mt19937_64 layout(31);
  std::uniform_real_distribution<double> position(20.0, 1004.0);
  while (scene.stars.size() < 20) {
    const PixelCoord p{position(layout), position(layout)};
    if (NearAny(p, scene.hot, 15.0)) continue;
    scene.stars.push_back(StillStar(p.col_px, p.row_px, ElectronsForSnr(scene.imaging, 80.0)));
  }
  // The chosen hot pixel lies well inside the image.
  const cv::Point h = *std::find_if(scene.hot.begin(), scene.hot.end(), [](const cv::Point& q) {
    return q.x > 20 && q.x < 1004 && q.y > 20 && q.y < 1004;
  });
  scene.stars.push_back(StillStar(h.x + 1.2, h.y - 0.3, ElectronsForSnr(scene.imaging, 80.0)));
  return scene;
}

TEST(ExtractionHotPixels, RejectedAsSinglePixelEventsWithoutAMap) {
  const HotPixelScene scene = MakeHotPixelScene();
  std::mt19937_64 rng(41);
  const RenderedFrame frame = RenderFrame(Input(1024, 1024, scene.stars), scene.imaging, rng);
  const ExtractionResult result = ExtractStars(frame.image, ConfigFor(scene.imaging));
  ASSERT_TRUE(result.Ok());
  for (const DetectedStar& star : result.stars) {
    EXPECT_FALSE(NearAny(star.centroid, scene.hot, 2.5))
        << star.centroid.col_px << ", " << star.centroid.row_px;
  }
  EXPECT_GE(result.rejected.single_pixel, static_cast<int>(scene.hot.size()) - 1);  // one shares the star
  std::set<std::pair<int, int>> events;
  for (const cv::Point& p : result.single_pixel_events) events.insert({p.x, p.y});
  for (const cv::Point& h : scene.hot) EXPECT_EQ(events.count({h.x, h.y}), 1u) << h.x << ", " << h.y;
  // The 20 stars clear of hot pixels are all found; the one beside a hot pixel is lost with it.
  const Matching m = Match(result.stars, TruthPositions(scene.stars), 1.0);
  EXPECT_EQ(m.matched, 20);
  EXPECT_EQ(m.detection_of_truth.back(), -1);
}

TEST(ExtractionHotPixels, MapRemovesThemAndRecoversTheStarBesideOne) {
  const HotPixelScene scene = MakeHotPixelScene();
  std::mt19937_64 rng(42);
  const RenderedFrame frame = RenderFrame(Input(1024, 1024, scene.stars), scene.imaging, rng);
  std::vector<cv::Point> map = scene.hot;
  map.emplace_back(-5, 3);      // outside: ignored
  map.push_back(scene.hot[0]);  // duplicate: counted once
  const ExtractionResult result = ExtractStars(frame.image, ConfigFor(scene.imaging), map);
  ASSERT_TRUE(result.Ok());
  EXPECT_EQ(result.hot_pixels_masked, static_cast<int>(scene.hot.size()));
  EXPECT_EQ(result.rejected.single_pixel, 0);
  const Matching m = Match(result.stars, TruthPositions(scene.stars), 1.0);
  EXPECT_EQ(m.matched, 21);
  EXPECT_LE(m.unmatched_detections, 1);  // noise: ~1 false detection in 50 frames
  const DetectedStar& beside = result.stars[static_cast<std::size_t>(m.detection_of_truth.back())];
  EXPECT_LT(Distance(beside.centroid, Midpoint(scene.stars.back())), 0.1);
  // Listed hot pixels that still fire are reported, so a learner keeps counting them.
  EXPECT_EQ(result.single_pixel_events.size(), scene.hot.size());
}

TEST(ExtractionHotPixels, LearnedOverTenFramesWithCosmicRays) {
  const HotPixelScene scene = MakeHotPixelScene();
  HotPixelLearner learner;  // 10-frame window, 70%, at least 5 frames
  std::uniform_real_distribution<double> position(10.0, 1014.0);
  std::vector<cv::Point> learned;
  for (int frame_index = 0; frame_index < 10; ++frame_index) {
    RenderInput input = Input(1024, 1024, scene.stars);
    std::mt19937_64 rng(500 + frame_index);
    for (int i = 0; i < 15; ++i) {  // cosmic rays at new places every frame
      input.false_objects.push_back({FalseObject::Kind::kCosmicRay, {position(rng), position(rng)}, {}, 6000.0});
    }
    const RenderedFrame frame = RenderFrame(input, scene.imaging, rng);
    // Learning runs with the current map: listed pixels keep being counted.
    const ExtractionResult result = ExtractStars(frame.image, ConfigFor(scene.imaging), learned);
    ASSERT_TRUE(learner.AddFrame(result));
    if (frame_index < 4) {
      EXPECT_TRUE(learner.HotPixels().empty()) << frame_index;
    }
    if (frame_index == 4) learned = learner.HotPixels();
  }
  learned = learner.HotPixels();
  std::vector<cv::Point> truth = scene.hot;
  auto by_row = [](const cv::Point& a, const cv::Point& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; };
  std::sort(truth.begin(), truth.end(), by_row);
  EXPECT_EQ(learned, truth);

  // With the learned map the next frame has no hot pixel among its stars, and the star beside
  // a hot pixel is back.
  std::mt19937_64 rng(999);
  const RenderedFrame frame = RenderFrame(Input(1024, 1024, scene.stars), scene.imaging, rng);
  const ExtractionResult result = ExtractStars(frame.image, ConfigFor(scene.imaging), learned);
  const Matching m = Match(result.stars, TruthPositions(scene.stars), 1.0);
  EXPECT_EQ(m.matched, 21);
  EXPECT_LE(m.unmatched_detections, 1);  // noise: ~1 false detection in 50 frames
}

TEST(ExtractionHotPixelLearner, NeedsPersistenceAndForgetsOldFrames) {
  HotPixelLearnerConfig config;
  config.window_frames = 10;
  config.min_fraction = 0.7;
  config.min_frames = 5;
  HotPixelLearner learner(config);
  ExtractionResult bad;
  bad.status = ExtractionStatus::kBadImage;
  EXPECT_FALSE(learner.AddFrame(bad));
  EXPECT_EQ(learner.frames(), 0);
  for (int i = 0; i < 10; ++i) {
    ExtractionResult r;
    r.single_pixel_events.emplace_back(5, 7);                  // every frame
    if (i < 7) r.single_pixel_events.emplace_back(100, 3);      // 7 of 10
    if (i < 6) r.single_pixel_events.emplace_back(50, 50);      // 6 of 10
    if (i % 3 == 0) r.single_pixel_events.emplace_back(9, 9);   // 4 of 10
    r.single_pixel_events.emplace_back(i, 900);                // a new place each frame
    learner.AddFrame(r);
  }
  EXPECT_EQ(learner.HotPixels(), (std::vector<cv::Point>{{100, 3}, {5, 7}}));
  // Five more frames with only (5, 7): (100, 3) now fires in 2 of the last 10.
  for (int i = 0; i < 5; ++i) {
    ExtractionResult r;
    r.single_pixel_events.emplace_back(5, 7);
    learner.AddFrame(r);
  }
  EXPECT_EQ(learner.frames(), 10);
  EXPECT_EQ(learner.HotPixels(), (std::vector<cv::Point>{{5, 7}}));
  learner.Reset();
  EXPECT_TRUE(learner.HotPixels().empty());
}

// ---- cosmic rays ---------------------------------------------------------------------------------

TEST(ExtractionCosmicRays, SharpHitsAreRejectedAndStarsKept) {
  const ImagingConfig imaging;
  std::mt19937_64 layout(51);
  std::uniform_real_distribution<double> snr(30.0, 200.0);
  std::vector<double> electrons;
  for (int i = 0; i < 25; ++i) electrons.push_back(ElectronsForSnr(imaging, snr(layout)));
  const std::vector<StarTrack> stars = GridStars(25, 5, 180.0, 60.0, electrons, layout);
  // Cosmic rays between the stars: centred on a pixel, on an edge, on a corner, anywhere;
  // 1000..20000 e (a 0.8 px PSF star of 1000 e has SNR ~14).
  RenderInput input = Input(1024, 1024, stars);
  std::vector<cv::Point> ray_pixels;
  int multi_pixel_rays = 0;
  std::uniform_real_distribution<double> fraction(0.0, 1.0);
  std::uniform_real_distribution<double> energy(1000.0, 20000.0);
  for (int i = 0; i < 40; ++i) {
    const double base_col = 150.0 + 180.0 * (i % 5) + 10.0 * (i / 20);
    const double base_row = 150.0 + 180.0 * ((i / 5) % 4);
    double dc = 0.0, dr = 0.0;
    switch (i % 4) {
      case 0: break;                         // pixel centre
      case 1: dc = 0.5; break;               // edge
      case 2: dc = 0.5; dr = 0.5; break;     // corner
      default: dc = fraction(layout) - 0.5; dr = fraction(layout) - 0.5; break;
    }
    if (i % 4 == 1 || i % 4 == 2) ++multi_pixel_rays;
    input.false_objects.push_back(
        {FalseObject::Kind::kCosmicRay, {base_col + dc, base_row + dr}, {}, energy(layout)});
    ray_pixels.emplace_back(static_cast<int>(base_col), static_cast<int>(base_row));
  }
  std::mt19937_64 rng(52);
  const RenderedFrame frame = RenderFrame(input, imaging, rng);
  const std::vector<cv::Point> hot = HotPixelPositions(imaging, 1024, 1024);
  const ExtractionResult result = ExtractStars(frame.image, ConfigFor(imaging), hot);
  ASSERT_TRUE(result.Ok());
  for (const DetectedStar& star : result.stars) EXPECT_FALSE(NearAny(star.centroid, ray_pixels, 3.0));
  const Matching m = Match(result.stars, TruthPositions(stars), 1.0);
  EXPECT_EQ(m.matched, 25);
  EXPECT_LE(m.unmatched_detections, 1);  // noise: ~1 false detection in 50 frames
  EXPECT_GE(result.rejected.single_pixel + result.rejected.cosmic_ray, 40);
  // Hits spread over 2-4 pixels are caught by the sharpness test, not the single-pixel one.
  EXPECT_GE(result.rejected.cosmic_ray, multi_pixel_rays);
}

// ---- saturation ----------------------------------------------------------------------------------

TEST(ExtractionSaturation, FullWellStarIsFlaggedAndCentroided) {
  const ImagingConfig imaging;  // full well 120000 e: 60200 ADU, below the 16-bit top code
  const StarTrack bright = StillStar(200.3, 300.7, 3.0e6);  // peak pixel ~650000 e
  const StarTrack normal = StillStar(400.6, 120.2, 1.0e5);  // peak pixel ~22000 e
  std::mt19937_64 rng(61);
  const RenderedFrame frame = RenderFrame(Input(512, 512, {bright, normal}), imaging, rng);
  ASSERT_GE(frame.saturated_pixels, 5);
  ExtractionConfig config = ConfigFor(imaging);
  config.saturation_adu = 60000.0;
  config.gaussian_fit = true;  // not used on saturated stars
  const ExtractionResult result = ExtractStars(frame.image, config);
  ASSERT_TRUE(result.Ok());
  ASSERT_EQ(result.stars.size(), 2u);
  const DetectedStar& s = result.stars[0];  // brightest first
  EXPECT_TRUE(s.saturated);
  EXPECT_EQ(s.saturated_pixels, frame.saturated_pixels);
  EXPECT_EQ(s.method, CentroidMethod::kMoments);
  EXPECT_LT(Distance(s.centroid, bright.start), 0.3);
  EXPECT_FALSE(result.stars[1].saturated);
  EXPECT_LT(Distance(result.stars[1].centroid, normal.start), 0.05);
}

TEST(ExtractionSaturation, EightBitTopCodeIsTheDefaultLevel) {
  ImagingConfig imaging;
  imaging.gain_e_per_adu = 8.0;
  imaging.bias_adu = 10.0;
  RenderInput input = Input(256, 256, {StillStar(100.4, 80.8, 2.0e5), StillStar(180.2, 170.6, 2.0e3)});
  input.bit_depth = 8;
  std::mt19937_64 rng(62);
  const RenderedFrame frame = RenderFrame(input, imaging, rng);
  const ExtractionResult result = ExtractStars(frame.image, ConfigFor(imaging));
  ASSERT_TRUE(result.Ok());
  ASSERT_EQ(result.stars.size(), 2u);
  EXPECT_TRUE(result.stars[0].saturated);
  EXPECT_LT(Distance(result.stars[0].centroid, input.stars[0].start), 0.3);
  EXPECT_FALSE(result.stars[1].saturated);
  EXPECT_LT(Distance(result.stars[1].centroid, input.stars[1].start), 0.1);
}

// ---- streaks -----------------------------------------------------------------------------------

// Faint 20 px trails (SNR ~30-60, as at sea with a 2.9 deg/s roll in 50 ms): the weighted
// centroid has almost no restoring force along a flat-topped trail, the segment fit uses its
// ends. The fit must be clearly better along the trail, and its own sigma must be honest to
// a factor of two.
TEST(ExtractionStreaks, SegmentFitBeatsTheWeightedCentroidOnFaintTrails) {
  const ImagingConfig imaging;
  std::vector<StarTrack> tracks;
  for (int i = 0; i < 48; ++i) {
    const double c0 = 60.3 + 110.0 * (i % 8) + 0.37 * i, r0 = 60.8 + 150.0 * (i / 8) + 0.21 * i;
    const double a = (20.0 + 7.0 * i) * kDegToRad;
    tracks.push_back({{c0, r0}, {c0 + 20.0 * std::cos(a), r0 + 20.0 * std::sin(a)}, 2.5e4});
  }
  double sum2[2] = {0.0, 0.0};
  double normalized2 = 0.0;
  int n[2] = {0, 0};
  for (int seed = 0; seed < 3; ++seed) {
    std::mt19937_64 rng(300 + seed);
    const RenderedFrame frame = RenderFrame(Input(1024, 1024, tracks), imaging, rng);
    for (const bool fit : {false, true}) {
      ExtractionConfig config = ConfigFor(imaging);
      config.streak_fit = fit;
      const ExtractionResult result = ExtractStars(frame.image, config, HotPixelPositions(imaging, 1024, 1024));
      ASSERT_TRUE(result.Ok());
      const Matching m = Match(result.stars, TruthPositions(tracks), 3.0);
      for (std::size_t t = 0; t < tracks.size(); ++t) {
        if (m.detection_of_truth[t] < 0) continue;
        const DetectedStar& s = result.stars[static_cast<std::size_t>(m.detection_of_truth[t])];
        if (fit && s.method != CentroidMethod::kStreakFit) continue;
        const double d2 = std::pow(Distance(s.centroid, Midpoint(tracks[t])), 2);
        sum2[fit] += d2;
        ++n[fit];
        if (fit) normalized2 += d2 / (s.centroid_sigma_px * s.centroid_sigma_px);
      }
    }
  }
  ASSERT_GT(n[0], 100);
  ASSERT_GT(n[1], n[0] * 8 / 10);  // the fit converges on most trails
  const double rms_weighted = std::sqrt(sum2[0] / n[0]);
  const double rms_fit = std::sqrt(sum2[1] / n[1]);
  const double normalized_rms = std::sqrt(normalized2 / n[1]);
  EXPECT_LT(rms_fit, 0.75 * rms_weighted);
  EXPECT_GT(normalized_rms, 0.5);
  EXPECT_LT(normalized_rms, 2.0);
  std::printf("[measured] 20 px trails: weighted centroid %.3f px RMS (%d), segment fit %.3f px RMS (%d), fit error / fit sigma %.2f\n",
              rms_weighted, n[0], rms_fit, n[1], normalized_rms);
}

TEST(ExtractionStreaks, FifteenPixelTrackCentroidIsItsMidpoint) {
  const ImagingConfig imaging;
  const double angle = 30.0 * kDegToRad;
  std::vector<StarTrack> tracks;
  for (int i = 0; i < 4; ++i) {
    const double c0 = 100.3 + 200.0 * i, r0 = 200.8 + 37.0 * i;
    const double a = angle + i * 40.0 * kDegToRad;
    tracks.push_back({{c0, r0}, {c0 + 15.0 * std::cos(a), r0 + 15.0 * std::sin(a)}, 2.0e5});
  }
  std::mt19937_64 rng(71);
  const RenderedFrame frame = RenderFrame(Input(1024, 512, tracks), imaging, rng);
  for (const bool fit : {false, true}) {
    ExtractionConfig config = ConfigFor(imaging);
    config.gaussian_fit = fit;  // skipped for streaks
    const ExtractionResult result = ExtractStars(frame.image, config, HotPixelPositions(imaging, 1024, 512));
    ASSERT_TRUE(result.Ok());
    const Matching m = Match(result.stars, TruthPositions(tracks), 1.0);
    ASSERT_EQ(m.matched, 4);
    EXPECT_LE(m.unmatched_detections, 1);  // noise: ~1 false detection in 50 frames
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      const DetectedStar& s = result.stars[static_cast<std::size_t>(m.detection_of_truth[t])];
      EXPECT_LT(Distance(s.centroid, Midpoint(tracks[t])), 0.1) << t;
      EXPECT_TRUE(s.elongated);
      // The blurred-segment fit (the Gaussian fit is for compact sources only).
      EXPECT_EQ(s.method, CentroidMethod::kStreakFit);
      EXPECT_NEAR(s.streak_length_px, 15.0, 1.0);
      EXPECT_GT(s.centroid_sigma_px, 0.0);
      EXPECT_LT(s.centroid_sigma_px, 0.1);
      // A uniform 15 px track has sigma^2 = 15^2 / 12 + PSF along it.
      EXPECT_NEAR(s.sigma_major_px, std::sqrt(15.0 * 15.0 / 12.0 + 0.72), 0.4);
      EXPECT_GT(s.Elongation(), 4.0);
      double expected = angle + static_cast<double>(t) * 40.0 * kDegToRad;
      if (expected > 0.5 * kPi) expected -= kPi;
      EXPECT_NEAR(s.angle_rad, expected, 2.0 * kDegToRad) << t;
    }
  }
}

TEST(ExtractionStreaks, StarAtTheBorderIsFlagged) {
  const ImagingConfig imaging;
  const std::vector<StarTrack> stars = {StillStar(1.3, 100.2, 2.0e4), StillStar(60.5, 60.5, 2.0e4)};
  std::mt19937_64 rng(72);
  const RenderedFrame frame = RenderFrame(Input(128, 128, stars), imaging, rng);
  const ExtractionResult result = ExtractStars(frame.image, ConfigFor(imaging));
  const Matching m = Match(result.stars, TruthPositions(stars), 1.0);
  ASSERT_EQ(m.matched, 2);
  EXPECT_TRUE(result.stars[static_cast<std::size_t>(m.detection_of_truth[0])].at_edge);
  EXPECT_FALSE(result.stars[static_cast<std::size_t>(m.detection_of_truth[1])].at_edge);
}

// ---- completeness and false detections ----------------------------------------------------

TEST(ExtractionCompleteness, ThirtyStarsAboveSnr20AreFound) {
  const ImagingConfig imaging;  // with hot pixels, and no hot-pixel list below
  for (const bool matched_filter : {true, false}) {
    for (int seed = 0; seed < 3; ++seed) {
      std::mt19937_64 layout(80 + seed);
      std::uniform_real_distribution<double> position(8.0, 1016.0);
      std::uniform_real_distribution<double> snr(20.0, 60.0);
      std::vector<StarTrack> stars;
      while (stars.size() < 30) {
        const PixelCoord p{position(layout), position(layout)};
        const bool crowded = std::any_of(stars.begin(), stars.end(), [&p](const StarTrack& s) {
          return Distance(s.start, p) < 15.0;
        });
        if (!crowded) stars.push_back(StillStar(p.col_px, p.row_px, ElectronsForSnr(imaging, snr(layout))));
      }
      std::mt19937_64 rng(90 + seed);
      const RenderedFrame frame = RenderFrame(Input(1024, 1024, stars), imaging, rng);
      ExtractionConfig config = ConfigFor(imaging);
      config.matched_filter = matched_filter;
      // Without a hot-pixel map: hot pixels must not count as detections.
      const ExtractionResult result = ExtractStars(frame.image, config);
      ASSERT_TRUE(result.Ok());
      const Matching m = Match(result.stars, TruthPositions(stars), 1.0);
      EXPECT_GE(m.matched, 29) << "matched_filter " << matched_filter << " seed " << seed;
      EXPECT_LE(m.unmatched_detections, 1) << "matched_filter " << matched_filter << " seed " << seed;
    }
  }
}

TEST(ExtractionCompleteness, PureNoiseFramesHaveAtMostOneFalseDetection) {
  const ImagingConfig imaging;  // with hot pixels
  int total = 0;
  for (const bool matched_filter : {true, false}) {
    for (int seed = 0; seed < 5; ++seed) {
      std::mt19937_64 rng(300 + seed);
      const RenderedFrame frame = RenderFrame(Input(1024, 1024, {}), imaging, rng);
      ExtractionConfig config = ConfigFor(imaging);
      config.matched_filter = matched_filter;
      const ExtractionResult result = ExtractStars(frame.image, config);
      ASSERT_TRUE(result.Ok());
      EXPECT_LE(result.stars.size(), 1u) << "matched_filter " << matched_filter << " seed " << seed;
      total += static_cast<int>(result.stars.size());
      // The noise estimate is the truth: sqrt(22 + 144) e / 2 e/ADU = 6.44 ADU.
      EXPECT_NEAR(result.background_noise_adu, std::sqrt(BackgroundVarianceE(imaging)) / imaging.gain_e_per_adu, 0.1);
      EXPECT_NEAR(result.background_level_adu, imaging.bias_adu + 22.0 / imaging.gain_e_per_adu, 0.1);
    }
  }
  EXPECT_LE(total, 2);
}

// ---- windowed extraction (tracking mode) -------------------------------------------------------

namespace windows_test {

std::vector<cv::Rect> WindowsAround(const std::vector<StarTrack>& stars, int half) {
  std::vector<cv::Rect> windows;
  for (const StarTrack& s : stars) {
    const PixelCoord m = Midpoint(s);
    windows.emplace_back(static_cast<int>(std::lround(m.col_px)) - half, static_cast<int>(std::lround(m.row_px)) - half,
                         2 * half + 1, 2 * half + 1);
  }
  return windows;
}

}  // namespace windows_test

TEST(ExtractionWindows, SameStarsAndCentroidsAsTheWholeFrameIncludingTrailsAndHotPixels) {
  // The hot-pixel scene (a star beside a hot pixel) plus trails: windows around every star
  // find each one, at the whole-frame centroid, with the same method (same functions).
  HotPixelScene scene = MakeHotPixelScene();
  scene.stars.push_back({{300.0, 700.0}, {314.0, 706.0}, ElectronsForSnr(scene.imaging, 60.0)});
  scene.stars.push_back({{800.0, 200.0}, {791.0, 215.0}, ElectronsForSnr(scene.imaging, 40.0)});
  std::mt19937_64 rng(43);
  const RenderedFrame frame = RenderFrame(Input(1024, 1024, scene.stars), scene.imaging, rng);
  StarExtractor extractor(ConfigFor(scene.imaging));
  const ExtractionResult whole = extractor.Extract(frame.image, scene.hot);
  const ExtractionResult windowed =
      extractor.ExtractWindows(frame.image, windows_test::WindowsAround(scene.stars, 20), scene.hot);
  ASSERT_TRUE(whole.Ok());
  ASSERT_TRUE(windowed.Ok());
  EXPECT_GT(windowed.windows, 0);
  EXPECT_LT(windowed.windows_px, 1024L * 1024L / 10);  // a small part of the frame
  const Matching w = Match(windowed.stars, TruthPositions(scene.stars), 1.0);
  EXPECT_EQ(w.matched, static_cast<int>(scene.stars.size()));
  for (std::size_t t = 0; t < scene.stars.size(); ++t) {
    const int iw = w.detection_of_truth[t];
    ASSERT_GE(iw, 0);
    const DetectedStar& a = windowed.stars[static_cast<std::size_t>(iw)];
    // The same star in the whole frame: the nearest detection.
    const DetectedStar* b = nullptr;
    for (const DetectedStar& s : whole.stars) {
      if (b == nullptr || Distance(s.centroid, a.centroid) < Distance(b->centroid, a.centroid)) b = &s;
    }
    ASSERT_NE(b, nullptr);
    // The window's background comes from its own tile, the frame's from a bicubic grid of
    // them: levels differ by a fraction of an ADU, which moves the centroid by little and the
    // window-sum flux by that times its ~150 pixels (a few per cent).
    EXPECT_LT(Distance(a.centroid, b->centroid), 0.02) << "star " << t;
    EXPECT_EQ(a.method, b->method) << "star " << t;
    EXPECT_NEAR(a.flux_adu, b->flux_adu, 0.08 * b->flux_adu) << "star " << t;
  }
  // The hot pixels inside the windows were patched, as in the whole frame.
  EXPECT_GT(windowed.hot_pixels_masked, 0);
  EXPECT_EQ(windowed.rejected.single_pixel, 0);
}

TEST(ExtractionWindows, OverlappingWindowsAreMergedAndAStarIsFoundOnce) {
  const ImagingConfig imaging;
  const std::vector<StarTrack> stars{StillStar(500.2, 500.7, ElectronsForSnr(imaging, 50.0)),
                                     StillStar(512.6, 505.1, ElectronsForSnr(imaging, 50.0))};
  std::mt19937_64 rng(7);
  const RenderedFrame frame = RenderFrame(Input(1024, 1024, stars), imaging, rng);
  StarExtractor extractor(ConfigFor(imaging));
  // Three windows over the same two stars, one of them off the image edge as well.
  const std::vector<cv::Rect> windows{{480, 480, 30, 30}, {495, 490, 30, 30}, {505, 495, 20, 20}, {1010, 1010, 40, 40}};
  const ExtractionResult result = extractor.ExtractWindows(frame.image, windows);
  ASSERT_TRUE(result.Ok());
  EXPECT_EQ(result.windows, 2);  // the three merged; the corner one clipped
  const Matching m = Match(result.stars, TruthPositions(stars), 0.5);
  EXPECT_EQ(m.matched, 2);
  EXPECT_EQ(m.unmatched_detections, 0);
}

TEST(ExtractionWindows, BadImagesAndSaturatedWindowsAreRefusedLikeWholeFrames) {
  StarExtractor extractor{ExtractionConfig{}};
  EXPECT_EQ(extractor.ExtractWindows(cv::Mat(), {{0, 0, 10, 10}}).reason, BadImageReason::kEmpty);
  EXPECT_EQ(extractor.ExtractWindows(cv::Mat(64, 64, CV_32FC1, cv::Scalar(0)), {{0, 0, 10, 10}}).reason,
            BadImageReason::kWrongType);
  // Blinded: every window saturated.
  const cv::Mat blinded(256, 256, CV_16UC1, cv::Scalar(65535));
  const ExtractionResult result = extractor.ExtractWindows(blinded, {{10, 10, 40, 40}, {100, 100, 40, 40}});
  EXPECT_EQ(result.status, ExtractionStatus::kBadImage);
  EXPECT_EQ(result.reason, BadImageReason::kSaturated);
  // No windows: nothing searched, nothing found, not an error.
  const ExtractionResult none = extractor.ExtractWindows(cv::Mat(64, 64, CV_16UC1, cv::Scalar(100)), {});
  EXPECT_TRUE(none.Ok());
  EXPECT_EQ(none.windows, 0);
  EXPECT_TRUE(none.stars.empty());
}

}  // namespace
}  // namespace astrodeck
