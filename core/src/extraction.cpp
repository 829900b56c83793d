#include "astrodeck/core/extraction.hpp"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "astrodeck/core/frames.hpp"
#include "validation.hpp"

namespace astrodeck {
namespace {

using detail::CheckClosed;
using detail::CheckPositive;

constexpr double kMadToSigma = 1.4826022185056018;  // 1 / Phi^-1(3/4)
constexpr double kInvSqrtTwoPi = 0.39894228040143267794;
constexpr double kSqrtHalf = 0.70710678118654752440;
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
void InterpolateRows(const cv::Mat& grid, const std::vector<Tap>& taps_x, cv::Mat& rows) {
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
void InterpolateColumn(const cv::Mat& rows, const Tap& t, float* out) {
  const float* r0 = rows.ptr<float>(t.index[0]);
  const float* r1 = rows.ptr<float>(t.index[1]);
  const float* r2 = rows.ptr<float>(t.index[2]);
  const float* r3 = rows.ptr<float>(t.index[3]);
  const float w0 = t.weight[0], w1 = t.weight[1], w2 = t.weight[2], w3 = t.weight[3];
  const int n = rows.cols;
  int x = 0;
  for (; x + kLanes <= n; x += kLanes) {
    std::array<float, kLanes> block;
    for (int k = 0; k < kLanes; ++k) {
      block[static_cast<std::size_t>(k)] = w0 * r0[x + k] + w1 * r1[x + k] + w2 * r2[x + k] + w3 * r3[x + k];
    }
    std::copy(block.begin(), block.end(), out + x);
  }
  for (; x < n; ++x) out[x] = w0 * r0[x] + w1 * r1[x] + w2 * r2[x] + w3 * r3[x];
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

template <typename Pixel, bool CountSaturated>
ClippedMoments ClippedPass(const cv::Mat& image, int x0, int x1, int y0, int y1, double centre,
                           double half, double saturation) {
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
  for (int r = y0; r < y1; ++r) {
    const Pixel* row = image.ptr<Pixel>(r);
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
    if ((r - y0) % 8 == 7) flush();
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
  const auto mid = samples.begin() + static_cast<std::ptrdiff_t>(samples.size() / 2);
  std::nth_element(samples.begin(), mid, samples.end());
  const float median = *mid;
  for (float& v : samples) v = std::abs(v - median);
  std::nth_element(samples.begin(), mid, samples.end());
  return {static_cast<double>(median), kMadToSigma * static_cast<double>(*mid)};
}

float MedianOf(const cv::Mat& grid) {
  std::vector<float> values(grid.begin<float>(), grid.end<float>());
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// ---- per-source measurements -----------------------------------------------------------------

struct Box {
  int x0, y0, x1, y1;  // inclusive
};

Box ClipBox(int x0, int y0, int x1, int y1, int width, int height) {
  return {std::max(x0, 0), std::max(y0, 0), std::min(x1, width - 1), std::min(y1, height - 1)};
}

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

// Pixel (c, r) may enter the sums of component `label`: it is background or that component.
inline bool Usable(const int* label_row, int c, int label) {
  return label_row[c] == 0 || label_row[c] == label;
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
bool WeightedCentroid(const cv::Mat& residual, const cv::Mat& labels, int label,
                      const Covariance& weight, const Covariance& spot, double* col, double* row) {
  const double det = weight.Det();
  if (!(det > 0.0)) return false;
  const double ia = weight.rr / det, ib = -weight.cr / det, ic = weight.cc / det;  // W^-1
  // M = (S + W) W^-1
  const double m11 = (spot.cc + weight.cc) * ia + (spot.cr + weight.cr) * ib;
  const double m12 = (spot.cc + weight.cc) * ib + (spot.cr + weight.cr) * ic;
  const double m21 = (spot.cr + weight.cr) * ia + (spot.rr + weight.rr) * ib;
  const double m22 = (spot.cr + weight.cr) * ib + (spot.rr + weight.rr) * ic;
  const int half_c = std::max(2, static_cast<int>(std::ceil(3.5 * std::sqrt(weight.cc))));
  const int half_r = std::max(2, static_cast<int>(std::ceil(3.5 * std::sqrt(weight.rr))));
  const double max_wander = 2.0 + std::sqrt(std::max(weight.cc, weight.rr));
  const double start_col = *col, start_row = *row;
  double x = start_col, y = start_row;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const int cx = static_cast<int>(std::lround(x));
    const int cy = static_cast<int>(std::lround(y));
    const Box b = ClipBox(cx - half_c, cy - half_r, cx + half_c, cy + half_r, residual.cols, residual.rows);
    double s0 = 0.0, sx = 0.0, sy = 0.0;
    for (int r = b.y0; r <= b.y1; ++r) {
      const float* res = residual.ptr<float>(r);
      const int* lab = labels.ptr<int>(r);
      const double dy = r - y;
      for (int c = b.x0; c <= b.x1; ++c) {
        if (!Usable(lab, c, label)) continue;
        const double dx = c - x;
        const double q = ia * dx * dx + 2.0 * ib * dx * dy + ic * dy * dy;
        if (q > 16.0) continue;  // beyond 4 sigma of the weights: < 3.4e-4
        const double v = std::exp(-0.5 * q) * static_cast<double>(res[c]);
        s0 += v;
        sx += v * dx;
        sy += v * dy;
      }
    }
    if (!(s0 > 0.0)) return false;
    const double mx = sx / s0, my = sy / s0;
    const double step_x = m11 * mx + m12 * my;
    const double step_y = m21 * mx + m22 * my;
    x += step_x;
    y += step_y;
    if (!std::isfinite(x) || !std::isfinite(y) || std::hypot(x - start_col, y - start_row) > max_wander) {
      return false;
    }
    if (std::abs(step_x) < 1e-5 && std::abs(step_y) < 1e-5) {
      *col = x;
      *row = y;
      return true;
    }
  }
  return false;
}

// Levenberg-Marquardt fit of a motion-blurred star: a uniform line segment of half-length h
// through (col, row) at angle phi (from +column toward +row), blurred by the PSF, plus an
// offset b. With s = sqrt(psf^2 + 1/12) (pixel integration folded into the PSF), a the
// coordinate along the segment and t across it, the model at a pixel centre is
//     m = b + F / (2h) * N(t; s) * [Phi((a + h) / s) - Phi((a - h) / s)],
// N the normal density and Phi its integral. Parameters (col, row, h, phi, F, b); the
// Jacobian is analytic. The weighted centroid of a flat-topped streak has almost no
// restoring force along it (noise moves it freely); the fit uses the two ends, where the
// position information is. On success returns the centre, the fitted length and the 1-sigma
// along-streak error from the fit's covariance (pixel noise `noise`, shot noise with `gain`).
struct StreakFitResult {
  double col = 0.0, row = 0.0;
  double length_px = 0.0;
  double sigma_along_px = 0.0;
  double sigma_across_px = 0.0;
};

bool StreakFit(const cv::Mat& residual, const cv::Mat& labels, int label, double psf_sigma, double noise,
               double gain, int max_iterations, double col0, double row0, double sigma_major, double angle,
               double flux, StreakFitResult* out) {
  const double s = std::sqrt(psf_sigma * psf_sigma + 1.0 / 12.0);
  const double s2 = s * s;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  // A uniform segment of half-length h has variance h^2 / 3 along it, plus the PSF's.
  const double h0 = std::sqrt(3.0 * std::max(sigma_major * sigma_major - s2, 0.25));
  Vec6 p;
  p << col0, row0, h0, angle, std::max(flux, 1.0), 0.0;
  const double reach = h0 * 1.5 + 4.0 * s + 2.0;
  const Box b = ClipBox(static_cast<int>(std::floor(col0 - reach)), static_cast<int>(std::floor(row0 - reach)),
                        static_cast<int>(std::ceil(col0 + reach)), static_cast<int>(std::ceil(row0 + reach)),
                        residual.cols, residual.rows);
  struct Sample {
    double c, r, value, weight;
  };
  std::vector<Sample> samples;
  const double ca0 = std::cos(angle), sa0 = std::sin(angle);
  for (int r = b.y0; r <= b.y1; ++r) {
    const float* res = residual.ptr<float>(r);
    const int* lab = labels.ptr<int>(r);
    for (int c = b.x0; c <= b.x1; ++c) {
      if (!Usable(lab, c, label)) continue;
      const double dx = c - col0, dy = r - row0;
      const double along = dx * ca0 + dy * sa0, across = -dx * sa0 + dy * ca0;
      if (std::abs(along) > h0 * 1.5 + 4.0 * s || std::abs(across) > 4.0 * s + 1.0) continue;
      const double v = res[c];
      const double var = noise * noise + (gain > 0.0 ? std::max(v, 0.0) / gain : 0.0);
      samples.push_back({static_cast<double>(c), static_cast<double>(r), v, 1.0 / var});
    }
  }
  if (samples.size() < 20) return false;

  const double inv_sqrt2_s = kSqrtHalf / s;
  const double norm = kInvSqrtTwoPi / s;
  // Model and Jacobian at one sample.
  auto evaluate = [&](const Vec6& q, const Sample& x, Vec6* jacobian) {
    const double cphi = std::cos(q[3]), sphi = std::sin(q[3]);
    const double dx = x.c - q[0], dy = x.r - q[1];
    const double a = dx * cphi + dy * sphi;
    const double t = -dx * sphi + dy * cphi;
    const double h = q[2];
    const double g = norm * std::exp(-0.5 * t * t / s2);
    const double e = 0.5 * (std::erf((a + h) * inv_sqrt2_s) - std::erf((a - h) * inv_sqrt2_s));
    const double n_plus = norm * std::exp(-0.5 * (a + h) * (a + h) / s2);
    const double n_minus = norm * std::exp(-0.5 * (a - h) * (a - h) / s2);
    const double k = q[4] / (2.0 * h);
    const double model = q[5] + k * g * e;
    if (jacobian != nullptr) {
      const double de_da = n_plus - n_minus;
      const double de_dh = n_plus + n_minus;
      const double dg_dt = -t / s2 * g;
      // da/dcol = -cos, da/drow = -sin, dt/dcol = sin, dt/drow = -cos, da/dphi = t, dt/dphi = -a
      (*jacobian)[0] = k * (dg_dt * sphi * e + g * de_da * -cphi);
      (*jacobian)[1] = k * (dg_dt * -cphi * e + g * de_da * -sphi);
      (*jacobian)[2] = q[4] * g * (de_dh / (2.0 * h) - e / (2.0 * h * h));
      (*jacobian)[3] = k * (dg_dt * -a * e + g * de_da * t);
      (*jacobian)[4] = g * e / (2.0 * h);
      (*jacobian)[5] = 1.0;
    }
    return model;
  };
  auto chi2_at = [&](const Vec6& q) {
    double chi2 = 0.0;
    for (const Sample& x : samples) {
      const double d = x.value - evaluate(q, x, nullptr);
      chi2 += x.weight * d * d;
    }
    return chi2;
  };
  double chi2 = chi2_at(p);
  double lambda = 1e-3;
  bool converged = false;
  Mat6 normal = Mat6::Zero();
  for (int iteration = 0; iteration < max_iterations && !converged; ++iteration) {
    normal.setZero();
    Vec6 gradient = Vec6::Zero();
    for (const Sample& x : samples) {
      Vec6 j;
      const double d = x.value - evaluate(p, x, &j);
      normal.noalias() += x.weight * j * j.transpose();
      gradient.noalias() += x.weight * d * j;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Mat6 damped = normal;
      damped.diagonal() *= 1.0 + lambda;
      const Vec6 step = damped.ldlt().solve(gradient);
      const Vec6 candidate = p + step;
      if (!step.allFinite() || !(candidate[2] > 0.25) || !(candidate[4] > 0.0)) {
        lambda *= 10.0;
        continue;
      }
      const double candidate_chi2 = chi2_at(candidate);
      if (candidate_chi2 <= chi2) {
        improved = true;
        converged = std::abs(step[0]) < 1e-4 && std::abs(step[1]) < 1e-4;
        p = candidate;
        chi2 = candidate_chi2;
        lambda = std::max(lambda * 0.1, 1e-7);
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) converged = true;
  }
  const bool plausible = std::hypot(p[0] - col0, p[1] - row0) < 2.0 + 0.5 * h0 && p[2] < 3.0 * h0 + 3.0;
  if (!converged || !plausible) return false;
  // Covariance of the centre from the Gauss-Newton normal matrix at the solution.
  normal.setZero();
  for (const Sample& x : samples) {
    Vec6 j;
    evaluate(p, x, &j);
    normal.noalias() += x.weight * j * j.transpose();
  }
  const Mat6 covariance = normal.inverse();
  if (!covariance.allFinite()) return false;
  const double cphi = std::cos(p[3]), sphi = std::sin(p[3]);
  const Eigen::Vector2d u(cphi, sphi), v(-sphi, cphi);
  const Eigen::Matrix2d c2 = covariance.topLeftCorner<2, 2>();
  out->col = p[0];
  out->row = p[1];
  out->length_px = 2.0 * p[2];
  out->sigma_along_px = std::sqrt(std::max(u.dot(c2 * u), 0.0));
  out->sigma_across_px = std::sqrt(std::max(v.dot(c2 * v), 0.0));
  return true;
}

// Fraction of a unit Gaussian (centre mu, sigma s) in pixel [p - 0.5, p + 0.5] and its
// derivatives with respect to mu and s.
struct AxisProfile {
  double value, d_mu, d_sigma;
};

AxisProfile PixelFraction(int p, double mu, double s) {
  const double u_hi = (p + 0.5 - mu) / s;
  const double u_lo = (p - 0.5 - mu) / s;
  const double phi_hi = kInvSqrtTwoPi * std::exp(-0.5 * u_hi * u_hi);
  const double phi_lo = kInvSqrtTwoPi * std::exp(-0.5 * u_lo * u_lo);
  AxisProfile a;
  a.value = 0.5 * (std::erf(u_hi * kSqrtHalf) - std::erf(u_lo * kSqrtHalf));
  a.d_mu = (phi_lo - phi_hi) / s;
  a.d_sigma = (u_lo * phi_lo - u_hi * phi_hi) / s;
  return a;
}

// Levenberg-Marquardt fit of b + A * X(c) * Y(r), X and Y pixel-integrated Gaussians
// (column, row, sigma_c, sigma_r), weighted by the inverse pixel variance. Starts at (col, row)
// with the PSF sigma; false (and no change) unless it converges to a plausible spot.
bool GaussianFit(const cv::Mat& residual, const cv::Mat& labels, int label, double psf_sigma,
                 double noise, double gain, int max_iterations, double* col, double* row) {
  const double sigma_eff = std::sqrt(psf_sigma * psf_sigma + 1.0 / 12.0);
  const int half = std::max(3, static_cast<int>(std::ceil(3.0 * sigma_eff)) + 1);
  const int cx = static_cast<int>(std::lround(*col));
  const int cy = static_cast<int>(std::lround(*row));
  const Box b = ClipBox(cx - half, cy - half, cx + half, cy + half, residual.cols, residual.rows);
  struct Sample {
    int c, r;
    double value, weight;
  };
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>((b.x1 - b.x0 + 1) * (b.y1 - b.y0 + 1)));
  const double noise_var = noise * noise;
  for (int r = b.y0; r <= b.y1; ++r) {
    const float* res = residual.ptr<float>(r);
    const int* lab = labels.ptr<int>(r);
    for (int c = b.x0; c <= b.x1; ++c) {
      if (!Usable(lab, c, label)) continue;
      const double v = res[c];
      const double var = noise_var + (gain > 0.0 ? std::max(v, 0.0) / gain : 0.0);
      samples.push_back({c, r, v, 1.0 / var});
    }
  }
  if (samples.size() < 12) return false;

  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  // p = [A, col, row, sigma_c, sigma_r, b]
  Vec6 p;
  p << 0.0, *col, *row, psf_sigma, psf_sigma, 0.0;
  const int n_cols = b.x1 - b.x0 + 1, n_rows = b.y1 - b.y0 + 1;
  std::vector<AxisProfile> px(static_cast<std::size_t>(n_cols)), py(static_cast<std::size_t>(n_rows));
  auto profiles = [&](const Vec6& q) {
    for (int c = b.x0; c <= b.x1; ++c) px[static_cast<std::size_t>(c - b.x0)] = PixelFraction(c, q[1], q[3]);
    for (int r = b.y0; r <= b.y1; ++r) py[static_cast<std::size_t>(r - b.y0)] = PixelFraction(r, q[2], q[4]);
  };
  // Start: amplitude and offset by linear least squares for the starting shape.
  {
    profiles(p);
    double sgg = 0, sg = 0, s1 = 0, sgv = 0, sv = 0;
    for (const Sample& s : samples) {
      const double g = px[static_cast<std::size_t>(s.c - b.x0)].value * py[static_cast<std::size_t>(s.r - b.y0)].value;
      sgg += s.weight * g * g;
      sg += s.weight * g;
      s1 += s.weight;
      sgv += s.weight * g * s.value;
      sv += s.weight * s.value;
    }
    const double det = sgg * s1 - sg * sg;
    if (!(det > 0.0)) return false;
    p[0] = (sgv * s1 - sg * sv) / det;
    p[5] = (sgg * sv - sg * sgv) / det;
    if (!(p[0] > 0.0)) return false;
  }
  auto chi2_at = [&](const Vec6& q) {
    profiles(q);
    double chi2 = 0.0;
    for (const Sample& s : samples) {
      const double m = q[5] + q[0] * px[static_cast<std::size_t>(s.c - b.x0)].value *
                                  py[static_cast<std::size_t>(s.r - b.y0)].value;
      chi2 += s.weight * (s.value - m) * (s.value - m);
    }
    return chi2;
  };
  double chi2 = chi2_at(p);
  double lambda = 1e-3;
  bool converged = false;
  for (int iteration = 0; iteration < max_iterations && !converged; ++iteration) {
    profiles(p);
    Mat6 h = Mat6::Zero();
    Vec6 g = Vec6::Zero();
    for (const Sample& s : samples) {
      const AxisProfile& ax = px[static_cast<std::size_t>(s.c - b.x0)];
      const AxisProfile& ay = py[static_cast<std::size_t>(s.r - b.y0)];
      Vec6 j;
      j << ax.value * ay.value, p[0] * ax.d_mu * ay.value, p[0] * ax.value * ay.d_mu,
          p[0] * ax.d_sigma * ay.value, p[0] * ax.value * ay.d_sigma, 1.0;
      const double residual_value = s.value - (p[5] + p[0] * ax.value * ay.value);
      h.noalias() += s.weight * j * j.transpose();
      g.noalias() += s.weight * residual_value * j;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Mat6 damped = h;
      damped.diagonal() *= 1.0 + lambda;
      const Vec6 step = damped.ldlt().solve(g);
      const Vec6 candidate = p + step;
      if (!step.allFinite() || !(candidate[3] > 0.05) || !(candidate[4] > 0.05)) {
        lambda *= 10.0;
        continue;
      }
      const double candidate_chi2 = chi2_at(candidate);
      if (candidate_chi2 <= chi2) {
        improved = true;
        converged = std::abs(step[1]) < 1e-5 && std::abs(step[2]) < 1e-5;
        p = candidate;
        chi2 = candidate_chi2;
        lambda = std::max(lambda * 0.1, 1e-7);
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) converged = true;  // no step lowers chi^2: at the minimum (to precision)
  }
  const bool plausible = p[0] > 0.0 && p[3] > 0.3 * psf_sigma && p[3] < 4.0 * psf_sigma &&
                         p[4] > 0.3 * psf_sigma && p[4] < 4.0 * psf_sigma &&
                         std::abs(p[1] - *col) < 1.0 && std::abs(p[2] - *row) < 1.0;
  if (!converged || !plausible) return false;
  *col = p[1];
  *row = p[2];
  return true;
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
  cv::Mat labels;     // CV_32S
  cv::Mat stats;
  cv::Mat centroids;
  cv::Mat level_grid, noise_grid, threshold_grid;  // CV_32F, tiles
  cv::Mat level_rows, threshold_rows;             // grids interpolated along x
  std::vector<float> samples;
  std::vector<float> row_buffer;
};

namespace {

template <typename Pixel>
void ExtractTyped(const cv::Mat& image, const std::vector<cv::Point>& hot_pixels,
                  const ExtractionConfig& config, double saturation,
                  detail::ExtractionWorkspace& work, ExtractionResult& result) {
  const int width = image.cols, height = image.rows;

  // 1. Background level per tile (and the saturated pixels).
  const TileAxis axis_x = MakeTileAxis(width, config.background_tile_px);
  const TileAxis axis_y = MakeTileAxis(height, config.background_tile_px);
  const int nx = static_cast<int>(axis_x.centres.size());
  const int ny = static_cast<int>(axis_y.centres.size());
  auto bound_x = [&axis_x](int i) { return axis_x.bounds[static_cast<std::size_t>(i)]; };
  auto bound_y = [&axis_y](int j) { return axis_y.bounds[static_cast<std::size_t>(j)]; };
  work.level_grid.create(ny, nx, CV_32F);
  work.noise_grid.create(ny, nx, CV_32F);
  const double truncated_sigma = TruncatedSigma(config.background_clip_sigma);
  // Level: the mean of the pixels within clip sigmas of a subsample's median (sigma from its
  // MAD, floored); robust against stars, and continuous (the median of integer data is not).
  // The first sigma also seeds the noise below.
  int saturated_pixels = 0;
  const double clip = config.background_clip_sigma;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int x0 = bound_x(i), x1 = bound_x(i + 1), y0 = bound_y(j), y1 = bound_y(j + 1);
      const auto [median, mad_sigma] = SubsampleMedianSigma<Pixel>(image, x0, x1, y0, y1, work.samples);
      const double sigma0 = std::max(mad_sigma, config.min_noise_adu);
      const ClippedMoments m = ClippedPass<Pixel, true>(image, x0, x1, y0, y1, median, clip * sigma0, saturation);
      work.level_grid.at<float>(j, i) = static_cast<float>(median + m.mean);
      work.noise_grid.at<float>(j, i) = static_cast<float>(sigma0);
      saturated_pixels += m.saturated;
    }
  }
  result.saturated_pixels = saturated_pixels;
  result.background_level_adu = static_cast<double>(MedianOf(work.level_grid));
  if (static_cast<double>(saturated_pixels) >
      config.max_saturated_fraction * static_cast<double>(width) * static_cast<double>(height)) {
    result.status = ExtractionStatus::kBadImage;
    result.reason = BadImageReason::kSaturated;
    return;
  }

  // 2. Residual = image - interpolated background.
  const std::vector<Tap> cubic_x = AxisTaps(axis_x.centres, width, Interpolation::kCubic);
  const std::vector<Tap> cubic_y = AxisTaps(axis_y.centres, height, Interpolation::kCubic);
  const std::vector<Tap> linear_x = AxisTaps(axis_x.centres, width, Interpolation::kLinearClamped);
  const std::vector<Tap> linear_y = AxisTaps(axis_y.centres, height, Interpolation::kLinearClamped);
  InterpolateRows(work.level_grid, cubic_x, work.level_rows);
  work.residual.create(height, width, CV_32F);
  work.row_buffer.resize(static_cast<std::size_t>(width));
  float* level_row = work.row_buffer.data();
  for (int r = 0; r < height; ++r) {
    InterpolateColumn(work.level_rows, cubic_y[static_cast<std::size_t>(r)], level_row);
    const Pixel* in = image.ptr<Pixel>(r);
    float* out = work.residual.ptr<float>(r);
    int c = 0;
    for (; c + kLanes <= width; c += kLanes) {
      std::array<float, kLanes> block;
      for (int k = 0; k < kLanes; ++k) {
        block[static_cast<std::size_t>(k)] = static_cast<float>(in[c + k]) - level_row[c + k];
      }
      std::copy(block.begin(), block.end(), out + c);
    }
    for (; c < width; ++c) out[c] = static_cast<float>(in[c]) - level_row[c];
  }
  // Noise per tile from the residual (a gradient or glow inside a tile does not count): the
  // clipped standard deviation, corrected for the truncation, twice (the first window comes
  // from the level's rough sigma).
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int x0 = bound_x(i), x1 = bound_x(i + 1), y0 = bound_y(j), y1 = bound_y(j + 1);
      double centre = 0.0;
      double sigma = static_cast<double>(work.noise_grid.at<float>(j, i));
      for (int pass = 0; pass < 2; ++pass) {
        const ClippedMoments m = ClippedPass<float, false>(work.residual, x0, x1, y0, y1, centre, clip * sigma, 0.0);
        if (m.n < 2.0) break;
        centre += m.mean;
        sigma = std::max(std::sqrt(m.variance) / truncated_sigma, config.min_noise_adu);
      }
      work.noise_grid.at<float>(j, i) = static_cast<float>(sigma);
    }
  }
  result.background_noise_adu = static_cast<double>(MedianOf(work.noise_grid));
  auto noise_at = [&](int c, int r) {
    return GridAt(work.noise_grid, linear_x[static_cast<std::size_t>(c)], linear_y[static_cast<std::size_t>(r)]);
  };

  // 3. Known hot pixels: record those still firing, then replace each by the median of its
  // non-hot neighbours.
  std::vector<std::uint64_t> hot_keys;
  hot_keys.reserve(hot_pixels.size());
  for (const cv::Point& p : hot_pixels) {
    if (p.x >= 0 && p.x < width && p.y >= 0 && p.y < height) hot_keys.push_back(PixelKey(p.x, p.y));
  }
  std::sort(hot_keys.begin(), hot_keys.end());
  hot_keys.erase(std::unique(hot_keys.begin(), hot_keys.end()), hot_keys.end());
  result.hot_pixels_masked = static_cast<int>(hot_keys.size());
  if (!hot_keys.empty()) {
    auto is_hot = [&hot_keys](int c, int r) {
      return std::binary_search(hot_keys.begin(), hot_keys.end(), PixelKey(c, r));
    };
    std::vector<float> patches(hot_keys.size());
    std::array<float, 8> neighbours{};
    for (std::size_t k = 0; k < hot_keys.size(); ++k) {
      const int c = static_cast<int>(hot_keys[k] & 0xffffffffu);
      const int r = static_cast<int>(hot_keys[k] >> 32);
      const double value = work.residual.at<float>(r, c);
      const double block = BoxSum(work.residual, c - 1, r - 1, 3);
      if (value >= config.threshold_sigma * noise_at(c, r) &&
          (block <= 0.0 || value > config.single_pixel_fraction * block)) {
        result.single_pixel_events.emplace_back(c, r);
      }
      std::size_t n = 0;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int cc = c + dc, rr = r + dr;
          if ((dc == 0 && dr == 0) || cc < 0 || rr < 0 || cc >= width || rr >= height) continue;
          if (is_hot(cc, rr)) continue;
          neighbours[n++] = work.residual.at<float>(rr, cc);
        }
      }
      float patch = 0.0F;
      if (n > 0) {
        for (std::size_t a = 1; a < n; ++a) {  // insertion sort of <= 8 values
          for (std::size_t b = a; b > 0 && neighbours[b - 1] > neighbours[b]; --b) {
            std::swap(neighbours[b - 1], neighbours[b]);
          }
        }
        patch = n % 2 == 1 ? neighbours[n / 2] : 0.5F * (neighbours[n / 2 - 1] + neighbours[n / 2]);
      }
      patches[k] = patch;
    }
    for (std::size_t k = 0; k < hot_keys.size(); ++k) {
      work.residual.at<float>(static_cast<int>(hot_keys[k] >> 32),
                              static_cast<int>(hot_keys[k] & 0xffffffffu)) = patches[k];
    }
  }

  // 4. Detection image and threshold.
  double noise_gain = 1.0;
  const cv::Mat* detection = &work.residual;
  if (config.matched_filter) {
    const int ksize = 2 * static_cast<int>(std::ceil(3.0 * config.psf_sigma_px)) + 1;
    const cv::Mat kernel = cv::getGaussianKernel(ksize, config.psf_sigma_px, CV_32F);
    noise_gain = kernel.dot(kernel);  // 2-D: sqrt(sum k2d^2) = sum k1d^2
    cv::sepFilter2D(work.residual, work.detection, CV_32F, kernel, kernel, cv::Point(-1, -1), 0.0,
                    cv::BORDER_REFLECT_101);
    detection = &work.detection;
  }
  work.noise_grid.convertTo(work.threshold_grid, CV_32F, config.threshold_sigma * noise_gain);
  InterpolateRows(work.threshold_grid, linear_x, work.threshold_rows);
  work.mask.create(height, width, CV_8U);
  float* threshold_row = work.row_buffer.data();
  for (int r = 0; r < height; ++r) {
    InterpolateColumn(work.threshold_rows, linear_y[static_cast<std::size_t>(r)], threshold_row);
    const float* det = detection->ptr<float>(r);
    std::uint8_t* out = work.mask.ptr<std::uint8_t>(r);
    int c = 0;
    for (; c + 2 * kLanes <= width; c += 2 * kLanes) {
      std::array<std::uint8_t, 2 * kLanes> block;
      for (int k = 0; k < 2 * kLanes; ++k) {
        block[static_cast<std::size_t>(k)] = det[c + k] > threshold_row[c + k] ? 255 : 0;
      }
      std::copy(block.begin(), block.end(), out + c);
    }
    for (; c < width; ++c) out[c] = det[c] > threshold_row[c] ? 255 : 0;
  }

  // 5. Components.
  const int n_labels =
      cv::connectedComponentsWithStats(work.mask, work.labels, work.stats, work.centroids, 8, CV_32S);
  result.candidates = std::max(0, n_labels - 1);
  const cv::Mat& residual = work.residual;
  const cv::Mat& labels = work.labels;
  const double sigma_eff2 = config.psf_sigma_px * config.psf_sigma_px + 1.0 / 12.0;
  const double sigma_eff = std::sqrt(sigma_eff2);
  const double weight_scale2 = config.centroid_weight_scale * config.centroid_weight_scale;
  for (int label = 1; label < n_labels; ++label) {
    const int* s = work.stats.ptr<int>(label);
    const int left = s[cv::CC_STAT_LEFT], top = s[cv::CC_STAT_TOP];
    const int box_w = s[cv::CC_STAT_WIDTH], box_h = s[cv::CC_STAT_HEIGHT];
    const int area = s[cv::CC_STAT_AREA];
    if (area > config.max_area_px) {
      ++result.rejected.too_large;
      continue;
    }
    const Footprint fp = ScanFootprint<Pixel>(image, residual, labels, label, left, top, box_w, box_h, saturation);
    const double peak_noise = noise_at(fp.peak_col, fp.peak_row);
    const double block = BoxSum(residual, fp.peak_col - 1, fp.peak_row - 1, 3);
    if (fp.peak >= config.threshold_sigma * peak_noise &&
        (block <= 0.0 || fp.peak > config.single_pixel_fraction * block)) {
      ++result.rejected.single_pixel;
      result.single_pixel_events.emplace_back(fp.peak_col, fp.peak_row);
      continue;
    }
    if (area < config.min_area_px) {
      ++result.rejected.too_small;
      continue;
    }
    if (fp.saturated_pixels == 0 &&
        SharperThan(residual, fp.peak_col, fp.peak_row, config.sharpness_limit, peak_noise, kSharpnessSignificance)) {
      ++result.rejected.cosmic_ray;
      continue;
    }

    DetectedStar star;
    star.area_px = area;
    star.peak_adu = fp.peak;
    star.saturated_pixels = fp.saturated_pixels;
    star.saturated = fp.saturated_pixels > 0;

    // Footprint shape.
    double fp_col = left + 0.5 * (box_w - 1), fp_row = top + 0.5 * (box_h - 1);
    if (fp.m0 > 0.0) {
      fp_col = fp.m_c / fp.m0;
      fp_row = fp.m_r / fp.m0;
      const double var_c = std::max(fp.m_cc / fp.m0 - fp_col * fp_col, 0.0);
      const double var_r = std::max(fp.m_rr / fp.m0 - fp_row * fp_row, 0.0);
      const double cov = fp.m_cr / fp.m0 - fp_col * fp_row;
      const double mean = 0.5 * (var_c + var_r);
      const double spread = std::sqrt(0.25 * (var_c - var_r) * (var_c - var_r) + cov * cov);
      star.sigma_major_px = std::sqrt(std::max(mean + spread, 0.0));
      star.sigma_minor_px = std::sqrt(std::max(mean - spread, 0.0));
      star.angle_rad = 0.5 * std::atan2(2.0 * cov, var_c - var_r);
      if (star.angle_rad <= -0.5 * kPi) star.angle_rad += kPi;
    }
    star.elongated = star.sigma_major_px > sigma_eff &&
                     star.sigma_major_px > config.elongation_limit * star.sigma_minor_px;
    // The spot's shape for the centroid weights: the PSF for a compact source; for a streak
    // its footprint's axes, each at least the PSF's.
    Covariance spot{sigma_eff2, 0.0, sigma_eff2};
    if (star.elongated) {
      const double major2 = std::max(star.sigma_major_px * star.sigma_major_px, sigma_eff2);
      const double minor2 = std::max(star.sigma_minor_px * star.sigma_minor_px, sigma_eff2);
      const double ca = std::cos(star.angle_rad), sa = std::sin(star.angle_rad);
      spot = {major2 * ca * ca + minor2 * sa * sa, (major2 - minor2) * ca * sa,
              major2 * sa * sa + minor2 * ca * ca};
    }
    const Covariance weight{weight_scale2 * spot.cc, weight_scale2 * spot.cr, weight_scale2 * spot.rr};

    // Window sums: flux and the plain centroid.
    const int margin = config.window_margin_px;
    const Box window = ClipBox(left - margin, top - margin, left + box_w - 1 + margin,
                               top + box_h - 1 + margin, width, height);
    star.at_edge = window.x0 != left - margin || window.y0 != top - margin ||
                   window.x1 != left + box_w - 1 + margin || window.y1 != top + box_h - 1 + margin;
    double sum = 0.0, sum_c = 0.0, sum_r = 0.0;
    for (int r = window.y0; r <= window.y1; ++r) {
      const float* res = residual.ptr<float>(r);
      const int* lab = labels.ptr<int>(r);
      for (int c = window.x0; c <= window.x1; ++c) {
        if (!Usable(lab, c, label)) continue;
        const double v = res[c];
        sum += v;
        sum_c += v * c;
        sum_r += v * r;
      }
    }
    star.flux_adu = sum;

    double col = sum > 0.0 ? sum_c / sum : fp_col;
    double row = sum > 0.0 ? sum_r / sum : fp_row;
    star.method = CentroidMethod::kMoments;
    if (!star.saturated) {
      double wc = fp_col, wr = fp_row;
      if (WeightedCentroid(residual, labels, label, weight, spot, &wc, &wr)) {
        col = wc;
        row = wr;
        star.method = CentroidMethod::kWeighted;
        StreakFitResult streak;
        if (config.streak_fit && star.elongated &&
            StreakFit(residual, labels, label, config.psf_sigma_px, noise_at(fp.peak_col, fp.peak_row),
                      config.gain_e_per_adu, config.streak_fit_max_iterations, wc, wr, star.sigma_major_px,
                      star.angle_rad, star.flux_adu, &streak)) {
          col = streak.col;
          row = streak.row;
          star.method = CentroidMethod::kStreakFit;
          star.streak_length_px = streak.length_px;
          star.centroid_sigma_px = streak.sigma_along_px;
        }
        if (config.gaussian_fit && !star.elongated &&
            GaussianFit(residual, labels, label, config.psf_sigma_px, noise_at(fp.peak_col, fp.peak_row),
                        config.gain_e_per_adu, config.gaussian_fit_max_iterations, &wc, &wr)) {
          col = wc;
          row = wr;
          star.method = CentroidMethod::kGaussianFit;
        }
      }
    }
    star.centroid = {col, row};
    const int pc = std::clamp(static_cast<int>(std::lround(col)), 0, width - 1);
    const int pr = std::clamp(static_cast<int>(std::lround(row)), 0, height - 1);
    star.background_adu = GridAt(work.level_grid, cubic_x[static_cast<std::size_t>(pc)], cubic_y[static_cast<std::size_t>(pr)]);
    star.noise_adu = noise_at(pc, pr);
    if (config.gain_e_per_adu > 0.0) star.flux_e = star.flux_adu * config.gain_e_per_adu;
    const double area_eff = 4.0 * kPi * std::max(star.sigma_major_px * star.sigma_minor_px, sigma_eff2);
    double variance = area_eff * star.noise_adu * star.noise_adu;
    if (config.gain_e_per_adu > 0.0) variance += std::max(star.flux_adu, 0.0) / config.gain_e_per_adu;
    star.snr = variance > 0.0 ? star.flux_adu / std::sqrt(variance) : 0.0;
    result.stars.push_back(star);
  }
  std::sort(result.stars.begin(), result.stars.end(),
            [](const DetectedStar& a, const DetectedStar& b) { return a.flux_adu > b.flux_adu; });
}

}  // namespace

// ---- configuration ---------------------------------------------------------------------------

ConfigIssues ExtractionConfig::Validate() const {
  ConfigIssues issues;
  CheckClosed(issues, "expected_width_px", expected_width_px, 0.0, 100000.0, " px");
  CheckClosed(issues, "expected_height_px", expected_height_px, 0.0, 100000.0, " px");
  CheckClosed(issues, "background_tile_px", background_tile_px, 8.0, 1024.0, " px");
  CheckClosed(issues, "background_clip_sigma", background_clip_sigma, 2.0, 10.0, " sigma");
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

ExtractionResult StarExtractor::Extract(const cv::Mat& image, const std::vector<cv::Point>& hot_pixels) {
  ExtractionResult result;
  if (!config_valid_) {
    result.status = ExtractionStatus::kInvalidConfig;
    return result;
  }
  auto bad = [&result](BadImageReason reason) {
    result.status = ExtractionStatus::kBadImage;
    result.reason = reason;
    return result;
  };
  if (image.empty() || image.rows <= 0 || image.cols <= 0) return bad(BadImageReason::kEmpty);
  if (image.dims != 2 || (image.type() != CV_16UC1 && image.type() != CV_8UC1)) {
    return bad(BadImageReason::kWrongType);
  }
  result.width_px = image.cols;
  result.height_px = image.rows;
  if ((config_.expected_width_px > 0 && image.cols != config_.expected_width_px) ||
      (config_.expected_height_px > 0 && image.rows != config_.expected_height_px)) {
    return bad(BadImageReason::kWrongSize);
  }
  const bool eight_bit = image.type() == CV_8UC1;
  const double saturation =
      config_.saturation_adu > 0.0 ? config_.saturation_adu : (eight_bit ? 255.0 : 65535.0);
  if (eight_bit) {
    ExtractTyped<std::uint8_t>(image, hot_pixels, config_, saturation, *work_, result);
  } else {
    ExtractTyped<std::uint16_t>(image, hot_pixels, config_, saturation, *work_, result);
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
