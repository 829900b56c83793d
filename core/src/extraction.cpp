#include "astrodeck/core/extraction.hpp"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "astrodeck/core/frames.hpp"
#include "centroid_fit.hpp"
#include "components.hpp"
#include "pixel_loops.hpp"
#include "validation.hpp"

namespace astrodeck {
namespace {

using detail::Box;
using detail::CheckClosed;
using detail::CheckPositive;
using detail::ClipBox;
using detail::Covariance;
using detail::kInvSqrtTwoPi;
using detail::kSqrtHalf;
using detail::PixelNoise;
using detail::StreakFitResult;
using detail::Usable;

constexpr double kMadToSigma = 1.4826022185056018;  // 1 / Phi^-1(3/4)
// A candidate is rejected as sharper than the PSF only at this significance (sigmas).
constexpr double kSharpnessSignificance = 3.0;
// The per-pixel loops work in blocks of kLanes independent lanes so that GCC vectorises them
// at -O2 (its cheap cost model leaves plain loops of unknown length scalar).
constexpr int kLanes = 8;

// ---- background grid -------------------------------------------------------------------------

// Tiles along one axis: max(1, size / tile) of them, sizes differing by at most one pixel.
struct TileAxis {
  std::vector<int> bounds;      // n + 1 boundaries: tile i is [bounds[i], bounds[i + 1])
  std::vector<double> centres;  // n tile centres (pixel coordinates)
};

TileAxis MakeTileAxis(int size, int tile) {
  const int n = std::max(1, size / tile);
  TileAxis axis;
  axis.bounds.resize(static_cast<std::size_t>(n) + 1);
  axis.centres.resize(static_cast<std::size_t>(n));
  for (int i = 0; i <= n; ++i) {
    axis.bounds[static_cast<std::size_t>(i)] =
        static_cast<int>(static_cast<long long>(i) * size / n);
  }
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    axis.centres[k] = 0.5 * (axis.bounds[k] + axis.bounds[k + 1] - 1);
  }
  return axis;
}

// Interpolation weights of one output pixel on (up to) four grid nodes.
struct Tap {
  std::array<int, 4> index{};
  std::array<float, 4> weight{};
};

enum class Interpolation {
  kCubic,           // Catmull-Rom between centres, linear extrapolation beyond the end ones
  kLinearClamped,   // linear between centres, constant beyond
};

// Weights for every pixel 0..size-1 of an axis with grid nodes at `centres`.
std::vector<Tap> AxisTaps(const std::vector<double>& centres, int size, Interpolation mode) {
  const int n = static_cast<int>(centres.size());
  std::vector<Tap> taps(static_cast<std::size_t>(size));
  int interval = 0;
  for (int p = 0; p < size; ++p) {
    Tap& tap = taps[static_cast<std::size_t>(p)];
    if (n == 1) {
      tap.weight[0] = 1.0F;
      continue;
    }
    const double x = p;
    if (x <= centres.front() || x >= centres.back()) {
      const bool low = x <= centres.front();
      if (mode == Interpolation::kLinearClamped) {
        tap.index[0] = low ? 0 : n - 1;
        tap.weight[0] = 1.0F;
      } else {
        const int i = low ? 0 : n - 2;
        const auto k = static_cast<std::size_t>(i);
        const double u = (x - centres[k]) / (centres[k + 1] - centres[k]);
        tap.index[0] = i;
        tap.index[1] = i + 1;
        tap.weight[0] = static_cast<float>(1.0 - u);
        tap.weight[1] = static_cast<float>(u);
      }
      continue;
    }
    while (interval < n - 2 && x >= centres[static_cast<std::size_t>(interval) + 1]) ++interval;
    const int i = interval;
    const auto k = static_cast<std::size_t>(i);
    const double u = (x - centres[k]) / (centres[k + 1] - centres[k]);
    if (mode == Interpolation::kLinearClamped) {
      tap.index[0] = i;
      tap.index[1] = i + 1;
      tap.weight[0] = static_cast<float>(1.0 - u);
      tap.weight[1] = static_cast<float>(u);
      continue;
    }
    // Catmull-Rom on nodes i-1 .. i+2; a missing end node is the linear extrapolation of
    // the two nearest (g[-1] = 2 g[0] - g[1], g[n] = 2 g[n-1] - g[n-2]).
    const double u2 = u * u, u3 = u2 * u;
    std::array<double, 4> w = {0.5 * (-u3 + 2.0 * u2 - u), 0.5 * (3.0 * u3 - 5.0 * u2 + 2.0),
                               0.5 * (-3.0 * u3 + 4.0 * u2 + u), 0.5 * (u3 - u2)};
    std::array<int, 4> index = {i - 1, i, i + 1, i + 2};
    if (index[0] < 0) {
      w[1] += 2.0 * w[0];
      w[2] -= w[0];
      w[0] = 0.0;
      index[0] = i;
    }
    if (index[3] > n - 1) {
      w[2] += 2.0 * w[3];
      w[1] -= w[3];
      w[3] = 0.0;
      index[3] = i + 1;
    }
    for (std::size_t j = 0; j < 4; ++j) {
      tap.index[j] = index[j];
      tap.weight[j] = static_cast<float>(w[j]);
    }
  }
  return taps;
}

// Grid (ny x nx, CV_32F) interpolated along x at every column: ny rows of `width` values.
ASTRODECK_PIXEL_LOOP void InterpolateRows(const cv::Mat& grid, const std::vector<Tap>& taps_x, cv::Mat& rows) {
  const int width = static_cast<int>(taps_x.size());
  rows.create(grid.rows, width, CV_32F);
  for (int j = 0; j < grid.rows; ++j) {
    const float* g = grid.ptr<float>(j);
    float* out = rows.ptr<float>(j);
    for (int x = 0; x < width; ++x) {
      const Tap& t = taps_x[static_cast<std::size_t>(x)];
      out[x] = t.weight[0] * g[t.index[0]] + t.weight[1] * g[t.index[1]] +
               t.weight[2] * g[t.index[2]] + t.weight[3] * g[t.index[3]];
    }
  }
}

// One full-resolution row from the x-interpolated rows.
ASTRODECK_PIXEL_LOOP void InterpolateColumn(const cv::Mat& rows, const Tap& t, float* out) {
  const float* r0 = rows.ptr<float>(t.index[0]);
  const float* r1 = rows.ptr<float>(t.index[1]);
  const float* r2 = rows.ptr<float>(t.index[2]);
  const float* r3 = rows.ptr<float>(t.index[3]);
  const float w0 = t.weight[0], w1 = t.weight[1], w2 = t.weight[2], w3 = t.weight[3];
  const int n = rows.cols;
  int x = 0;
  if (w2 == 0.0F && w3 == 0.0F) {
    // Two taps (bilinear, and cubic beyond the outer tile centres): the same values, since
    // adding 0 * r changes no finite sum.
    for (; x + kLanes <= n; x += kLanes) {
      std::array<float, kLanes> block;
      for (int k = 0; k < kLanes; ++k) block[static_cast<std::size_t>(k)] = w0 * r0[x + k] + w1 * r1[x + k];
      std::copy(block.begin(), block.end(), out + x);
    }
    for (; x < n; ++x) out[x] = w0 * r0[x] + w1 * r1[x];
    return;
  }
  for (; x + kLanes <= n; x += kLanes) {
    std::array<float, kLanes> block;
    for (int k = 0; k < kLanes; ++k) {
      block[static_cast<std::size_t>(k)] = w0 * r0[x + k] + w1 * r1[x + k] + w2 * r2[x + k] + w3 * r3[x + k];
    }
    std::copy(block.begin(), block.end(), out + x);
  }
  for (; x < n; ++x) out[x] = w0 * r0[x] + w1 * r1[x] + w2 * r2[x] + w3 * r3[x];
}

// residual = image - level, one row of n pixels.
template <typename Pixel>
ASTRODECK_PIXEL_LOOP void SubtractRow(const Pixel* in, const float* level, float* out, int n) {
  int c = 0;
  for (; c + kLanes <= n; c += kLanes) {
    std::array<float, kLanes> block;
    for (int k = 0; k < kLanes; ++k) block[static_cast<std::size_t>(k)] = static_cast<float>(in[c + k]) - level[c + k];
    std::copy(block.begin(), block.end(), out + c);
  }
  for (; c < n; ++c) out[c] = static_cast<float>(in[c]) - level[c];
}

// mask = 255 where detection > threshold, else 0; one row of n pixels.
ASTRODECK_PIXEL_LOOP void ThresholdRow(const float* detection, const float* threshold, std::uint8_t* out, int n) {
  int c = 0;
  for (; c + 2 * kLanes <= n; c += 2 * kLanes) {
    std::array<std::uint8_t, 2 * kLanes> block;
    for (int k = 0; k < 2 * kLanes; ++k) {
      block[static_cast<std::size_t>(k)] = detection[c + k] > threshold[c + k] ? 255 : 0;
    }
    std::copy(block.begin(), block.end(), out + c);
  }
  for (; c < n; ++c) out[c] = detection[c] > threshold[c] ? 255 : 0;
}

double GridAt(const cv::Mat& grid, const Tap& tx, const Tap& ty) {
  double value = 0.0;
  for (std::size_t j = 0; j < 4; ++j) {
    if (ty.weight[j] == 0.0F) continue;
    const float* g = grid.ptr<float>(ty.index[j]);
    double row_value = 0.0;
    for (std::size_t i = 0; i < 4; ++i) row_value += static_cast<double>(tx.weight[i]) * static_cast<double>(g[tx.index[i]]);
    value += static_cast<double>(ty.weight[j]) * row_value;
  }
  return value;
}

// Standard deviation of a unit normal truncated to [-c, c].
double TruncatedSigma(double c) {
  const double phi = kInvSqrtTwoPi * std::exp(-0.5 * c * c);
  const double mass = std::erf(c * kSqrtHalf);
  return std::sqrt(std::max(1.0 - 2.0 * c * phi / mass, 1e-6));
}

// Mean and standard deviation of the pixels of [x0, x1) x [y0, y1) within centre +- half;
// with CountSaturated also the pixels at or above `saturation`.
struct ClippedMoments {
  double n = 0.0;
  double mean = 0.0;  // relative to the centre
  double variance = 0.0;
  int saturated = 0;
};

// Only every row_step-th row enters the moments, chosen symmetric about the tile's middle
// (counted from the top in its upper half and from the bottom in its lower half, offset
// (row_step - 1) / 2): a gradient along the rows then biases the level no more than with every
// row. The saturated pixels are counted on every row.
template <typename Pixel, bool CountSaturated>
ASTRODECK_PIXEL_LOOP ClippedMoments ClippedPass(const cv::Mat& image, int x0, int x1, int y0, int y1, double centre,
                           double half, double saturation, int row_step) {
  const float c0 = static_cast<float>(centre);
  const float h = static_cast<float>(half);
  const float sat = static_cast<float>(saturation);
  double n = 0.0, s1 = 0.0, s2 = 0.0, saturated = 0.0;
  float ln[kLanes] = {}, l1[kLanes] = {}, l2[kLanes] = {}, ls[kLanes] = {};
  auto flush = [&] {  // float lanes into double sums every few rows (precision)
    for (int k = 0; k < kLanes; ++k) {
      n += static_cast<double>(ln[k]);
      s1 += static_cast<double>(l1[k]);
      s2 += static_cast<double>(l2[k]);
      saturated += static_cast<double>(ls[k]);
      ln[k] = l1[k] = l2[k] = ls[k] = 0.0F;
    }
  };
  const int offset = (row_step - 1) / 2;
  int sampled_rows = 0;
  for (int r = y0; r < y1; ++r) {
    const Pixel* row = image.ptr<Pixel>(r);
    const int from_top = r - y0, from_bottom = y1 - 1 - r;
    if ((from_top <= from_bottom ? from_top : from_bottom) % row_step != offset) {
      if constexpr (CountSaturated) {
        int c = x0;
        for (; c + kLanes <= x1; c += kLanes) {
          for (int k = 0; k < kLanes; ++k) ls[k] += static_cast<float>(static_cast<float>(row[c + k]) >= sat);
        }
        for (; c < x1; ++c) ls[0] += static_cast<float>(static_cast<float>(row[c]) >= sat);
      }
      continue;
    }
    int c = x0;
    for (; c + kLanes <= x1; c += kLanes) {
      for (int k = 0; k < kLanes; ++k) {
        const float v = static_cast<float>(row[c + k]);
        const float d = v - c0;
        const float inside = static_cast<float>((d >= -h) & (d <= h));
        ln[k] += inside;
        l1[k] += inside * d;
        l2[k] += inside * d * d;
        if constexpr (CountSaturated) ls[k] += static_cast<float>(v >= sat);
      }
    }
    for (; c < x1; ++c) {
      const float v = static_cast<float>(row[c]);
      const float d = v - c0;
      const float inside = static_cast<float>((d >= -h) & (d <= h));
      ln[0] += inside;
      l1[0] += inside * d;
      l2[0] += inside * d * d;
      if constexpr (CountSaturated) ls[0] += static_cast<float>(v >= sat);
    }
    if (++sampled_rows % 8 == 0) flush();
  }
  flush();
  ClippedMoments m;
  m.n = n;
  m.saturated = static_cast<int>(saturated);
  if (n > 0.0) {
    m.mean = s1 / n;
    m.variance = std::max(s2 / n - m.mean * m.mean, 0.0);
  }
  return m;
}

// The k-th smallest (0-based) of v[0..n), finite values: the value std::nth_element would put
// at k. For the subsample's few dozen values, counting each one's rank in a vectorised pass
// is several times faster than nth_element's branchy partitioning (which was a fifth of a
// whole frame); larger sets go to nth_element. v[n..padded) hold +inf (padded a multiple of
// kLanes), so the rank count runs in whole lanes: +inf is never below or equal to a finite
// value.
ASTRODECK_PIXEL_LOOP float KthSmallest(float* v, int n, int padded, int k) {
  if (n > 64) {
    std::nth_element(v, v + k, v + n);
    return v[k];
  }
  for (int i = 0; i < n; ++i) {
    const float x = v[i];
    int less[kLanes] = {}, equal[kLanes] = {};
    for (int j = 0; j < padded; j += kLanes) {
      for (int k2 = 0; k2 < kLanes; ++k2) {
        less[k2] += v[j + k2] < x ? 1 : 0;
        equal[k2] += v[j + k2] == x ? 1 : 0;
      }
    }
    int below = 0, same = 0;
    for (int k2 = 0; k2 < kLanes; ++k2) {
      below += less[k2];
      same += equal[k2];
    }
    if (below <= k && k < below + same) return x;
  }
  return v[k];  // not reached for finite values
}

// Median and MAD-based sigma of a sparse subsample (about 7 x 7 pixels) of a tile: only
// sets the first clip window, so a rough value is enough.
template <typename Pixel>
std::pair<double, double> SubsampleMedianSigma(const cv::Mat& image, int x0, int x1, int y0, int y1,
                                               std::vector<float>& samples) {
  const int stride_x = std::max(1, (x1 - x0 + 6) / 7);
  const int stride_y = std::max(1, (y1 - y0 + 6) / 7);
  samples.clear();
  for (int r = y0 + stride_y / 2; r < y1; r += stride_y) {
    const Pixel* row = image.ptr<Pixel>(r);
    for (int c = x0 + stride_x / 2; c < x1; c += stride_x) samples.push_back(static_cast<float>(row[c]));
  }
  if (samples.empty()) samples.push_back(static_cast<float>(image.ptr<Pixel>(y0)[x0]));
  const int n = static_cast<int>(samples.size()), k = n / 2;
  const int padded = (n + kLanes - 1) / kLanes * kLanes;
  samples.resize(static_cast<std::size_t>(padded), std::numeric_limits<float>::infinity());
  const float median = KthSmallest(samples.data(), n, padded, k);
  for (float& v : samples) v = std::abs(v - median);  // +inf stays +inf
  return {static_cast<double>(median), kMadToSigma * static_cast<double>(KthSmallest(samples.data(), n, padded, k))};
}

float MedianOf(const cv::Mat& grid) {
  std::vector<float> values(grid.begin<float>(), grid.end<float>());
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// ---- per-source measurements -----------------------------------------------------------------

double BoxSum(const cv::Mat& residual, int x0, int y0, int size) {
  const Box b = ClipBox(x0, y0, x0 + size - 1, y0 + size - 1, residual.cols, residual.rows);
  double sum = 0.0;
  for (int r = b.y0; r <= b.y1; ++r) {
    const float* row = residual.ptr<float>(r);
    for (int c = b.x0; c <= b.x1; ++c) sum += static_cast<double>(row[c]);
  }
  return sum;
}

// Is the spot at (col, row) significantly sharper than `limit`? Takes the brightest 2 x 2
// block containing (col, row) (sum s2) and the 4 x 4 block around it (s4): sharper when
// s2 > limit * s4 by more than `significance` sigmas of that difference's noise (`noise` per
// pixel; the 4 pixels of s2 and 12 others), so that noise on faint stars does not make them
// look sharp.
bool SharperThan(const cv::Mat& residual, int col, int row, double limit, double noise,
                 double significance) {
  double best_inner = -std::numeric_limits<double>::infinity();
  double outer = 0.0;
  for (int dy = -1; dy <= 0; ++dy) {
    for (int dx = -1; dx <= 0; ++dx) {
      const double inner = BoxSum(residual, col + dx, row + dy, 2);
      if (inner <= best_inner) continue;
      best_inner = inner;
      outer = BoxSum(residual, col + dx - 1, row + dy - 1, 4);
    }
  }
  const double excess = best_inner - limit * outer;
  const double excess_sigma =
      noise * std::sqrt(4.0 * (1.0 - limit) * (1.0 - limit) + 12.0 * limit * limit);
  return excess > significance * excess_sigma;
}

struct Footprint {
  int peak_col = 0;
  int peak_row = 0;
  double peak = -std::numeric_limits<double>::infinity();
  int saturated_pixels = 0;
  // Moments of max(residual, 0) over the component's pixels.
  double m0 = 0.0, m_c = 0.0, m_r = 0.0, m_cc = 0.0, m_rr = 0.0, m_cr = 0.0;
};

template <typename Pixel>
Footprint ScanFootprint(const cv::Mat& image, const cv::Mat& residual, const cv::Mat& labels,
                        int label, int left, int top, int width, int height, double saturation) {
  Footprint fp;
  for (int r = top; r < top + height; ++r) {
    const int* lab = labels.ptr<int>(r);
    const float* res = residual.ptr<float>(r);
    const Pixel* raw = image.ptr<Pixel>(r);
    for (int c = left; c < left + width; ++c) {
      if (lab[c] != label) continue;
      const double v = res[c];
      if (v > fp.peak) {
        fp.peak = v;
        fp.peak_col = c;
        fp.peak_row = r;
      }
      if (static_cast<double>(raw[c]) >= saturation) ++fp.saturated_pixels;
      const double w = std::max(v, 0.0);
      fp.m0 += w;
      fp.m_c += w * c;
      fp.m_r += w * r;
      fp.m_cc += w * c * c;
      fp.m_rr += w * r * r;
      fp.m_cr += w * c * r;
    }
  }
  return fp;
}

std::uint64_t PixelKey(int col, int row) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(row)) << 32) |
         static_cast<std::uint64_t>(static_cast<std::uint32_t>(col));
}

}  // namespace

