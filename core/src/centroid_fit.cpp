#include "centroid_fit.hpp"

#include "pixel_loops.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace astrodeck::detail {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// The weighted Gauss-Newton normal equations at a parameter vector, and its chi2: one pass
// over the samples fills all three, so an accepted step's evaluation is the next iteration's.
struct NormalEquations {
  Mat6 normal = Mat6::Zero();    // sum w J J^T
  Vec6 gradient = Vec6::Zero();  // sum w (v - m) J
  double chi2 = 0.0;             // sum w (v - m)^2
  void Add(const Vec6& jacobian, double residual, double weight) {
    // The lower triangle only (21 terms), mirrored in Finish(): this is the inner loop of
    // every fit, and Eigen's generic rank update is several times slower at 6 x 6.
    for (int col = 0; col < 6; ++col) {
      const double wj = weight * jacobian[col];
      for (int row = col; row < 6; ++row) normal(row, col) += wj * jacobian[row];
    }
    gradient += (weight * residual) * jacobian;
    chi2 += weight * residual * residual;
  }
  void Finish() { normal.triangularView<Eigen::StrictlyUpper>() = normal.transpose(); }
};

// The Levenberg-Marquardt loop both fits share. `evaluate(p, &eq)` fills the normal
// equations and chi2 at p; `valid(p)` refuses a step outside the model's domain; `small(step)`
// says the step is converged. A step is taken when it does not raise chi2 (lambda then
// shrinks); up to 8 damping increases per iteration. When no step lowers chi2 the fit is at
// its minimum (to precision): converged. Returns convergence; `at_solution` holds the normal
// equations at the returned p (the covariance's). Each trial point is evaluated once, with
// its Jacobian: steps are almost always taken, so that evaluation is the next iteration's.
template <typename Evaluate, typename Valid, typename Small>
bool LevenbergMarquardt(Vec6* p, int max_iterations, Evaluate evaluate, Valid valid, Small small,
                        NormalEquations* at_solution) {
  NormalEquations current;
  evaluate(*p, &current);
  double lambda = 1e-3;
  bool converged = false;
  for (int iteration = 0; iteration < max_iterations && !converged; ++iteration) {
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Mat6 damped = current.normal;
      damped.diagonal() *= 1.0 + lambda;
      const Vec6 step = damped.ldlt().solve(current.gradient);
      const Vec6 candidate = *p + step;
      if (!step.allFinite() || !valid(candidate)) {
        lambda *= 10.0;
        continue;
      }
      NormalEquations trial;
      evaluate(candidate, &trial);
      if (trial.chi2 <= current.chi2) {
        improved = true;
        converged = small(step);
        *p = candidate;
        current = trial;
        lambda = std::max(lambda * 0.1, 1e-7);
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) converged = true;
  }
  *at_solution = current;
  return converged;
}

// ---- streak ----------------------------------------------------------------------------------

// The streak model is evaluated kFitLanes samples at a time, each lane with its own sums, in
// plain loops the compiler turns into vector code (ASTRODECK_PIXEL_LOOP: AVX2 where the CPU
// has it). Lanes keep every sum in a fixed order, so no floating-point reassociation is
// needed; the lanes are added at the end.
constexpr int kFitLanes = 4;

