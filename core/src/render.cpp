#include "astrodeck/core/render.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "astrodeck/core/frames.hpp"
#include "validation.hpp"

namespace astrodeck {
namespace {

constexpr double kSqrtHalf = 0.70710678118654752440;   // 1 / sqrt(2)
constexpr double kInvSqrtTwoPi = 0.39894228040143267794;  // 1 / sqrt(2 pi)

using detail::CheckClosed;
using detail::CheckPositive;

// ---- random numbers -------------------------------------------------------------------------

// xoshiro256** (Blackman & Vigna): a small, fast 64-bit engine for the ~10^6 draws per frame.
// Seeded from the caller's std::mt19937_64, so the caller's engine state fixes the image.
class FastEngine {
 public:
  using result_type = std::uint64_t;

  explicit FastEngine(std::mt19937_64& seeder) {
    for (std::uint64_t& word : state_) word = seeder();
    if ((state_[0] | state_[1] | state_[2] | state_[3]) == 0) state_[0] = 0x9E3779B97F4A7C15ull;
  }

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }

  result_type operator()() {
    const std::uint64_t result = Rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

  // Uniform in (0, 1].
  double UniformOpenClosed() { return static_cast<double>(((*this)() >> 11) + 1) * 0x1.0p-53; }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> state_{};
};

// Standard normal variates by inversion of the CDF, tabulated at 2^12 equal-probability cells
// and interpolated linearly inside each cell (the density is then piecewise constant; the
// quantile error is < 0.01 sigma in the outermost interior cells and ~1e-5 sigma within
// 2.3 sigma). The two outer cells (|x| > 3.37) are sampled exactly from the normal tail by
// Marsaglia's exponential rejection. 32 random bits per variate: two per engine call.
class NormalTable {
 public:
  static constexpr int kBits = 12;
  static constexpr int kCells = 1 << kBits;
  static constexpr int kFractionBits = 32 - kBits;

  NormalTable() {
    // Phi^-1(i / kCells) by Newton from the previous node: Phi is concave for x > 0, so the
    // iterates approach each root from below, monotonically.
    quantile_[kCells / 2] = 0.0F;
    double x = 0.0;
    for (int i = kCells / 2 + 1; i < kCells; ++i) {
      const double p = static_cast<double>(i) / kCells;
      for (int iteration = 0; iteration < 100; ++iteration) {
        const double residual = 0.5 * std::erfc(-x * kSqrtHalf) - p;
        const double step = -residual / (kInvSqrtTwoPi * std::exp(-0.5 * x * x));
        x += step;
        if (std::abs(step) < 1e-13) break;
      }
      quantile_[i] = static_cast<float>(x);
      quantile_[kCells - i] = -static_cast<float>(x);
    }
    tail_start_ = static_cast<double>(quantile_[kCells - 1]);
    quantile_[0] = -quantile_[kCells - 1];  // not used: the outer cells are sampled exactly
    quantile_[kCells] = quantile_[kCells - 1];
  }

  // `bits` holds 32 random bits: the cell index, then the position inside the cell.
  double Decode(std::uint32_t bits, FastEngine& engine) const {
    const std::uint32_t cell = bits >> kFractionBits;
    if (cell == 0) return -Tail(engine);
    if (cell == kCells - 1) return Tail(engine);
    // Sub-cell midpoints keep the distribution exactly symmetric.
    const double fraction = (static_cast<double>(bits & ((1u << kFractionBits) - 1u)) + 0.5) *
                            (1.0 / (1u << kFractionBits));
    const double lo = static_cast<double>(quantile_[cell]);
    const double hi = static_cast<double>(quantile_[cell + 1]);
    return lo + fraction * (hi - lo);
  }

 private:
  // x > tail_start_ with the normal density (Marsaglia 1964).
  double Tail(FastEngine& engine) const {
    for (;;) {
      const double x = -std::log(engine.UniformOpenClosed()) / tail_start_;
      const double y = -std::log(engine.UniformOpenClosed());
      if (y + y >= x * x) return tail_start_ + x;
    }
  }

  std::array<float, kCells + 1> quantile_{};
  double tail_start_ = 0.0;
};

const NormalTable& SharedNormalTable() {
  static const NormalTable table;
  return table;
}

class NormalSource {
 public:
  NormalSource(FastEngine& engine, const NormalTable& table) : engine_(engine), table_(table) {}

  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const std::uint64_t bits = engine_();
    spare_ = table_.Decode(static_cast<std::uint32_t>(bits), engine_);
    has_spare_ = true;
    return table_.Decode(static_cast<std::uint32_t>(bits >> 32), engine_);
  }