// ---- the pipeline ----------------------------------------------------------------------------

struct detail::ExtractionWorkspace {
  cv::Mat residual;   // CV_32F image - background, hot pixels patched
  cv::Mat detection;  // CV_32F residual smoothed by the PSF (matched_filter)
  cv::Mat mask;       // CV_8U detection > threshold
  cv::Mat labels;     // CV_32S, the labeller's (0 = background)
  detail::ComponentLabeller labeller;
  const std::vector<detail::ComponentBox>* components = nullptr;  // label k is (*components)[k - 1]
  cv::Mat level_grid, noise_grid, threshold_grid;  // CV_32F, tiles
  cv::Mat level_rows, threshold_rows;             // grids interpolated along x
  std::vector<float> samples;
  std::vector<float> row_buffer;
};

namespace {

// One frame through the extractor, step by step (extraction.hpp): each numbered step a
// method, over the workspace's buffers.
template <typename Pixel>
class FrameExtraction {
 public:
  FrameExtraction(const cv::Mat& image, const ExtractionConfig& config, double saturation,
                  detail::ExtractionWorkspace& work, ExtractionResult& result)
      : image_(image),
        config_(config),
        saturation_(saturation),
        work_(work),
        result_(result),
        width_(image.cols),
        height_(image.rows),
        axis_x_(MakeTileAxis(width_, config.background_tile_px)),
        axis_y_(MakeTileAxis(height_, config.background_tile_px)),
        sigma_eff2_(config.psf_sigma_px * config.psf_sigma_px + 1.0 / 12.0) {}

