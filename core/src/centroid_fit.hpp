// Internal to core (not installed): the per-source centroid estimators of the extractor
// (extraction.cpp), in a file of their own. Pixels are (column, row); `residual` is the
// image minus the background (CV_32F) and `labels` the connected components (CV_32S, 0 =
// background); a source may use its own pixels and the background's, never another's.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>

namespace astrodeck::detail {

inline constexpr double kInvSqrtTwoPi = 0.39894228040143267794;
inline constexpr double kSqrtHalf = 0.70710678118654752440;

struct Box {
  int x0, y0, x1, y1;  // inclusive
};

inline Box ClipBox(int x0, int y0, int x1, int y1, int width, int height) {
  return {std::max(x0, 0), std::max(y0, 0), std::min(x1, width - 1), std::min(y1, height - 1)};
}

// Pixel (c, r) may enter the sums of component `label`: it is background or that component.
inline bool Usable(const int* label_row, int c, int label) { return label_row[c] == 0 || label_row[c] == label; }

// A symmetric 2 x 2 covariance (pixels^2), column-row.
struct Covariance {
  double cc = 0.0, cr = 0.0, rr = 0.0;
  double Det() const { return cc * rr - cr * cr; }
};

// Iterated Gaussian-weighted centroid: weights exp(-d' W^-1 d / 2) around the current
// estimate, W = `weight`. For a Gaussian spot of covariance S the weighted mean moves only
// W (S + W)^-1 of the way to the spot's centre; each step is scaled up by (S + W) W^-1 (this
// sets the speed, not the fixed point, which for any point-symmetric spot, round or a linear
// streak, is its centre). The weights make it far less noisy than a plain centroid over a
// window, and insensitive to a background offset. False if it does not converge or wanders.
bool WeightedCentroid(const cv::Mat& residual, const cv::Mat& labels, int label, const Covariance& weight,
                      const Covariance& spot, double* col, double* row);

// Pixel noise: `noise` ADU per pixel plus shot noise with `gain` e-/ADU (0: none).
struct PixelNoise {
  double noise_adu = 0.0;
  double gain_e_per_adu = 0.0;
  double Variance(double value_adu) const {
    return noise_adu * noise_adu + (gain_e_per_adu > 0.0 ? std::max(value_adu, 0.0) / gain_e_per_adu : 0.0);
  }
};

// Levenberg-Marquardt fit of a motion-blurred star: a uniform line segment of half-length h
// through (col, row) at angle phi (from +column toward +row), blurred by the PSF, plus an
// offset b. With s = sqrt(psf^2 + 1/12) (pixel integration folded into the PSF), a the
// coordinate along the segment and t across it, the model at a pixel centre is
//     m = b + F / (2h) * N(t; s) * [Phi((a + h) / s) - Phi((a - h) / s)],
// N the normal density and Phi its integral. Parameters (col, row, h, phi, F, b); the
// Jacobian is analytic. The weighted centroid of a flat-topped streak has almost no
// restoring force along it (noise moves it freely); the fit uses the two ends, where the
// position information is. On success returns the centre, the fitted length and the 1-sigma
// along-streak error from the fit's covariance.
struct StreakStart {
  double col = 0.0, row = 0.0;  // the weighted centroid
  double sigma_major_px = 0.0;  // the footprint's major axis
  double angle_rad = 0.0;       // of the major axis, from +column toward +row
  double flux_adu = 0.0;
};
struct StreakFitResult {
  double col = 0.0, row = 0.0;
  double length_px = 0.0;
  double sigma_along_px = 0.0;
  double sigma_across_px = 0.0;
};
bool StreakFit(const cv::Mat& residual, const cv::Mat& labels, int label, double psf_sigma, const PixelNoise& noise,
               int max_iterations, const StreakStart& start, StreakFitResult* out);

// Levenberg-Marquardt fit of b + A * X(c) * Y(r), X and Y pixel-integrated Gaussians
// (column, row, sigma_c, sigma_r), weighted by the inverse pixel variance. Starts at (col, row)
// with the PSF sigma; false (and no change) unless it converges to a plausible spot.
bool GaussianFit(const cv::Mat& residual, const cv::Mat& labels, int label, double psf_sigma, const PixelNoise& noise,
                 int max_iterations, double* col, double* row);

}  // namespace astrodeck::detail