// erf(x) from exp(-x^2), which the model's Jacobian needs anyway: Abramowitz and Stegun
// 7.1.26, |error| <= 1.5e-7. In the model that is 1.5e-7 of the trail's peak, under 1e-5 of
// a pixel's noise at the brightest, so the fit cannot tell; the library's erf was a third of
// a trailed star's fit.
ASTRODECK_INLINE double ErfFromGaussian(double x, double exp_minus_x2) {
  const double t = 1.0 / (1.0 + 0.3275911 * std::abs(x));
  const double poly =
      t *
      (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
  return std::copysign(1.0 - poly * exp_minus_x2, x);
}

// exp(-u^2) at a segment end, 0 beyond |u| = 6 (e^-36 = 2e-16: there erf is +-1 to the last
// bit and the end adds nothing).
ASTRODECK_INLINE double EndGaussian(double u) {
  const double g = ExpNonPositive(-u * u);
  return u * u > 36.0 ? 0.0 : g;
}

// The usable pixels within the streak's reach of its start, with inverse-variance weights
// (1/ADU^2), as arrays padded to whole blocks of kFitLanes (padding: weight 0 at the start).
struct StreakSamples {
  std::vector<double> col, row, value, weight;
  std::size_t used = 0;  // samples before the padding
};

StreakSamples CollectStreakSamples(const cv::Mat& residual, const cv::Mat& labels, int label,
                                   double s, double h0, const StreakStart& start,
                                   const PixelNoise& noise) {
  const double reach = h0 * 1.5 + 4.0 * s + 2.0;
  const Box b =
      ClipBox(static_cast<int>(std::floor(start.col - reach)),
              static_cast<int>(std::floor(start.row - reach)),
              static_cast<int>(std::ceil(start.col + reach)),
              static_cast<int>(std::ceil(start.row + reach)), residual.cols, residual.rows);
  StreakSamples samples;
  const double ca0 = std::cos(start.angle_rad), sa0 = std::sin(start.angle_rad);
  for (int r = b.y0; r <= b.y1; ++r) {
    const float* res = residual.ptr<float>(r);
    const int* lab = labels.ptr<int>(r);
    for (int c = b.x0; c <= b.x1; ++c) {
      if (!Usable(lab, c, label)) continue;
      const double dx = c - start.col, dy = r - start.row;
      const double along = dx * ca0 + dy * sa0, across = -dx * sa0 + dy * ca0;
      if (std::abs(along) > h0 * 1.5 + 4.0 * s || std::abs(across) > 4.0 * s + 1.0) continue;
      const double v = res[c];
      samples.col.push_back(c);
      samples.row.push_back(r);
      samples.value.push_back(v);
      samples.weight.push_back(1.0 / noise.Variance(v));
    }
  }
  samples.used = samples.col.size();
  while (samples.col.size() % kFitLanes != 0) {
    samples.col.push_back(start.col);
    samples.row.push_back(start.row);
    samples.value.push_back(0.0);
    samples.weight.push_back(0.0);
  }
  return samples;
}

// The parameters' derived values for one evaluation.
struct StreakTerms {
  double col, row, h, flux, offset;
  double cphi, sphi, k;  // angle's cosine and sine; flux per unit length F / (2h)
  double inv_s2, inv_sqrt2_s, norm, inv_2h, inv_2h2;
};

// The blurred-segment model (see centroid_fit.hpp) and its analytic Jacobian over all samples,
// accumulated into the normal equations: the lower triangle (21), the gradient (6) and chi2,
// per lane.
ASTRODECK_PIXEL_LOOP void AccumulateStreak(const StreakSamples& samples, const StreakTerms& m,
                                           double sums[28][kFitLanes]) {
  for (std::size_t base = 0; base < samples.col.size(); base += kFitLanes) {
    double j[6][kFitLanes], residual[kFitLanes], weight[kFitLanes];
    for (int k = 0; k < kFitLanes; ++k) {
      const std::size_t i = base + static_cast<std::size_t>(k);
      const double dx = samples.col[i] - m.col, dy = samples.row[i] - m.row;
      const double a = dx * m.cphi + dy * m.sphi;  // along the segment
      const double t = dy * m.cphi - dx * m.sphi;  // across it
      const double g = m.norm * ExpNonPositive(-0.5 * t * t * m.inv_s2);
      // The segment's ends: u = (a +- h) / (sqrt(2) s), N((a +- h); s) = norm exp(-u^2).
      const double u_plus = (a + m.h) * m.inv_sqrt2_s, u_minus = (a - m.h) * m.inv_sqrt2_s;
      const double gauss_plus = EndGaussian(u_plus), gauss_minus = EndGaussian(u_minus);
      const double e =
          0.5 * (ErfFromGaussian(u_plus, gauss_plus) - ErfFromGaussian(u_minus, gauss_minus));
      const double de_da = m.norm * (gauss_plus - gauss_minus);
      const double de_dh = m.norm * (gauss_plus + gauss_minus);
      const double dg_dt = -t * m.inv_s2 * g;
      // da/dcol = -cos, da/drow = -sin, dt/dcol = sin, dt/drow = -cos, da/dphi = t, dt/dphi = -a
      j[0][k] = m.k * (dg_dt * m.sphi * e - g * de_da * m.cphi);
      j[1][k] = m.k * (-dg_dt * m.cphi * e - g * de_da * m.sphi);
      j[2][k] = m.flux * g * (de_dh * m.inv_2h - e * m.inv_2h2);
      j[3][k] = m.k * (g * de_da * t - dg_dt * a * e);
      j[4][k] = g * e * m.inv_2h;
      j[5][k] = 1.0;
      residual[k] = samples.value[i] - (m.offset + m.k * g * e);
      weight[k] = samples.weight[i];
    }
    int n = 0;
    for (int col = 0; col < 6; ++col) {
      for (int row = col; row < 6; ++row, ++n) {
        for (int k = 0; k < kFitLanes; ++k) sums[n][k] += weight[k] * j[col][k] * j[row][k];
      }
    }
    for (int col = 0; col < 6; ++col) {
      for (int k = 0; k < kFitLanes; ++k) sums[21 + col][k] += weight[k] * residual[k] * j[col][k];
    }
    for (int k = 0; k < kFitLanes; ++k) sums[27][k] += weight[k] * residual[k] * residual[k];
  }
}

class StreakModel {
 public:
  StreakModel(double s, const StreakSamples& samples)
      : s2_(s * s), inv_sqrt2_s_(kSqrtHalf / s), norm_(kInvSqrtTwoPi / s), samples_(samples) {}

  void Evaluate(const Vec6& q, NormalEquations* eq) const {
    const double h = q[2];
    const StreakTerms terms{q[0],         q[1],         h,           q[4],       q[5],
                            std::cos(q[3]), std::sin(q[3]), q[4] / (2.0 * h), 1.0 / s2_, inv_sqrt2_s_,
                            norm_,        0.5 / h,      0.5 / (h * h)};
    double sums[28][kFitLanes] = {};
    AccumulateStreak(samples_, terms, sums);
    const auto total = [&](int n) {
      double sum = 0.0;
      for (int k = 0; k < kFitLanes; ++k) sum += sums[n][k];
      return sum;
    };
    int n = 0;
    for (int col = 0; col < 6; ++col) {
      for (int row = col; row < 6; ++row) eq->normal(row, col) = total(n++);
    }
    for (int col = 0; col < 6; ++col) eq->gradient[col] = total(21 + col);
    eq->chi2 = total(27);
    eq->Finish();
  }

 private:
  double s2_, inv_sqrt2_s_, norm_;
  const StreakSamples& samples_;
};

// ---- round spot ------------------------------------------------------------------------------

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

struct SpotSample {
  int c, r;
  double value, weight;
};

// The separable model b + A X(c) Y(r) over a box: the axis profiles are evaluated once per
// column and row for a parameter vector p = [A, col, row, sigma_c, sigma_r, b].
class SpotModel {
 public:
  explicit SpotModel(const Box& box)
      : box_(box),
        px_(static_cast<std::size_t>(box.x1 - box.x0 + 1)),
        py_(static_cast<std::size_t>(box.y1 - box.y0 + 1)) {}

  void SetParameters(const Vec6& q) {
    for (int c = box_.x0; c <= box_.x1; ++c)
      px_[static_cast<std::size_t>(c - box_.x0)] = PixelFraction(c, q[1], q[3]);
    for (int r = box_.y0; r <= box_.y1; ++r)
      py_[static_cast<std::size_t>(r - box_.y0)] = PixelFraction(r, q[2], q[4]);
  }
  const AxisProfile& X(int c) const { return px_[static_cast<std::size_t>(c - box_.x0)]; }
  const AxisProfile& Y(int r) const { return py_[static_cast<std::size_t>(r - box_.y0)]; }

 private:
  Box box_;
  std::vector<AxisProfile> px_, py_;
};

// Amplitude and offset by linear least squares for the starting shape (in `model`); false
// when they are not determined or the amplitude is not positive.
bool StartAmplitude(const std::vector<SpotSample>& samples, const SpotModel& model, Vec6* p) {
  double sgg = 0, sg = 0, s1 = 0, sgv = 0, sv = 0;
  for (const SpotSample& s : samples) {
    const double g = model.X(s.c).value * model.Y(s.r).value;
    sgg += s.weight * g * g;
    sg += s.weight * g;
    s1 += s.weight;
    sgv += s.weight * g * s.value;
    sv += s.weight * s.value;
  }
  const double det = sgg * s1 - sg * sg;
  if (!(det > 0.0)) return false;
  (*p)[0] = (sgv * s1 - sg * sv) / det;
  (*p)[5] = (sgg * sv - sg * sgv) / det;
  return (*p)[0] > 0.0;
}

}  // namespace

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
    const Box b =
        ClipBox(cx - half_c, cy - half_r, cx + half_c, cy + half_r, residual.cols, residual.rows);
    double s0 = 0.0, sx = 0.0, sy = 0.0;
    // Along a row the weight exp(-q/2) is a Gaussian in dx: from one column to the next it is
    // multiplied by a ratio that itself changes by the constant factor exp(-ia). Two exp per
    // row instead of one per pixel (that exp was a sixth of a trailed frame); the products
    // drift from exp's values by a few ulp over a row.
    const double ratio_step = std::exp(-ia);
    for (int r = b.y0; r <= b.y1; ++r) {
      const float* res = residual.ptr<float>(r);
      const int* lab = labels.ptr<int>(r);
      const double dy = r - y;
      const double dx0 = b.x0 - x;
      double w = std::exp(-0.5 * (ia * dx0 * dx0 + 2.0 * ib * dx0 * dy + ic * dy * dy));
      double ratio = std::exp(-0.5 * (ia * (2.0 * dx0 + 1.0) + 2.0 * ib * dy));
      for (int c = b.x0; c <= b.x1; ++c, w *= ratio, ratio *= ratio_step) {
        if (!Usable(lab, c, label)) continue;
        const double dx = c - x;
        const double q = ia * dx * dx + 2.0 * ib * dx * dy + ic * dy * dy;
        if (q > 16.0) continue;  // beyond 4 sigma of the weights: < 3.4e-4
        const double v = w * static_cast<double>(res[c]);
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
    if (!std::isfinite(x) || !std::isfinite(y) ||
        std::hypot(x - start_col, y - start_row) > max_wander) {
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

bool StreakFit(const cv::Mat& residual, const cv::Mat& labels, int label, double psf_sigma,
               const PixelNoise& noise, int max_iterations, const StreakStart& start,
               StreakFitResult* out) {
  const double s = std::sqrt(psf_sigma * psf_sigma + 1.0 / 12.0);
  // A uniform segment of half-length h has variance h^2 / 3 along it, plus the PSF's.
  const double h0 =
      std::sqrt(3.0 * std::max(start.sigma_major_px * start.sigma_major_px - s * s, 0.25));
  const StreakSamples samples = CollectStreakSamples(residual, labels, label, s, h0, start, noise);
  if (samples.used < 20) return false;

  StreakModel model(s, samples);
  auto evaluate = [&](const Vec6& q, NormalEquations* eq) { model.Evaluate(q, eq); };
  Vec6 p;
  p << start.col, start.row, h0, start.angle_rad, std::max(start.flux_adu, 1.0), 0.0;
  NormalEquations at_solution;
  const bool converged = LevenbergMarquardt(
      &p, max_iterations, evaluate, [](const Vec6& q) { return q[2] > 0.25 && q[4] > 0.0; },
      [](const Vec6& step) { return std::abs(step[0]) < 1e-4 && std::abs(step[1]) < 1e-4; },
      &at_solution);
  const bool plausible =
      std::hypot(p[0] - start.col, p[1] - start.row) < 2.0 + 0.5 * h0 && p[2] < 3.0 * h0 + 3.0;
  if (!converged || !plausible) return false;

  // Covariance of the centre from the Gauss-Newton normal matrix at the solution.
  const Mat6& normal = at_solution.normal;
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

bool GaussianFit(const cv::Mat& residual, const cv::Mat& labels, int label, double psf_sigma,
                 const PixelNoise& noise, int max_iterations, double* col, double* row) {
  const double sigma_eff = std::sqrt(psf_sigma * psf_sigma + 1.0 / 12.0);
  const int half = std::max(3, static_cast<int>(std::ceil(3.0 * sigma_eff)) + 1);
  const int cx = static_cast<int>(std::lround(*col));
  const int cy = static_cast<int>(std::lround(*row));
  const Box b = ClipBox(cx - half, cy - half, cx + half, cy + half, residual.cols, residual.rows);
  std::vector<SpotSample> samples;
  samples.reserve(static_cast<std::size_t>((b.x1 - b.x0 + 1) * (b.y1 - b.y0 + 1)));
  for (int r = b.y0; r <= b.y1; ++r) {
    const float* res = residual.ptr<float>(r);
    const int* lab = labels.ptr<int>(r);
    for (int c = b.x0; c <= b.x1; ++c) {
      if (!Usable(lab, c, label)) continue;
      const double v = res[c];
      samples.push_back({c, r, v, 1.0 / noise.Variance(v)});
    }
  }
  if (samples.size() < 12) return false;

  // p = [A, col, row, sigma_c, sigma_r, b]
  Vec6 p;
  p << 0.0, *col, *row, psf_sigma, psf_sigma, 0.0;
  SpotModel model(b);
  model.SetParameters(p);
  if (!StartAmplitude(samples, model, &p)) return false;

  auto evaluate = [&](const Vec6& q, NormalEquations* eq) {
    model.SetParameters(q);
    for (const SpotSample& s : samples) {
      const AxisProfile& ax = model.X(s.c);
      const AxisProfile& ay = model.Y(s.r);
      Vec6 j;
      j << ax.value * ay.value, q[0] * ax.d_mu * ay.value, q[0] * ax.value * ay.d_mu,
          q[0] * ax.d_sigma * ay.value, q[0] * ax.value * ay.d_sigma, 1.0;
      eq->Add(j, s.value - (q[5] + q[0] * ax.value * ay.value), s.weight);
    }
    eq->Finish();
  };
  NormalEquations at_solution;
  const bool converged = LevenbergMarquardt(
      &p, max_iterations, evaluate, [](const Vec6& q) { return q[3] > 0.05 && q[4] > 0.05; },
      [](const Vec6& step) { return std::abs(step[1]) < 1e-5 && std::abs(step[2]) < 1e-5; },
      &at_solution);
  const bool plausible = p[0] > 0.0 && p[3] > 0.3 * psf_sigma && p[3] < 4.0 * psf_sigma &&
                         p[4] > 0.3 * psf_sigma && p[4] < 4.0 * psf_sigma &&
                         std::abs(p[1] - *col) < 1.0 && std::abs(p[2] - *row) < 1.0;
  if (!converged || !plausible) return false;
  *col = p[1];
  *row = p[2];
  return true;
}

}  // namespace astrodeck::detail