  void Run(const std::vector<cv::Point>& hot_pixels) {
    if (!EstimateBackgroundLevel()) return;
    SubtractBackground();
    EstimateNoise();
    PatchHotPixels(hot_pixels);
    ThresholdDetectionImage();
    MeasureComponents();
  }

 private:
  int nx() const { return static_cast<int>(axis_x_.centres.size()); }
  int ny() const { return static_cast<int>(axis_y_.centres.size()); }
  int BoundX(int i) const { return axis_x_.bounds[static_cast<std::size_t>(i)]; }
  int BoundY(int j) const { return axis_y_.bounds[static_cast<std::size_t>(j)]; }
  double NoiseAt(int c, int r) const {
    return GridAt(work_.noise_grid, linear_x_[static_cast<std::size_t>(c)], linear_y_[static_cast<std::size_t>(r)]);
  }
  // A single hot or cosmic pixel: above threshold and most of its 3 x 3 block's flux.
  bool IsSinglePixelEvent(int c, int r, double value) const {
    const double block = BoxSum(work_.residual, c - 1, r - 1, 3);
    return value >= config_.threshold_sigma * NoiseAt(c, r) &&
           (block <= 0.0 || value > config_.single_pixel_fraction * block);
  }

  // 1. Background level per tile (and the saturated pixels). Level: the mean of the pixels
  // within clip sigmas of a subsample's median (sigma from its MAD, floored); robust against
  // stars, and continuous (the median of integer data is not). The first sigma also seeds
  // the noise. False (a bad image) when too much of the frame is saturated.
  bool EstimateBackgroundLevel() {
    work_.level_grid.create(ny(), nx(), CV_32F);
    work_.noise_grid.create(ny(), nx(), CV_32F);
    int saturated_pixels = 0;
    const double clip = config_.background_clip_sigma;
    for (int j = 0; j < ny(); ++j) {
      for (int i = 0; i < nx(); ++i) {
        const int x0 = BoundX(i), x1 = BoundX(i + 1), y0 = BoundY(j), y1 = BoundY(j + 1);
        const auto [median, mad_sigma] = SubsampleMedianSigma<Pixel>(image_, x0, x1, y0, y1, work_.samples);
        const double sigma0 = std::max(mad_sigma, config_.min_noise_adu);
        const ClippedMoments m = ClippedPass<Pixel, true>(image_, x0, x1, y0, y1, median, clip * sigma0, saturation_,
                                                            config_.background_row_step);
        work_.level_grid.at<float>(j, i) = static_cast<float>(median + m.mean);
        work_.noise_grid.at<float>(j, i) = static_cast<float>(sigma0);
        saturated_pixels += m.saturated;
      }
    }
    result_.saturated_pixels = saturated_pixels;
    result_.background_level_adu = static_cast<double>(MedianOf(work_.level_grid));
    if (static_cast<double>(saturated_pixels) >
        config_.max_saturated_fraction * static_cast<double>(width_) * static_cast<double>(height_)) {
      result_.status = ExtractionStatus::kBadImage;
      result_.reason = BadImageReason::kSaturated;
      return false;
    }
    return true;
  }

