// Star extraction: from one raw star-sensor image to a list of sub-pixel star centroids with
// flux, SNR, shape and flags. Pure: an OpenCV matrix in, plain structs out, no I/O.
//
// Image coordinates: (column, row), pixel centres at integer coordinates, row 0 at the top
// (core/camera.hpp). Input: CV_16UC1 or CV_8UC1, in ADU (as core/render.hpp produces).
//
// Pipeline (docs/extraction.md):
//   1. background: the image is cut into tiles of ~background_tile_px; per tile a
//      sigma-clipped level (median and MAD of a subsample set the clip window, then the
//      clipped mean of every background_row_step-th row's pixels), interpolated bicubically (Catmull-Rom, linear beyond the
//      outer tile centres); then per tile the noise of the background-subtracted image (the
//      clipped standard deviation, twice), interpolated bilinearly. Copes with gradients and
//      smooth glow (moonlight) larger than a couple of tiles.
//   2. known hot pixels (a list, from configuration or HotPixelLearner) are replaced by the
//      median of their neighbours in the background-subtracted image.
//   3. detection: the background-subtracted image, optionally smoothed by the PSF (matched
//      filter), is thresholded at threshold_sigma times the LOCAL noise of that image;
//      8-connected components (cv::connectedComponentsWithStats).
//   4. rejection, in this order: too large (area > max_area_px); single-pixel events (hot
//      pixels, cosmic rays that hit one pixel: the brightest pixel holds more than
//      single_pixel_fraction of its 3 x 3 neighbourhood); too small (area < min_area_px);
//      sharper than the PSF (cosmic rays: the brightest 2 x 2 block holds significantly
//      more than sharpness_limit of the 4 x 4 block around it).
//   5. measurement: flux = background-subtracted sum over the window (the component's
//      bounding box grown by window_margin_px); centroid: an iterated Gaussian-weighted
//      centroid, with round weights for a compact source (optionally refined by a 2-D
//      Gaussian fit) and elliptical ones along a streak (covering all of it: the centroid of
//      a linear streak is its midpoint, the mid-exposure position; no Gaussian fit); for
//      saturated sources the plain intensity-weighted centroid over the window. Pixels of
//      other components are left out of every sum.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/config.hpp"

namespace astrodeck {

namespace detail {
struct ExtractionWorkspace;  // StarExtractor's work images (core/src/extraction.cpp)
}  // namespace detail

// Defaults suit the simulator's sensor (core/render.hpp ImagingConfig defaults: PSF sigma
// 0.8 px, ~6.4 ADU of background noise, 16 bit).
struct ExtractionConfig {
  // Expected image size; 0 accepts any. A mismatch is BadImageReason::kWrongSize.
  int expected_width_px = 0;
  int expected_height_px = 0;

  // --- background -----------------------------------------------------------------------
  // Tile edge: the image is split into max(1, size / tile) tiles per axis. Structure in the
  // background smaller than ~2 tiles is not followed.
  int background_tile_px = 32;
  // Pixels further than this many sigmas from the tile's level are left out of its level
  // and noise.
  double background_clip_sigma = 3.0;
  // The level and noise of a whole frame's tiles use every background_row_step-th row (1:
  // every pixel; 4: a 32 px tile's 256 pixels, a quarter of the cost of the three clipped
  // passes, and the attitude errors of the bundled scenarios within 1 % of every row's).
  // Saturated pixels are counted on every row. Windows (tracking) always use every row.
  int background_row_step = 4;
  // Floor of the per-tile noise (integer images have at least quantisation noise; keeps a
  // flat or all-zero image from detecting single-ADU steps).
  double min_noise_adu = 0.5;

