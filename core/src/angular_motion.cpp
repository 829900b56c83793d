#include "astrodeck/core/angular_motion.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <cmath>

#include "astrodeck/core/format.hpp"

namespace astrodeck {
namespace {

constexpr double kNsPerS = 1e9;

double SecondsFrom(std::int64_t epoch_unix_ns, std::int64_t t_unix_ns) {
  return static_cast<double>(t_unix_ns - epoch_unix_ns) / kNsPerS;
}

}  // namespace

DeckMotion MotionFit::Between(std::int64_t from_unix_ns, std::int64_t to_unix_ns) const {
  DeckMotion motion;
  if (from_unix_ns == to_unix_ns) return motion;
  const double tau_from = SecondsFrom(epoch_unix_ns_, from_unix_ns);
  const double tau_to = SecondsFrom(epoch_unix_ns_, to_unix_ns);
  if (gyro_) {
    // R(t_b) = R(t_a) P(a, b) with P the integrated rotation, so R(to)^T R(from) is P(to, from)
    // when to < from and P(from, to)^T otherwise.
    if (to_unix_ns < from_unix_ns) return Integrate(to_unix_ns, from_unix_ns);
    motion = Integrate(from_unix_ns, to_unix_ns);
    motion.R_deckto_from_deckfrom.transposeInPlace();
    return motion;
  }
  Vec3 phi_from = constant_;
  Vec3 phi_to = constant_;
  Eigen::Matrix<double, 3, 9> G = Eigen::Matrix<double, 3, 9>::Zero();
  double power_from = tau_from;
  double power_to = tau_to;
  for (int p = 1; p <= degree_; ++p) {
    phi_from += coefficients_.col(p - 1) * power_from;
    phi_to += coefficients_.col(p - 1) * power_to;
    G.block<3, 3>(0, 3 * (p - 1)) = (power_from - power_to) * Mat3::Identity();
    power_from *= tau_from;
    power_to *= tau_to;
  }
  motion.R_deckto_from_deckfrom = ExpRotation(phi_to).transpose() * ExpRotation(phi_from);
  motion.covariance_deck = G * coefficient_covariance_ * G.transpose();
  return motion;
}

DeckMotion MotionFit::Integrate(std::int64_t a_unix_ns, std::int64_t b_unix_ns) const {
  assert(!rates_.empty() && a_unix_ns < b_unix_ns);
  DeckMotion motion;
  std::vector<double> weight(rates_.size(), 0.0);
  // The breakpoints: a, every sample time inside (a, b), b.
  std::vector<std::int64_t> cuts{a_unix_ns};
  for (const AngularRateSample& r : rates_) {
    if (r.utc_unix_ns > a_unix_ns && r.utc_unix_ns < b_unix_ns) cuts.push_back(r.utc_unix_ns);
  }
  cuts.push_back(b_unix_ns);
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const std::int64_t mid = cuts[c] + (cuts[c + 1] - cuts[c]) / 2;
    const double length_s = static_cast<double>(cuts[c + 1] - cuts[c]) / kNsPerS;
    // The rate at `mid`: linear between the samples around it, the nearest one beyond them.
    const auto after = std::lower_bound(rates_.begin(), rates_.end(), mid,
                                        [](const AngularRateSample& r, std::int64_t t) { return r.utc_unix_ns < t; });
    std::size_t i1 = static_cast<std::size_t>(after - rates_.begin());
    Vec3 omega;
    if (i1 == 0 || i1 == rates_.size()) {
      const std::size_t i = i1 == 0 ? 0 : rates_.size() - 1;
      omega = rates_[i].omega_deck;
      weight[i] += length_s;
    } else {
      const std::size_t i0 = i1 - 1;
      const double f = static_cast<double>(mid - rates_[i0].utc_unix_ns) /
                       static_cast<double>(rates_[i1].utc_unix_ns - rates_[i0].utc_unix_ns);
      omega = (1.0 - f) * rates_[i0].omega_deck + f * rates_[i1].omega_deck;
      weight[i0] += (1.0 - f) * length_s;
      weight[i1] += f * length_s;
    }
    motion.R_deckto_from_deckfrom = motion.R_deckto_from_deckfrom * ExpRotation(omega * length_s);
  }
  for (std::size_t i = 0; i < rates_.size(); ++i) motion.covariance_deck += weight[i] * weight[i] * rates_[i].covariance_deck;
  return motion;
}