  // 2. Residual = image - the background interpolated (bicubic) between tile centres.
  void SubtractBackground() {
    cubic_x_ = AxisTaps(axis_x_.centres, width_, Interpolation::kCubic);
    cubic_y_ = AxisTaps(axis_y_.centres, height_, Interpolation::kCubic);
    linear_x_ = AxisTaps(axis_x_.centres, width_, Interpolation::kLinearClamped);
    linear_y_ = AxisTaps(axis_y_.centres, height_, Interpolation::kLinearClamped);
    InterpolateRows(work_.level_grid, cubic_x_, work_.level_rows);
    work_.residual.create(height_, width_, CV_32F);
    work_.row_buffer.resize(static_cast<std::size_t>(width_));
    float* level_row = work_.row_buffer.data();
    for (int r = 0; r < height_; ++r) {
      InterpolateColumn(work_.level_rows, cubic_y_[static_cast<std::size_t>(r)], level_row);
      SubtractRow(image_.ptr<Pixel>(r), level_row, work_.residual.ptr<float>(r), width_);
    }
  }

  // Noise per tile from the residual (a gradient or glow inside a tile does not count): the
  // clipped standard deviation, corrected for the truncation, twice (the first window comes
  // from the level's rough sigma).
  void EstimateNoise() {
    const double truncated_sigma = TruncatedSigma(config_.background_clip_sigma);
    const double clip = config_.background_clip_sigma;
    for (int j = 0; j < ny(); ++j) {
      for (int i = 0; i < nx(); ++i) {
        const int x0 = BoundX(i), x1 = BoundX(i + 1), y0 = BoundY(j), y1 = BoundY(j + 1);
        double centre = 0.0;
        double sigma = static_cast<double>(work_.noise_grid.at<float>(j, i));
        for (int pass = 0; pass < 2; ++pass) {
          const ClippedMoments m =
              ClippedPass<float, false>(work_.residual, x0, x1, y0, y1, centre, clip * sigma, 0.0,
                                        config_.background_row_step);
          if (m.n < 2.0) break;
          centre += m.mean;
          sigma = std::max(std::sqrt(m.variance) / truncated_sigma, config_.min_noise_adu);
        }
        work_.noise_grid.at<float>(j, i) = static_cast<float>(sigma);
      }
    }
    result_.background_noise_adu = static_cast<double>(MedianOf(work_.noise_grid));
  }