  // --- detection --------------------------------------------------------------------------
  // Detection threshold in sigmas of the local noise of the detection image (the smoothed
  // image when matched_filter is on: its noise is sigma * sum(k^2)^0.5 of the kernel).
  double threshold_sigma = 5.0;
  // Expected PSF (Gaussian) sigma: the matched filter, the centroid weights, the Gaussian
  // fit's start and the SNR's noise-equivalent area.
  double psf_sigma_px = 0.8;
  // Detect on the image smoothed by a Gaussian of psf_sigma_px (about 1.6 x the single-pixel
  // SNR for a 0.8 px PSF); off: threshold the raw background-subtracted image.
  bool matched_filter = true;
  // Component area limits, pixels of the detection mask (8-connected).
  int min_area_px = 2;
  int max_area_px = 1000;

  // --- rejection --------------------------------------------------------------------------
  // A component whose brightest pixel holds more than this fraction of the background-
  // subtracted sum of its 3 x 3 neighbourhood is a single-pixel event (hot pixel, cosmic ray
  // on one pixel). A 0.8 px PSF gives at most 0.25.
  double single_pixel_fraction = 0.6;
  // A component whose brightest 2 x 2 block (one containing the brightest pixel) holds more
  // than this fraction of the 4 x 4 block around it, by more than 3 sigmas of the noise, is
  // sharper than the PSF (cosmic ray). A 0.8 px PSF gives at most ~0.64, a cosmic-ray hit
  // (core/render.hpp, sigma 0.25 px) ~1.
  double sharpness_limit = 0.85;

  // --- measurement ------------------------------------------------------------------------
  // The centroid and flux window is the component's bounding box grown by this margin.
  int window_margin_px = 3;
  // The centroid's Gaussian weights are this many times the spot's size: the PSF's
  // sqrt(psf_sigma^2 + 1/12) for a compact source, the footprint's axes for a streak. Wider
  // than the spot costs a little noise but removes the pixel-phase bias (~0.01 px at 1.0) of
  // weights sampled at pixel centres.
  double centroid_weight_scale = 1.5;
  // A source whose footprint's second-moment axis ratio (major / minor) exceeds this (and
  // whose major axis exceeds the PSF's) is a streak: elliptical weights along it, no
  // Gaussian fit.
  double elongation_limit = 1.5;
  // Refine compact unsaturated sources by a 6-parameter fit (amplitude, column, row, two
  // sigmas, background offset) of a pixel-integrated Gaussian, Levenberg-Marquardt.
  bool gaussian_fit = false;
  int gaussian_fit_max_iterations = 10;
  // Streaks: fit a PSF-blurred line segment (centre, length, angle, flux, offset) instead of
  // the weighted centroid, which has almost no restoring force along a flat-topped streak.
  bool streak_fit = true;
  int streak_fit_max_iterations = 20;

  // --- detector ---------------------------------------------------------------------------
  // Pixels at or above this raw value are saturated; 0 = the type's top code (255 or 65535).
  // A sensor that saturates at full well below the top code needs its own value (the
  // simulator's defaults clip at bias + full_well / gain = 60200 ADU).
  double saturation_adu = 0.0;
  // A frame with more than this fraction of saturated pixels is BadImageReason::kSaturated.
  double max_saturated_fraction = 0.05;
  // Electrons per ADU; 0 = unknown: no flux in electrons, and the SNR leaves out the star's
  // own shot noise.
  double gain_e_per_adu = 0.0;