Vec3 MotionFit::ExposureMeanOffset(std::int64_t mid_unix_ns, double exposure_s) const {
  if (degree_ < 2 || exposure_s <= 0.0) return Vec3::Zero();
  const double tau_mid = SecondsFrom(epoch_unix_ns_, mid_unix_ns);
  auto phi = [&](double tau) {
    Vec3 value = Vec3::Zero();
    double power = tau;
    for (int p = 1; p <= degree_; ++p) {
      value += coefficients_.col(p - 1) * power;
      power *= tau;
    }
    return value;
  };
  // Gauss-Legendre on [-T/2, T/2]: nodes 0, +-sqrt(3/5) T/2, weights 8/18, 5/18, 5/18.
  const double h = 0.5 * exposure_s * std::sqrt(0.6);
  const Vec3 mean = (8.0 * phi(tau_mid) + 5.0 * phi(tau_mid - h) + 5.0 * phi(tau_mid + h)) / 18.0;
  return mean - phi(tau_mid);
}

Vec3 MotionFit::OmegaDeck() const {
  if (!gyro_) return coefficients_.col(0);
  const auto nearest = std::min_element(rates_.begin(), rates_.end(), [this](const AngularRateSample& a, const AngularRateSample& b) {
    return std::llabs(a.utc_unix_ns - epoch_unix_ns_) < std::llabs(b.utc_unix_ns - epoch_unix_ns_);
  });
  return nearest->omega_deck;
}

AngularMotionModel::AngularMotionModel(const MotionModelConfig& config) : config_(config) {
  assert(config_.Validate().empty());
}

void AngularMotionModel::AddSample(const AttitudeSample& sample) {
  const auto at = std::upper_bound(samples_.begin(), samples_.end(), sample.utc_unix_ns,
                                   [](std::int64_t t, const AttitudeSample& s) { return t < s.utc_unix_ns; });
  samples_.insert(at, sample);
  // Keep twice the window: epochs may lag the newest sample by a frame or two.
  const auto keep_ns = static_cast<std::int64_t>(2.0 * config_.window_s * kNsPerS);
  while (!samples_.empty() && samples_.back().utc_unix_ns - samples_.front().utc_unix_ns > keep_ns) {
    samples_.pop_front();
  }
}

void AngularMotionModel::AddRate(const AngularRateSample& rate) {
  const auto at = std::upper_bound(rates_.begin(), rates_.end(), rate.utc_unix_ns,
                                   [](std::int64_t t, const AngularRateSample& s) { return t < s.utc_unix_ns; });
  rates_.insert(at, rate);
  // Keep what any epoch near the newest needs (skews are at most 1 s).
  const auto keep_ns = static_cast<std::int64_t>((2.0 + 2.0 * config_.max_rate_age_s) * kNsPerS);
  while (!rates_.empty() && rates_.back().utc_unix_ns - rates_.front().utc_unix_ns > keep_ns) rates_.pop_front();
}

void AngularMotionModel::Clear() {
  samples_.clear();
  rates_.clear();
}