  // 3. Known hot pixels: record those still firing, then replace each by the median of its
  // non-hot neighbours.
  void PatchHotPixels(const std::vector<cv::Point>& hot_pixels) {
    std::vector<std::uint64_t> hot_keys;
    hot_keys.reserve(hot_pixels.size());
    for (const cv::Point& p : hot_pixels) {
      if (p.x >= 0 && p.x < width_ && p.y >= 0 && p.y < height_) hot_keys.push_back(PixelKey(p.x, p.y));
    }
    std::sort(hot_keys.begin(), hot_keys.end());
    hot_keys.erase(std::unique(hot_keys.begin(), hot_keys.end()), hot_keys.end());
    result_.hot_pixels_masked = static_cast<int>(hot_keys.size());
    if (hot_keys.empty()) return;
    std::vector<float> patches(hot_keys.size());
    for (std::size_t k = 0; k < hot_keys.size(); ++k) {
      const int c = static_cast<int>(hot_keys[k] & 0xffffffffu);
      const int r = static_cast<int>(hot_keys[k] >> 32);
      if (IsSinglePixelEvent(c, r, work_.residual.at<float>(r, c))) result_.single_pixel_events.emplace_back(c, r);
      patches[k] = MedianOfNonHotNeighbours(hot_keys, c, r);
    }
    for (std::size_t k = 0; k < hot_keys.size(); ++k) {
      work_.residual.at<float>(static_cast<int>(hot_keys[k] >> 32), static_cast<int>(hot_keys[k] & 0xffffffffu)) =
          patches[k];
    }
  }