 private:
  FastEngine& engine_;
  const NormalTable& table_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Exact Poisson variates for one fixed mean (the uniform sky + dark level, shared by nearly
// every pixel) by inversion: the CDF as 63-bit thresholds plus a guide table that jumps to
// the right neighbourhood, so a draw costs one engine call and ~1 comparison.
class PoissonTable {
 public:
  explicit PoissonTable(double mean) {
    constexpr double kTwoPow63 = 9223372036854775808.0;
    if (mean > 0.0) {
      // The CDF beyond mean + 15 sqrt(mean) + 30 differs from 1 by far less than 2^-63.
      const int k_max = static_cast<int>(std::ceil(mean + 15.0 * std::sqrt(mean) + 30.0));
      const double log_mean = std::log(mean);
      double log_pmf = -mean;  // log P(0); recurrence avoids exp(-mean) underflow
      double cdf = 0.0;
      for (int k = 0; k <= k_max; ++k) {
        if (k > 0) log_pmf += log_mean - std::log(static_cast<double>(k));
        cdf += std::exp(log_pmf);
        thresholds_.push_back(cdf >= 1.0 ? kLast : static_cast<std::uint64_t>(cdf * kTwoPow63));
      }
    }
    thresholds_.push_back(kLast);  // draws are < 2^63: the search always stops here at the latest
    std::size_t k = 0;
    for (std::size_t bucket = 0; bucket < guide_.size(); ++bucket) {
      const std::uint64_t bucket_start = static_cast<std::uint64_t>(bucket) << (63 - kGuideBits);
      while (thresholds_[k] <= bucket_start) ++k;
      guide_[bucket] = static_cast<std::uint32_t>(k);
    }
  }

  double Sample(FastEngine& engine) const {
    const std::uint64_t r = engine() >> 1;
    std::size_t k = guide_[r >> (63 - kGuideBits)];
    while (r >= thresholds_[k]) ++k;
    return static_cast<double>(k);
  }

 private:
  static constexpr int kGuideBits = 10;
  static constexpr std::uint64_t kLast = std::uint64_t{1} << 63;
  std::vector<std::uint64_t> thresholds_;  // P(X <= k) * 2^63
  std::array<std::uint32_t, std::size_t{1} << kGuideBits> guide_{};
};

// ---- expected signal ---------------------------------------------------------------------------

// Expected electrons above the uniform sky + dark level, per pixel, row-major.
class SignalMap {
 public:
  SignalMap(int width, int height)
      : width_(width), height_(height),
        electrons_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0.0F) {}

  int width() const { return width_; }
  int height() const { return height_; }
  const float* data() const { return electrons_.data(); }

  void AddToPixel(int col, int row, double electrons) {
    electrons_[Index(col, row)] += static_cast<float>(electrons);
  }

  // A Gaussian of `sigma_px` centred at (col, row), integrated over each pixel's area
  // [c - 0.5, c + 0.5] x [r - 0.5, r + 0.5] (separable: a product of erf differences), on
  // the pixels within kPsfWindowSigmas of the centre.
  void AddIntegratedGaussian(double col, double row, double electrons, double sigma_px) {
    const double radius = kPsfWindowSigmas * sigma_px;
    int col_lo, col_hi, row_lo, row_hi;
    if (!PixelRange(col, radius, width_, &col_lo, &col_hi)) return;
    if (!PixelRange(row, radius, height_, &row_lo, &row_hi)) return;
    const double scale = kSqrtHalf / sigma_px;
    AxisFractions(col, col_lo, col_hi, scale, &col_weights_);
    AxisFractions(row, row_lo, row_hi, scale, &row_weights_);
    const int n_cols = col_hi - col_lo + 1;
    for (int r = row_lo; r <= row_hi; ++r) {
      const double row_electrons = electrons * row_weights_[static_cast<std::size_t>(r - row_lo)];
      float* out = &electrons_[Index(col_lo, r)];
      for (int c = 0; c < n_cols; ++c) {
        out[c] += static_cast<float>(row_electrons * col_weights_[static_cast<std::size_t>(c)]);
      }
    }
  }

  // A source moving uniformly from `start` to `end` during the exposure: sub-steps of at most
  // kMaxBlurStepPx at the midpoints of equal intervals (so the centroid is the track's
  // midpoint), each an integrated Gaussian with an equal share. The track is first clipped to
  // the image plus the PSF window; the charge of the part outside is lost.
  void AddTrack(const PixelCoord& start, const PixelCoord& end, double electrons,
                double sigma_px) {
    if (!(electrons > 0.0)) return;
    const double x0 = start.col_px, y0 = start.row_px;
    const double dx = end.col_px - x0, dy = end.row_px - y0;
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(dx) || !std::isfinite(dy)) return;
    const double margin = kPsfWindowSigmas * sigma_px + 1.0;
    double t0 = 0.0, t1 = 1.0;
    if (!ClipSegment(x0, dx, -0.5 - margin, width_ - 0.5 + margin, &t0, &t1)) return;
    if (!ClipSegment(y0, dy, -0.5 - margin, height_ - 0.5 + margin, &t0, &t1)) return;
    const double visible_length = (t1 - t0) * std::hypot(dx, dy);
    const long steps = std::max(1L, static_cast<long>(std::ceil(visible_length / kMaxBlurStepPx)));
    const double step_electrons = electrons * (t1 - t0) / static_cast<double>(steps);
    for (long i = 0; i < steps; ++i) {
      const double t = t0 + (t1 - t0) * (static_cast<double>(i) + 0.5) / static_cast<double>(steps);
      AddIntegratedGaussian(x0 + t * dx, y0 + t * dy, step_electrons, sigma_px);
    }
  }