std::optional<MotionFit> AngularMotionModel::Fit(std::int64_t epoch_unix_ns, std::string* why) const {
  MotionFit fit;
  fit.epoch_unix_ns_ = epoch_unix_ns;
  // 1. The gyro: the rate closest to the epoch, when close enough.
  const AngularRateSample* nearest = nullptr;
  for (const AngularRateSample& rate : rates_) {
    if (nearest == nullptr || std::llabs(rate.utc_unix_ns - epoch_unix_ns) < std::llabs(nearest->utc_unix_ns - epoch_unix_ns)) {
      nearest = &rate;
    }
  }
  const bool gyro =
      nearest != nullptr && std::fabs(SecondsFrom(epoch_unix_ns, nearest->utc_unix_ns)) <= config_.max_rate_age_s;
  if (gyro) {
    fit.gyro_ = true;
    // Every sample within a second of the epoch (more than any skew, validated <= 1 s).
    for (const AngularRateSample& rate : rates_) {
      if (std::fabs(SecondsFrom(epoch_unix_ns, rate.utc_unix_ns)) <= 1.0 + config_.max_rate_age_s) fit.rates_.push_back(rate);
    }
    fit.source_ = "gyro";
  }
  // 2. The history (with a gyro: for the exposure's mean attitude only): samples in [epoch - window, epoch] (1 us of slack for rounding).
  std::vector<const AttitudeSample*> used;
  for (const AttitudeSample& sample : samples_) {
    const double tau = SecondsFrom(epoch_unix_ns, sample.utc_unix_ns);
    if (tau <= 1e-6 && tau >= -config_.window_s) used.push_back(&sample);
  }
  std::vector<std::int64_t> times;
  std::vector<std::uint32_t> sources;
  for (const AttitudeSample* sample : used) {
    if (times.empty() || times.back() != sample->utc_unix_ns) times.push_back(sample->utc_unix_ns);
    if (std::find(sources.begin(), sources.end(), sample->source) == sources.end()) sources.push_back(sample->source);
  }
  const int n_sources = static_cast<int>(sources.size());
  // A constant per source and `degree` shared terms need that many distinct epochs.
  const int degree = std::min<int>(config_.polynomial_degree, static_cast<int>(times.size()) - n_sources);
  if (degree < 1) {
    if (gyro) return fit;
    if (why != nullptr) {
      *why = "no angular rate: " + std::to_string(times.size()) + " attitude epoch(s) in the last " +
             FormatSignificant(config_.window_s, 3) + " s and no rate input";
    }
    return std::nullopt;
  }
  const int n = 3 * (n_sources + degree);
  const int shared = 3 * n_sources;  // first the constants, then c_1..c_degree
  const AttitudeSample& anchor = *used.back();
  const Mat3 R_anchor = anchor.R_dp_from_deck;
  // Fixed-capacity storage (8 sources + 3 terms, 3 axes each): no allocation per epoch.
  using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 33, 33>;
  using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 33, 1>;
  using Rows3 = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 33>;
  assert(n <= 33);
  Square normal = Square::Zero(n, n);
  Column rhs = Column::Zero(n);
  Rows3 A = Rows3::Zero(3, n);
  for (const AttitudeSample* sample : used) {
    const double tau = SecondsFrom(epoch_unix_ns, sample->utc_unix_ns);
    A.setZero();
    const auto source = std::find(sources.begin(), sources.end(), sample->source) - sources.begin();
    A.block<3, 3>(0, 3 * static_cast<int>(source)) = Mat3::Identity();
    double power = tau;
    for (int p = 1; p <= degree; ++p) {
      A.block<3, 3>(0, shared + 3 * (p - 1)) = power * Mat3::Identity();
      power *= tau;
    }
    const Vec3 y = LogRotation(R_anchor.transpose() * sample->R_dp_from_deck);
    normal.noalias() += A.transpose() * sample->information_deck * A;
    rhs.noalias() += A.transpose() * sample->information_deck * y;
  }
  const Eigen::LDLT<Square> ldlt(normal);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0.0) {
    if (gyro) return fit;
    if (why != nullptr) *why = "no angular rate: the attitude history does not determine the motion";
    return std::nullopt;
  }
  const Column c = ldlt.solve(rhs);
  const Square covariance = ldlt.solve(Square::Identity(n, n));
  fit.degree_ = degree;
  fit.R_anchor_ = R_anchor;
  const auto anchor_source = std::find(sources.begin(), sources.end(), anchor.source) - sources.begin();
  fit.constant_ = c.segment<3>(3 * static_cast<int>(anchor_source));
  for (int p = 1; p <= degree; ++p) fit.coefficients_.col(p - 1) = c.segment<3>(shared + 3 * (p - 1));
  fit.coefficient_covariance_.topLeftCorner(3 * degree, 3 * degree) = covariance.bottomRightCorner(3 * degree, 3 * degree);
  if (!gyro) fit.source_ = "history, " + std::to_string(used.size()) + " samples, degree " + std::to_string(degree);
  return fit;
}

}  // namespace astrodeck