  ConfigIssues Validate() const;
};

enum class ExtractionStatus {
  kOk,
  kBadImage,       // see ExtractionResult::reason
  kInvalidConfig,  // ExtractionConfig::Validate() is not empty
};

enum class BadImageReason {
  kNone,
  kEmpty,      // no pixels
  kWrongType,  // not CV_8UC1 or CV_16UC1 (e.g. 3 channels, float)
  kWrongSize,  // not expected_width_px x expected_height_px
  kSaturated,  // more than max_saturated_fraction of the pixels saturated (sun, blinding)
};
const char* BadImageReasonName(BadImageReason reason);

enum class CentroidMethod {
  kWeighted,     // iterated Gaussian-weighted centroid (round or, for streaks, elliptical)
  kGaussianFit,  // 2-D Gaussian fit (config.gaussian_fit, compact unsaturated sources)
  kStreakFit,    // blurred line-segment fit (config.streak_fit, unsaturated streaks)
  kMoments,      // plain intensity-weighted centroid over the window (saturated sources, or
                 // when the weighted centroid does not converge)
};

struct DetectedStar {
  PixelCoord centroid;         // sub-pixel; for a streak its midpoint (mid-exposure)
  double flux_adu = 0.0;       // background-subtracted sum over the window
  std::optional<double> flux_e;  // flux_adu * gain when the gain is known
  double peak_adu = 0.0;       // brightest pixel above the background
  double background_adu = 0.0;  // local background level at the centroid
  double noise_adu = 0.0;      // local background noise (one pixel, sigma) at the centroid
  // flux / sqrt(flux / gain + A * noise^2): A = 4 pi sigma_major sigma_minor is the
  // noise-equivalent area of a Gaussian spot (for a point source at least that of the PSF,
  // 4 pi (psf_sigma^2 + 1/12)); the shot term only with a known gain.
  double snr = 0.0;
  int area_px = 0;             // pixels of the detection component
  bool saturated = false;      // some footprint pixel at or above the saturation level
  int saturated_pixels = 0;
  bool elongated = false;      // axis ratio above elongation_limit (treated as a streak)
  bool at_edge = false;        // the window was clipped by the image border
  CentroidMethod method = CentroidMethod::kWeighted;
  // kStreakFit only: the fitted trail length and the fit's 1-sigma centroid error along the
  // trail (the larger axis), pixels; 0 otherwise.
  double streak_length_px = 0.0;
  double centroid_sigma_px = 0.0;
  // Second moments of the footprint (background-subtracted values of the component's pixels):
  // sigmas along the major and minor axes and the major axis' angle from +column toward
  // +row, in (-pi/2, pi/2]. Thresholding truncates faint sources: smaller than the true spot.
  double sigma_major_px = 0.0;
  double sigma_minor_px = 0.0;
  double angle_rad = 0.0;
  double Elongation() const { return sigma_minor_px > 0.0 ? sigma_major_px / sigma_minor_px : 0.0; }
};

// Candidates rejected, by the first reason that applied.
struct RejectionCounts {
  int too_small = 0;
  int too_large = 0;
  int single_pixel = 0;  // hot pixels and one-pixel cosmic-ray hits
  int cosmic_ray = 0;    // sharper than the PSF but not a single pixel
  int Total() const { return too_small + too_large + single_pixel + cosmic_ray; }
};

struct ExtractionResult {
  ExtractionStatus status = ExtractionStatus::kOk;
  BadImageReason reason = BadImageReason::kNone;
  std::vector<DetectedStar> stars;  // brightest (flux) first
  RejectionCounts rejected;
  // Positions of this frame's single-pixel events: the rejected candidates, and the
  // pixels of the supplied hot-pixel list that were still isolated bright pixels (above the
  // threshold of the unsmoothed image). HotPixelLearner counts them over frames.
  std::vector<cv::Point> single_pixel_events;  // (x = column, y = row)
  int hot_pixels_masked = 0;  // pixels of the hot-pixel list inside the image
  int saturated_pixels = 0;   // in the whole frame
  int candidates = 0;         // connected components before rejection
  // Medians over the tiles of the background level and noise (ADU).
  double background_level_adu = 0.0;
  double background_noise_adu = 0.0;
  int width_px = 0;
  int height_px = 0;
  // ExtractWindows: the merged windows searched and their pixels; 0 for a whole frame.
  int windows = 0;
  long windows_px = 0;
  bool Ok() const { return status == ExtractionStatus::kOk; }
};

// Reusable extractor: keeps its work images between calls (a 1024 x 1024 frame needs
// ~15 MB), so one instance per thread; Extract is not safe to call concurrently.
class StarExtractor {
 public:
  explicit StarExtractor(const ExtractionConfig& config = ExtractionConfig{});
  ~StarExtractor();
  StarExtractor(StarExtractor&&) noexcept;
  StarExtractor& operator=(StarExtractor&&) noexcept;
  StarExtractor(const StarExtractor&) = delete;
  StarExtractor& operator=(const StarExtractor&) = delete;