 private:
  std::size_t Index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(col);
  }

  // Pixels (centres at integers) that overlap [centre - radius, centre + radius], within
  // [0, size - 1]. False when none does (or the centre is not finite).
  static bool PixelRange(double centre, double radius, int size, int* lo, int* hi) {
    const double first = std::max(std::floor(centre - radius + 0.5), 0.0);
    const double last = std::min(std::floor(centre + radius + 0.5), size - 1.0);
    if (!(first <= last)) return false;
    *lo = static_cast<int>(first);
    *hi = static_cast<int>(last);
    return true;
  }

  // Fraction of a unit 1-D Gaussian centred at `centre` in each pixel [p - 0.5, p + 0.5].
  static void AxisFractions(double centre, int lo, int hi, double scale,
                            std::vector<double>* fractions) {
    fractions->resize(static_cast<std::size_t>(hi - lo + 1));
    double edge = std::erf((lo - 0.5 - centre) * scale);
    for (int p = lo; p <= hi; ++p) {
      const double next = std::erf((p + 0.5 - centre) * scale);
      (*fractions)[static_cast<std::size_t>(p - lo)] = 0.5 * (next - edge);
      edge = next;
    }
  }

  // Liang-Barsky: narrows [t0, t1] to where x0 + t dx lies in [lo, hi]; false if empty.
  static bool ClipSegment(double x0, double dx, double lo, double hi, double* t0, double* t1) {
    if (dx == 0.0) return x0 >= lo && x0 <= hi;
    double a = (lo - x0) / dx;
    double b = (hi - x0) / dx;
    if (a > b) std::swap(a, b);
    *t0 = std::max(*t0, a);
    *t1 = std::min(*t1, b);
    return *t0 <= *t1;
  }

  int width_;
  int height_;
  std::vector<float> electrons_;
  std::vector<double> col_weights_;
  std::vector<double> row_weights_;
};

// ---- detector --------------------------------------------------------------------------------

struct Detector {
  double background_e = 0.0;  // sky + dark, per pixel
  double full_well_e = 0.0;
  double read_noise_e = 0.0;
  double inverse_gain = 1.0;
  double bias_adu = 0.0;
  int top_code = 65535;
};

// Charge (after the full-well clip) to ADU: read noise already added by the caller.
// Returns the output code; sets *saturated when it is the top code.
inline int ToCode(double signal_e, const Detector& detector, bool* saturated) {
  const double shifted = signal_e * detector.inverse_gain + detector.bias_adu + 0.5;
  if (shifted >= detector.top_code) {
    *saturated = true;
    return detector.top_code;
  }
  if (!(shifted >= 1.0)) return 0;  // rounds to 0 (also catches NaN)
  return static_cast<int>(shifted);
}