  float MedianOfNonHotNeighbours(const std::vector<std::uint64_t>& hot_keys, int c, int r) const {
    std::array<float, 8> neighbours{};
    std::size_t n = 0;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int cc = c + dc, rr = r + dr;
        if ((dc == 0 && dr == 0) || cc < 0 || rr < 0 || cc >= width_ || rr >= height_) continue;
        if (std::binary_search(hot_keys.begin(), hot_keys.end(), PixelKey(cc, rr))) continue;
        neighbours[n++] = work_.residual.at<float>(rr, cc);
      }
    }
    if (n == 0) return 0.0F;
    for (std::size_t a = 1; a < n; ++a) {  // insertion sort of <= 8 values
      for (std::size_t b = a; b > 0 && neighbours[b - 1] > neighbours[b]; --b) std::swap(neighbours[b - 1], neighbours[b]);
    }
    return n % 2 == 1 ? neighbours[n / 2] : 0.5F * (neighbours[n / 2 - 1] + neighbours[n / 2]);
  }

  // 4. Detection image (the residual, or matched-filtered by the PSF) above the threshold
  // interpolated (bilinear) between tiles.
  void ThresholdDetectionImage() {
    double noise_gain = 1.0;
    const cv::Mat* detection = &work_.residual;
    if (config_.matched_filter) {
      const int ksize = 2 * static_cast<int>(std::ceil(3.0 * config_.psf_sigma_px)) + 1;
      const cv::Mat kernel = cv::getGaussianKernel(ksize, config_.psf_sigma_px, CV_32F);
      noise_gain = kernel.dot(kernel);  // 2-D: sqrt(sum k2d^2) = sum k1d^2
      cv::sepFilter2D(work_.residual, work_.detection, CV_32F, kernel, kernel, cv::Point(-1, -1), 0.0,
                      cv::BORDER_REFLECT_101);
      detection = &work_.detection;
    }
    work_.noise_grid.convertTo(work_.threshold_grid, CV_32F, config_.threshold_sigma * noise_gain);
    InterpolateRows(work_.threshold_grid, linear_x_, work_.threshold_rows);
    work_.mask.create(height_, width_, CV_8U);
    float* threshold_row = work_.row_buffer.data();
    for (int r = 0; r < height_; ++r) {
      InterpolateColumn(work_.threshold_rows, linear_y_[static_cast<std::size_t>(r)], threshold_row);
      ThresholdRow(detection->ptr<float>(r), threshold_row, work_.mask.ptr<std::uint8_t>(r), width_);
    }
  }

  // 5. Components: each one screened (too large, single pixel, too small, cosmic ray), then
  // measured; brightest first.
  void MeasureComponents() {
    work_.components = &work_.labeller.Label(work_.mask);
    work_.labels = work_.labeller.labels();
    const int n_labels = static_cast<int>(work_.components->size());
    result_.candidates = n_labels;
    for (int label = 1; label <= n_labels; ++label) {
      if (std::optional<DetectedStar> star = MeasureComponent(label)) result_.stars.push_back(*star);
    }
    std::sort(result_.stars.begin(), result_.stars.end(),
              [](const DetectedStar& a, const DetectedStar& b) { return a.flux_adu > b.flux_adu; });
  }

  struct Component {
    int label = 0;
    int left = 0, top = 0, box_w = 0, box_h = 0, area = 0;
    Footprint fp;
    double peak_noise = 0.0;
  };

  std::optional<DetectedStar> MeasureComponent(int label) {
    Component k;
    k.label = label;
    const detail::ComponentBox& box = (*work_.components)[static_cast<std::size_t>(label - 1)];
    k.left = box.left;
    k.top = box.top;
    k.box_w = box.width;
    k.box_h = box.height;
    k.area = box.area;
    if (Rejected(&k)) return std::nullopt;
    DetectedStar star;
    star.area_px = k.area;
    star.peak_adu = k.fp.peak;
    star.saturated_pixels = k.fp.saturated_pixels;
    star.saturated = k.fp.saturated_pixels > 0;
    double fp_col = 0.0, fp_row = 0.0;
    FootprintShape(k, &star, &fp_col, &fp_row);
    double col = fp_col, row = fp_row;
    WindowSums(k, &star, &col, &row);
    star.method = CentroidMethod::kMoments;
    if (!star.saturated) RefineCentroid(k, fp_col, fp_row, &star, &col, &row);
    star.centroid = {col, row};
    Photometry(&star);
    return star;
  }

  // The artefact screens, in order; counts the reason. Fills k->fp and k->peak_noise.
  bool Rejected(Component* k) {
    if (k->area > config_.max_area_px) {
      ++result_.rejected.too_large;
      return true;
    }
    k->fp = ScanFootprint<Pixel>(image_, work_.residual, work_.labels, k->label, k->left, k->top, k->box_w, k->box_h,
                                 saturation_);
    k->peak_noise = NoiseAt(k->fp.peak_col, k->fp.peak_row);
    if (IsSinglePixelEvent(k->fp.peak_col, k->fp.peak_row, k->fp.peak)) {
      ++result_.rejected.single_pixel;
      result_.single_pixel_events.emplace_back(k->fp.peak_col, k->fp.peak_row);
      return true;
    }
    if (k->area < config_.min_area_px) {
      ++result_.rejected.too_small;
      return true;
    }
    if (k->fp.saturated_pixels == 0 && SharperThan(work_.residual, k->fp.peak_col, k->fp.peak_row,
                                                   config_.sharpness_limit, k->peak_noise, kSharpnessSignificance)) {
      ++result_.rejected.cosmic_ray;
      return true;
    }
    return false;
  }

  // The footprint's centroid and second moments: major/minor axes and angle, elongation.
  void FootprintShape(const Component& k, DetectedStar* star, double* fp_col, double* fp_row) const {
    const Footprint& fp = k.fp;
    *fp_col = k.left + 0.5 * (k.box_w - 1);
    *fp_row = k.top + 0.5 * (k.box_h - 1);
    if (fp.m0 > 0.0) {
      *fp_col = fp.m_c / fp.m0;
      *fp_row = fp.m_r / fp.m0;
      const double var_c = std::max(fp.m_cc / fp.m0 - *fp_col * *fp_col, 0.0);
      const double var_r = std::max(fp.m_rr / fp.m0 - *fp_row * *fp_row, 0.0);
      const double cov = fp.m_cr / fp.m0 - *fp_col * *fp_row;
      const double mean = 0.5 * (var_c + var_r);
      const double spread = std::sqrt(0.25 * (var_c - var_r) * (var_c - var_r) + cov * cov);
      star->sigma_major_px = std::sqrt(std::max(mean + spread, 0.0));
      star->sigma_minor_px = std::sqrt(std::max(mean - spread, 0.0));
      star->angle_rad = 0.5 * std::atan2(2.0 * cov, var_c - var_r);
      if (star->angle_rad <= -0.5 * kPi) star->angle_rad += kPi;
    }
    star->elongated = star->sigma_major_px > std::sqrt(sigma_eff2_) &&
                      star->sigma_major_px > config_.elongation_limit * star->sigma_minor_px;
  }

  // Window sums over the footprint's box plus a margin: flux and the plain centroid (kept
  // when it is the footprint's, i.e. the flux is not positive).
  void WindowSums(const Component& k, DetectedStar* star, double* col, double* row) const {
    const int margin = config_.window_margin_px;
    const Box window = ClipBox(k.left - margin, k.top - margin, k.left + k.box_w - 1 + margin,
                               k.top + k.box_h - 1 + margin, width_, height_);
    star->at_edge = window.x0 != k.left - margin || window.y0 != k.top - margin ||
                    window.x1 != k.left + k.box_w - 1 + margin || window.y1 != k.top + k.box_h - 1 + margin;
    double sum = 0.0, sum_c = 0.0, sum_r = 0.0;
    for (int r = window.y0; r <= window.y1; ++r) {
      const float* res = work_.residual.ptr<float>(r);
      const int* lab = work_.labels.ptr<int>(r);
      for (int c = window.x0; c <= window.x1; ++c) {
        if (!Usable(lab, c, k.label)) continue;
        const double v = res[c];
        sum += v;
        sum_c += v * c;
        sum_r += v * r;
      }
    }
    star->flux_adu = sum;
    if (sum > 0.0) {
      *col = sum_c / sum;
      *row = sum_r / sum;
    }
  }

  // The spot's shape for the centroid weights: the PSF for a compact source; for a streak its
  // footprint's axes, each at least the PSF's.
  Covariance SpotShape(const DetectedStar& star) const {
    if (!star.elongated) return {sigma_eff2_, 0.0, sigma_eff2_};
    const double major2 = std::max(star.sigma_major_px * star.sigma_major_px, sigma_eff2_);
    const double minor2 = std::max(star.sigma_minor_px * star.sigma_minor_px, sigma_eff2_);
    const double ca = std::cos(star.angle_rad), sa = std::sin(star.angle_rad);
    return {major2 * ca * ca + minor2 * sa * sa, (major2 - minor2) * ca * sa, major2 * sa * sa + minor2 * ca * ca};
  }

  // The weighted centroid, then for a streak the segment fit, for a round spot the Gaussian
  // fit (each when configured); the best that succeeds is kept.
  void RefineCentroid(const Component& k, double fp_col, double fp_row, DetectedStar* star, double* col,
                      double* row) const {
    const Covariance spot = SpotShape(*star);
    const double weight_scale2 = config_.centroid_weight_scale * config_.centroid_weight_scale;
    const Covariance weight{weight_scale2 * spot.cc, weight_scale2 * spot.cr, weight_scale2 * spot.rr};
    double wc = fp_col, wr = fp_row;
    if (!detail::WeightedCentroid(work_.residual, work_.labels, k.label, weight, spot, &wc, &wr)) return;
    *col = wc;
    *row = wr;
    star->method = CentroidMethod::kWeighted;
    const PixelNoise noise{NoiseAt(k.fp.peak_col, k.fp.peak_row), config_.gain_e_per_adu};
    StreakFitResult streak;
    if (config_.streak_fit && star->elongated &&
        detail::StreakFit(work_.residual, work_.labels, k.label, config_.psf_sigma_px, noise,
                          config_.streak_fit_max_iterations, {wc, wr, star->sigma_major_px, star->angle_rad, star->flux_adu},
                          &streak)) {
      *col = streak.col;
      *row = streak.row;
      star->method = CentroidMethod::kStreakFit;
      star->streak_length_px = streak.length_px;
      star->centroid_sigma_px = streak.sigma_along_px;
    }
    if (config_.gaussian_fit && !star->elongated &&
        detail::GaussianFit(work_.residual, work_.labels, k.label, config_.psf_sigma_px, noise,
                            config_.gaussian_fit_max_iterations, &wc, &wr)) {
      *col = wc;
      *row = wr;
      star->method = CentroidMethod::kGaussianFit;
    }
  }

  // Background and noise at the centroid, flux in electrons, SNR.
  void Photometry(DetectedStar* star) const {
    const int pc = std::clamp(static_cast<int>(std::lround(star->centroid.col_px)), 0, width_ - 1);
    const int pr = std::clamp(static_cast<int>(std::lround(star->centroid.row_px)), 0, height_ - 1);
    star->background_adu =
        GridAt(work_.level_grid, cubic_x_[static_cast<std::size_t>(pc)], cubic_y_[static_cast<std::size_t>(pr)]);
    star->noise_adu = NoiseAt(pc, pr);
    if (config_.gain_e_per_adu > 0.0) star->flux_e = star->flux_adu * config_.gain_e_per_adu;
    const double area_eff = 4.0 * kPi * std::max(star->sigma_major_px * star->sigma_minor_px, sigma_eff2_);
    double variance = area_eff * star->noise_adu * star->noise_adu;
    if (config_.gain_e_per_adu > 0.0) variance += std::max(star->flux_adu, 0.0) / config_.gain_e_per_adu;
    star->snr = variance > 0.0 ? star->flux_adu / std::sqrt(variance) : 0.0;
  }

  const cv::Mat& image_;
  const ExtractionConfig& config_;
  const double saturation_;
  detail::ExtractionWorkspace& work_;
  ExtractionResult& result_;
  const int width_, height_;
  const TileAxis axis_x_, axis_y_;
  const double sigma_eff2_;  // PSF variance with the pixel's 1/12, px^2
  std::vector<Tap> cubic_x_, cubic_y_, linear_x_, linear_y_;
};

