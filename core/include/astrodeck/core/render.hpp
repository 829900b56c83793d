// Star-image formation for the simulator: what a star sensor's detector records in one
// exposure. Pure: OpenCV matrices in, OpenCV matrices out, randomness from a caller-owned
// engine so runs are reproducible.
//
// Image coordinates: (column, row), pixel centres at integer coordinates, row 0 at the top
// (core/camera.hpp). Output: CV_16UC1 (bit_depth 16) or CV_8UC1 (bit_depth 8), in ADU.
//
// Signal chain per pixel (electrons unless noted):
//   expected E = (sky + dark) t + hot-pixel dark current t
//              + transparency * (stars + satellite streaks) + cosmic rays
//   charge     = Poisson(E)                     (noise on; E itself when noise is off)
//              -> clipped at full_well_e        (saturation, counted)
//   signal     = charge + Normal(0, read_noise_e)          (noise on only)
//   ADU        = round(signal / gain_e_per_adu + bias_adu) -> clipped to [0, 2^bit_depth - 1]
//                                                          (the top code counts as saturated)
// Shot noise is an exact Poisson draw below kShotNoiseGaussianThresholdE expected electrons
// and a Gaussian with the same mean and variance at or above it.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <random>
#include <vector>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/config.hpp"

namespace astrodeck {

// Detector and optics parameters. Defaults: a plausible cooled 1024 x 1024 CCD behind a
// ~6 cm aperture, giving SNR ~50 for a V ~ 6 star in 0.1 s.
struct ImagingConfig {
  double psf_sigma_px = 0.8;  // Gaussian PSF sigma
  // Photoelectrons per second from a V = 0 star above the atmosphere.
  double zero_point_e_per_s = 2.0e7;
  double extinction_mag_per_airmass = 0.20;
  double sky_background_e_per_px_per_s = 200.0;
  double dark_current_e_per_px_per_s = 20.0;
  double read_noise_e = 12.0;
  double gain_e_per_adu = 2.0;
  double bias_adu = 200.0;
  double full_well_e = 120000.0;  // charge saturates here (per pixel)
  int hot_pixel_count = 20;       // fixed hot pixels, positions from hot_pixel_seed
  std::uint64_t hot_pixel_seed = 7;
  double hot_pixel_e_per_s = 3.0e5;  // a hot pixel's extra dark current
  bool noise = true;                 // false: expected values only (noiseless, for tests)
  ConfigIssues Validate() const;
};

// Expected shot noise at or above this many electrons in a pixel is drawn as a Gaussian
// (mean = variance = E; skewness 1/sqrt(E) <= 0.03); below it, as an exact Poisson variate.
inline constexpr double kShotNoiseGaussianThresholdE = 1000.0;
// The PSF of each (sub-)step is evaluated on the pixels within this many sigmas of its centre
// (flux outside: ~6e-7 per axis).
inline constexpr double kPsfWindowSigmas = 5.0;
// Moving images (motion blur, streaks) are integrated in sub-steps no longer than this.
inline constexpr double kMaxBlurStepPx = 0.1;
// A cosmic-ray hit is a pixel-integrated Gaussian this sharp: ~90% of its charge in one pixel
// when centred, at most 4 pixels at a pixel corner.
inline constexpr double kCosmicRaySigmaPx = 0.25;

// Expected photoelectrons of a star of visual magnitude v_mag at `airmass` in `exposure_s`:
// zero_point * 10^(-0.4 (v_mag + extinction * airmass)) * exposure.
double StarElectrons(const ImagingConfig& config, double v_mag, double airmass, double exposure_s);
// Airmass at a true (unrefracted) elevation, Kasten & Young (1989):
//   X = 1 / (sin h + 0.50572 (h_deg + 6.07995)^-1.6364).
// Elevations are clamped to [0, pi/2]: 37.9 at and below the horizon, 0.9997 at the zenith.
double Airmass(double elevation_rad);

// One star in one exposure: its image moves linearly from `start` to `end` (positions at
// the start and end of the exposure; equal for a still sensor), total signal `electrons`
// (before `transparency`). The track's midpoint is the mid-exposure position.
struct StarTrack {
  PixelCoord start;
  PixelCoord end;
  double electrons = 0.0;
};

// A line-shaped false object (satellite streak: rendered like a StarTrack, through the PSF and
// scaled by `transparency`) or a compact one (cosmic-ray hit: kCosmicRaySigmaPx, not scaled).
struct FalseObject {
  enum class Kind { kSatelliteStreak, kCosmicRay };
  Kind kind = Kind::kCosmicRay;
  PixelCoord start;  // a cosmic ray uses start only
  PixelCoord end;
  double electrons = 0.0;
};

struct RenderInput {
  int width_px = 1024;
  int height_px = 1024;
  int bit_depth = 16;  // 8 or 16
  double exposure_s = 0.1;
  // Multiplies star (and satellite) signals: 1 clear, 0 fully clouded (cloud dropouts).
  // Sky background, dark current, hot pixels and cosmic rays are not scaled.
  double transparency = 1.0;
  std::vector<StarTrack> stars;
  std::vector<FalseObject> false_objects;
};

struct RenderedFrame {
  cv::Mat image;           // CV_16UC1 or CV_8UC1, ADU
  int saturated_pixels = 0;  // pixels clipped at full well or at the ADC's top code
};

// Forms the image: each star's PSF integrated over the pixel areas (not point-sampled),
// smeared along its track; sky background and dark current; shot noise (Poisson), read noise
// (Gaussian); full-well and ADC saturation; bias and gain; fixed hot pixels.
// Preconditions (asserted in debug builds): config.Validate().empty(), width and height >= 1,
// bit_depth 8 or 16, exposure_s >= 0, transparency in [0, 1]. Objects partly or wholly outside
// the image lose the charge that falls outside. With config.noise the call takes 4 draws from
// `rng` (seeding an internal fast engine), so the same rng state gives the same image;
// without noise, `rng` is not used.
RenderedFrame RenderFrame(const RenderInput& input, const ImagingConfig& config, std::mt19937_64& rng);

// Positions of the fixed hot pixels for a sensor size (deterministic in hot_pixel_seed and the
// size; distinct; min(hot_pixel_count, width * height) of them). cv::Point(x = column, y = row).
std::vector<cv::Point> HotPixelPositions(const ImagingConfig& config, int width_px, int height_px);

}  // namespace astrodeck