template <typename Pixel>
int FormNoiseless(const SignalMap& signal, const Detector& detector, cv::Mat& image) {
  int saturated_pixels = 0;
  const float* in = signal.data();
  for (int row = 0; row < signal.height(); ++row) {
    Pixel* out = image.ptr<Pixel>(row);
    for (int col = 0; col < signal.width(); ++col, ++in) {
      double charge = detector.background_e + static_cast<double>(*in);
      bool saturated = false;
      if (charge > detector.full_well_e) {
        charge = detector.full_well_e;
        saturated = true;
      }
      out[col] = static_cast<Pixel>(ToCode(charge, detector, &saturated));
      saturated_pixels += saturated ? 1 : 0;
    }
  }
  return saturated_pixels;
}

template <typename Pixel>
int FormNoisy(const SignalMap& signal, const Detector& detector, FastEngine& engine,
              cv::Mat& image) {
  const double background = detector.background_e;
  const bool background_gaussian = background >= kShotNoiseGaussianThresholdE;
  const double background_sigma = std::sqrt(background);
  const PoissonTable background_poisson(background_gaussian ? 0.0 : background);
  NormalSource normal(engine, SharedNormalTable());
  const bool read_noise = detector.read_noise_e > 0.0;

  int saturated_pixels = 0;
  const float* in = signal.data();
  for (int row = 0; row < signal.height(); ++row) {
    Pixel* out = image.ptr<Pixel>(row);
    for (int col = 0; col < signal.width(); ++col, ++in) {
      const double extra = static_cast<double>(*in);
      double charge;
      if (background_gaussian) {
        // Every pixel is at or above the threshold.
        const double expected = background + std::max(extra, 0.0);
        charge = expected + (extra > 0.0 ? std::sqrt(expected) : background_sigma) * normal.Next();
      } else if (!(extra > 0.0)) {
        charge = background_poisson.Sample(engine);
      } else if (background + extra >= kShotNoiseGaussianThresholdE) {
        const double expected = background + extra;
        charge = expected + std::sqrt(expected) * normal.Next();
      } else {
        // Poisson(b + s) = Poisson(b) + Poisson(s) for independent draws.
        std::poisson_distribution<int> source(extra);
        charge = background_poisson.Sample(engine) + static_cast<double>(source(engine));
      }
      bool saturated = false;
      if (charge > detector.full_well_e) {
        charge = detector.full_well_e;
        saturated = true;
      } else if (charge < 0.0) {
        charge = 0.0;
      }
      if (read_noise) charge += detector.read_noise_e * normal.Next();
      out[col] = static_cast<Pixel>(ToCode(charge, detector, &saturated));
      saturated_pixels += saturated ? 1 : 0;
    }
  }
  return saturated_pixels;
}

// splitmix64 (Steele, Lea & Flood): a fully specified generator, so hot-pixel positions do
// not depend on the standard library's distributions.
std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

ConfigIssues ImagingConfig::Validate() const {
  ConfigIssues issues;
  CheckPositive(issues, "psf_sigma_px", psf_sigma_px, 20.0, " px");
  CheckPositive(issues, "zero_point_e_per_s", zero_point_e_per_s, 1e12, " e/s");
  CheckClosed(issues, "extinction_mag_per_airmass", extinction_mag_per_airmass, 0.0, 5.0,
              " mag/airmass");
  CheckClosed(issues, "sky_background_e_per_px_per_s", sky_background_e_per_px_per_s, 0.0, 1e7,
              " e/px/s");
  CheckClosed(issues, "dark_current_e_per_px_per_s", dark_current_e_per_px_per_s, 0.0, 1e7,
              " e/px/s");
  CheckClosed(issues, "read_noise_e", read_noise_e, 0.0, 1e4, " e");
  CheckPositive(issues, "gain_e_per_adu", gain_e_per_adu, 1e4, " e/ADU");
  CheckClosed(issues, "bias_adu", bias_adu, 0.0, 65535.0, " ADU");
  CheckPositive(issues, "full_well_e", full_well_e, 1e8, " e");
  if (!(hot_pixel_count >= 0 && hot_pixel_count <= 1000000)) {
    issues.push_back({"hot_pixel_count", std::to_string(hot_pixel_count), "[0, 1000000]"});
  }
  CheckClosed(issues, "hot_pixel_e_per_s", hot_pixel_e_per_s, 0.0, 1e9, " e/s");
  return issues;
}

double StarElectrons(const ImagingConfig& config, double v_mag, double airmass, double exposure_s) {
  const double magnitude = v_mag + config.extinction_mag_per_airmass * airmass;
  return config.zero_point_e_per_s * std::pow(10.0, -0.4 * magnitude) * exposure_s;
}