template <typename Pixel>
void ExtractTyped(const cv::Mat& image, const std::vector<cv::Point>& hot_pixels, const ExtractionConfig& config,
                  double saturation, detail::ExtractionWorkspace& work, ExtractionResult& result) {
  FrameExtraction<Pixel>(image, config, saturation, work, result).Run(hot_pixels);
}

}  // namespace

// ---- configuration ---------------------------------------------------------------------------

ConfigIssues ExtractionConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "expected_width_px", expected_width_px, 0.0, 100000.0, " px");
  CheckClosed(issues, "expected_height_px", expected_height_px, 0.0, 100000.0, " px");
  CheckClosed(issues, "background_tile_px", background_tile_px, 8.0, 1024.0, " px");
  CheckClosed(issues, "background_clip_sigma", background_clip_sigma, 2.0, 10.0, " sigma");
  CheckClosed(issues, "background_row_step", background_row_step, 1.0, 8.0, "");
  CheckPositive(issues, "min_noise_adu", min_noise_adu, 1000.0, " ADU");
  CheckClosed(issues, "threshold_sigma", threshold_sigma, 1.5, 1000.0, " sigma");
  CheckClosed(issues, "psf_sigma_px", psf_sigma_px, 0.3, 10.0, " px");
  CheckClosed(issues, "min_area_px", min_area_px, 1.0, 1.0e6, " px");
  CheckClosed(issues, "max_area_px", max_area_px, 1.0, 1.0e7, " px");
  if (min_area_px > max_area_px) {
    issues.push_back({"max_area_px", std::to_string(max_area_px),
                      ">= min_area_px (" + std::to_string(min_area_px) + ")"});
  }
  CheckPositive(issues, "single_pixel_fraction", single_pixel_fraction, 1.0);
  CheckPositive(issues, "sharpness_limit", sharpness_limit, 1.0);
  CheckClosed(issues, "window_margin_px", window_margin_px, 1.0, 20.0, " px");
  CheckClosed(issues, "centroid_weight_scale", centroid_weight_scale, 0.5, 5.0);
  CheckClosed(issues, "elongation_limit", elongation_limit, 1.0, 100.0);
  CheckClosed(issues, "gaussian_fit_max_iterations", gaussian_fit_max_iterations, 1.0, 100.0);
  CheckClosed(issues, "streak_fit_max_iterations", streak_fit_max_iterations, 1.0, 100.0);
  CheckClosed(issues, "saturation_adu", saturation_adu, 0.0, 65535.0, " ADU");
  CheckPositive(issues, "max_saturated_fraction", max_saturated_fraction, 1.0);
  CheckClosed(issues, "gain_e_per_adu", gain_e_per_adu, 0.0, 1.0e4, " e/ADU");
  return issues;
}

ConfigIssues HotPixelLearnerConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "window_frames", window_frames, 1.0, 100000.0);
  CheckPositive(issues, "min_fraction", min_fraction, 1.0);
  CheckClosed(issues, "min_frames", min_frames, 1.0, 100000.0);
  if (min_frames > window_frames) {
    issues.push_back({"min_frames", std::to_string(min_frames),
                      "<= window_frames (" + std::to_string(window_frames) + ")"});
  }
  return issues;
}

const char* BadImageReasonName(BadImageReason reason) {
  switch (reason) {
    case BadImageReason::kNone: return "none";
    case BadImageReason::kEmpty: return "empty image";
    case BadImageReason::kWrongType: return "wrong pixel type (need CV_8UC1 or CV_16UC1)";
    case BadImageReason::kWrongSize: return "image size differs from the expected size";
    case BadImageReason::kSaturated: return "saturated frame";
  }
  return "unknown";
}

// ---- extractor -------------------------------------------------------------------------------

StarExtractor::StarExtractor(const ExtractionConfig& config)
    : config_(config), config_valid_(config.Validate().empty()), work_(std::make_unique<detail::ExtractionWorkspace>()) {}
StarExtractor::~StarExtractor() = default;
StarExtractor::StarExtractor(StarExtractor&&) noexcept = default;
StarExtractor& StarExtractor::operator=(StarExtractor&&) noexcept = default;

bool StarExtractor::Accept(const cv::Mat& image, ExtractionResult* result) const {
  if (!config_valid_) {
    result->status = ExtractionStatus::kInvalidConfig;
    return false;
  }
  auto bad = [result](BadImageReason reason) {
    result->status = ExtractionStatus::kBadImage;
    result->reason = reason;
    return false;
  };
  if (image.empty() || image.rows <= 0 || image.cols <= 0) return bad(BadImageReason::kEmpty);
  if (image.dims != 2 || (image.type() != CV_16UC1 && image.type() != CV_8UC1)) {
    return bad(BadImageReason::kWrongType);
  }
  result->width_px = image.cols;
  result->height_px = image.rows;
  if ((config_.expected_width_px > 0 && image.cols != config_.expected_width_px) ||
      (config_.expected_height_px > 0 && image.rows != config_.expected_height_px)) {
    return bad(BadImageReason::kWrongSize);
  }
  return true;
}