  // `hot_pixels`: known hot pixels (x = column, y = row); those outside the image are
  // ignored. Returns kInvalidConfig if the config does not validate.
  ExtractionResult Extract(const cv::Mat& image, const std::vector<cv::Point>& hot_pixels = {});

  // Windowed extraction (tracking mode): only inside `windows` (image coordinates; clipped to
  // the image, and windows that overlap merged into their bounding box until none do). Each
  // merged window goes through the same steps as a whole frame (Extract), as a sub-image with
  // its own background tiles (a window smaller than two tiles has one level and noise);
  // centroids and events come back in image coordinates. at_edge marks a source clipped by
  // its window's border. The frame is kSaturated when more than max_saturated_fraction of the
  // windows' pixels are saturated. The result's background level and noise are the medians
  // over the windows; `windows_px` counts the pixels searched.
  ExtractionResult ExtractWindows(const cv::Mat& image, const std::vector<cv::Rect>& windows,
                                  const std::vector<cv::Point>& hot_pixels = {});

  const ExtractionConfig& config() const { return config_; }

 private:
  // The checks both entry points make (config, type, size); false with `result` filled.
  bool Accept(const cv::Mat& image, ExtractionResult* result) const;
  double Saturation(const cv::Mat& image) const;

  ExtractionConfig config_;
  bool config_valid_ = false;
  std::unique_ptr<detail::ExtractionWorkspace> work_;
};

// One-shot convenience: a StarExtractor(config).Extract(image, hot_pixels).
ExtractionResult ExtractStars(const cv::Mat& image, const ExtractionConfig& config,
                              const std::vector<cv::Point>& hot_pixels = {});

// --- hot-pixel learning ---------------------------------------------------------------------

struct HotPixelLearnerConfig {
  // Frames remembered (a sliding window).
  int window_frames = 10;
  // A pixel is hot when it was a single-pixel event in at least this fraction of the
  // remembered frames...
  double min_fraction = 0.7;
  // ...and at least this many frames have been seen.
  int min_frames = 5;
  ConfigIssues Validate() const;
};

// Learns the persistent hot pixels of a sensor from the single-pixel events of successive
// extractions. Cosmic rays and noise spikes hit a given pixel once; a hot pixel fires in
// nearly every frame. Pass the learned list back to StarExtractor::Extract: its pixels stay
// counted (ExtractionResult::single_pixel_events includes hot-list pixels that still fire),
// so a pixel that cools down drops out after the window slides past it.
class HotPixelLearner {
 public:
  // `config` must satisfy config.Validate().empty(); asserted in debug builds.
  explicit HotPixelLearner(const HotPixelLearnerConfig& config = HotPixelLearnerConfig{});

  // Adds one frame's events; results that are not kOk are ignored (returns false).
  bool AddFrame(const ExtractionResult& result);
  // Pixels that were events in >= max(1, ceil(min_fraction * frames())) of the remembered
  // frames; empty before min_frames frames. Sorted by row, then column.
  std::vector<cv::Point> HotPixels() const;
  int frames() const { return static_cast<int>(frames_.size()); }
  void Reset();

 private:
  static std::uint64_t Key(const cv::Point& p);
  HotPixelLearnerConfig config_;
  std::deque<std::vector<std::uint64_t>> frames_;  // each frame's distinct event keys
  std::unordered_map<std::uint64_t, int> counts_;  // key -> frames with an event
};

}  // namespace astrodeck