double Airmass(double elevation_rad) {
  // Kasten & Young (1989), Applied Optics 28(22) 4735, eq. 3, written with the altitude.
  const double h = std::clamp(elevation_rad, 0.0, kPi / 2.0);
  const double h_deg = h * kRadToDeg;
  return 1.0 / (std::sin(h) + 0.50572 * std::pow(h_deg + 6.07995, -1.6364));
}

std::vector<cv::Point> HotPixelPositions(const ImagingConfig& config, int width_px, int height_px) {
  std::vector<cv::Point> positions;
  if (width_px <= 0 || height_px <= 0 || config.hot_pixel_count <= 0) return positions;
  const std::uint64_t pixels =
      static_cast<std::uint64_t>(width_px) * static_cast<std::uint64_t>(height_px);
  const std::uint64_t count =
      std::min<std::uint64_t>(static_cast<std::uint64_t>(config.hot_pixel_count), pixels);
  // The size enters the seed: a different sensor size gets its own pattern.
  std::uint64_t state = config.hot_pixel_seed;
  const std::uint64_t mixed = SplitMix64(&state);
  state = mixed ^ (static_cast<std::uint64_t>(width_px) << 32) ^ static_cast<std::uint64_t>(height_px);
  std::vector<bool> taken(static_cast<std::size_t>(pixels), false);
  positions.reserve(static_cast<std::size_t>(count));
  while (positions.size() < count) {
    const std::uint64_t index = SplitMix64(&state) % pixels;  // bias < pixels / 2^64
    if (taken[static_cast<std::size_t>(index)]) continue;
    taken[static_cast<std::size_t>(index)] = true;
    positions.emplace_back(static_cast<int>(index % static_cast<std::uint64_t>(width_px)),
                           static_cast<int>(index / static_cast<std::uint64_t>(width_px)));
  }
  return positions;
}

RenderedFrame RenderFrame(const RenderInput& input, const ImagingConfig& config,
                          std::mt19937_64& rng) {
  assert(config.Validate().empty());
  assert(input.width_px >= 1 && input.height_px >= 1);
  assert(input.bit_depth == 8 || input.bit_depth == 16);
  assert(input.exposure_s >= 0.0);
  assert(input.transparency >= 0.0 && input.transparency <= 1.0);

  RenderedFrame frame;
  const bool eight_bit = input.bit_depth == 8;
  if (input.width_px <= 0 || input.height_px <= 0) {
    frame.image.create(0, 0, eight_bit ? CV_8UC1 : CV_16UC1);
    return frame;
  }
  const double t = std::max(input.exposure_s, 0.0);
  const double transparency = std::clamp(input.transparency, 0.0, 1.0);

  SignalMap signal(input.width_px, input.height_px);
  for (const StarTrack& star : input.stars) {
    signal.AddTrack(star.start, star.end, star.electrons * transparency, config.psf_sigma_px);
  }
  for (const FalseObject& object : input.false_objects) {
    if (object.kind == FalseObject::Kind::kSatelliteStreak) {
      signal.AddTrack(object.start, object.end, object.electrons * transparency,
                      config.psf_sigma_px);
    } else {
      signal.AddTrack(object.start, object.start, object.electrons, kCosmicRaySigmaPx);
    }
  }
  const double hot_e = config.hot_pixel_e_per_s * t;
  if (hot_e > 0.0) {
    for (const cv::Point& p : HotPixelPositions(config, input.width_px, input.height_px)) {
      signal.AddToPixel(p.x, p.y, hot_e);
    }
  }

  Detector detector;
  detector.background_e =
      (config.sky_background_e_per_px_per_s + config.dark_current_e_per_px_per_s) * t;
  detector.full_well_e = config.full_well_e;
  detector.read_noise_e = config.read_noise_e;
  detector.inverse_gain = 1.0 / config.gain_e_per_adu;
  detector.bias_adu = config.bias_adu;
  detector.top_code = eight_bit ? 255 : 65535;

  frame.image.create(input.height_px, input.width_px, eight_bit ? CV_8UC1 : CV_16UC1);
  if (config.noise) {
    FastEngine engine(rng);
    frame.saturated_pixels = eight_bit ? FormNoisy<std::uint8_t>(signal, detector, engine, frame.image)
                                       : FormNoisy<std::uint16_t>(signal, detector, engine, frame.image);
  } else {
    frame.saturated_pixels = eight_bit ? FormNoiseless<std::uint8_t>(signal, detector, frame.image)
                                       : FormNoiseless<std::uint16_t>(signal, detector, frame.image);
  }
  return frame;
}

}  // namespace astrodeck