double StarExtractor::Saturation(const cv::Mat& image) const {
  if (config_.saturation_adu > 0.0) return config_.saturation_adu;
  return image.type() == CV_8UC1 ? 255.0 : 65535.0;
}

namespace {

void ExtractAny(const cv::Mat& image, const std::vector<cv::Point>& hot_pixels, const ExtractionConfig& config,
                double saturation, detail::ExtractionWorkspace& work, ExtractionResult& result) {
  if (image.type() == CV_8UC1) {
    ExtractTyped<std::uint8_t>(image, hot_pixels, config, saturation, work, result);
  } else {
    ExtractTyped<std::uint16_t>(image, hot_pixels, config, saturation, work, result);
  }
}

// Clipped to [0, width) x [0, height); overlapping ones merged into their bounding box until
// none overlap. Empty windows are dropped.
std::vector<cv::Rect> MergeWindows(const std::vector<cv::Rect>& windows, int width, int height) {
  const cv::Rect image(0, 0, width, height);
  std::vector<cv::Rect> merged;
  for (const cv::Rect& w : windows) {
    const cv::Rect clipped = w & image;
    if (!clipped.empty()) merged.push_back(clipped);
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t a = 0; a < merged.size() && !changed; ++a) {
      for (std::size_t b = a + 1; b < merged.size(); ++b) {
        if ((merged[a] & merged[b]).empty()) continue;
        merged[a] |= merged[b];
        merged.erase(merged.begin() + static_cast<std::ptrdiff_t>(b));
        changed = true;
        break;
      }
    }
  }
  return merged;
}

}  // namespace

ExtractionResult StarExtractor::Extract(const cv::Mat& image, const std::vector<cv::Point>& hot_pixels) {
  ExtractionResult result;
  if (!Accept(image, &result)) return result;
  ExtractAny(image, hot_pixels, config_, Saturation(image), *work_, result);
  return result;
}

ExtractionResult StarExtractor::ExtractWindows(const cv::Mat& image, const std::vector<cv::Rect>& windows,
                                               const std::vector<cv::Point>& hot_pixels) {
  ExtractionResult result;
  if (!Accept(image, &result)) return result;
  // Each window is judged for saturation with the others, below; its size is its own.
  ExtractionConfig window_config = config_;
  window_config.max_saturated_fraction = 1.0;
  window_config.background_row_step = 1;
  window_config.expected_width_px = 0;
  window_config.expected_height_px = 0;
  const double saturation = Saturation(image);
  std::vector<double> levels, noises;
  std::vector<cv::Point> window_hot;
  for (const cv::Rect& window : MergeWindows(windows, image.cols, image.rows)) {
    window_hot.clear();
    for (const cv::Point& p : hot_pixels) {
      if (window.contains(p)) window_hot.push_back(p - window.tl());
    }
    ExtractionResult part;
    ExtractAny(image(window), window_hot, window_config, saturation, *work_, part);
    ++result.windows;
    result.windows_px += static_cast<long>(window.area());
    for (DetectedStar& star : part.stars) {
      star.centroid.col_px += window.x;
      star.centroid.row_px += window.y;
      result.stars.push_back(star);
    }
    for (const cv::Point& p : part.single_pixel_events) result.single_pixel_events.push_back(p + window.tl());
    result.rejected.too_small += part.rejected.too_small;
    result.rejected.too_large += part.rejected.too_large;
    result.rejected.single_pixel += part.rejected.single_pixel;
    result.rejected.cosmic_ray += part.rejected.cosmic_ray;
    result.hot_pixels_masked += part.hot_pixels_masked;
    result.saturated_pixels += part.saturated_pixels;
    result.candidates += part.candidates;
    levels.push_back(part.background_level_adu);
    noises.push_back(part.background_noise_adu);
  }
  std::sort(result.stars.begin(), result.stars.end(),
            [](const DetectedStar& a, const DetectedStar& b) { return a.flux_adu > b.flux_adu; });
  auto median = [](std::vector<double>& v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  result.background_level_adu = median(levels);
  result.background_noise_adu = median(noises);
  if (static_cast<double>(result.saturated_pixels) > config_.max_saturated_fraction * static_cast<double>(result.windows_px)) {
    result.status = ExtractionStatus::kBadImage;
    result.reason = BadImageReason::kSaturated;
    result.stars.clear();
  }
  return result;
}

ExtractionResult ExtractStars(const cv::Mat& image, const ExtractionConfig& config,
                              const std::vector<cv::Point>& hot_pixels) {
  StarExtractor extractor(config);
  return extractor.Extract(image, hot_pixels);
}

// ---- hot-pixel learner -----------------------------------------------------------------------

HotPixelLearner::HotPixelLearner(const HotPixelLearnerConfig& config) : config_(config) {
  assert(config.Validate().empty());
}

std::uint64_t HotPixelLearner::Key(const cv::Point& p) { return PixelKey(p.x, p.y); }

bool HotPixelLearner::AddFrame(const ExtractionResult& result) {
  if (!result.Ok()) return false;
  std::vector<std::uint64_t> keys;
  keys.reserve(result.single_pixel_events.size());
  for (const cv::Point& p : result.single_pixel_events) {
    if (p.x >= 0 && p.y >= 0) keys.push_back(Key(p));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  for (std::uint64_t key : keys) ++counts_[key];
  frames_.push_back(std::move(keys));
  const std::size_t window = static_cast<std::size_t>(std::max(config_.window_frames, 1));
  while (frames_.size() > window) {
    for (std::uint64_t key : frames_.front()) {
      auto it = counts_.find(key);
      if (it != counts_.end() && --it->second <= 0) counts_.erase(it);
    }
    frames_.pop_front();
  }
  return true;
}

std::vector<cv::Point> HotPixelLearner::HotPixels() const {
  std::vector<cv::Point> hot;
  if (frames() < config_.min_frames) return hot;
  const int needed = std::max(
      1, static_cast<int>(std::ceil(config_.min_fraction * static_cast<double>(frames()) - 1e-9)));
  std::vector<std::uint64_t> keys;
  for (const auto& [key, count] : counts_) {
    if (count >= needed) keys.push_back(key);
  }
  std::sort(keys.begin(), keys.end());
  hot.reserve(keys.size());
  for (std::uint64_t key : keys) {
    hot.emplace_back(static_cast<int>(key & 0xffffffffu), static_cast<int>(key >> 32));
  }
  return hot;
}

void HotPixelLearner::Reset() {
  frames_.clear();
  counts_.clear();
}

}  // namespace astrodeck
