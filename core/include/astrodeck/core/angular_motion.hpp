// The ship's rotation over the few tens of milliseconds between two heads' exposures, for
// fusion's time alignment (fusion.hpp).
//
// FRAMES: as in frames.hpp. The ship attitude is R_dp_from_deck(t); the body rate omega_deck
// (rad/s, deck axes) is defined by dR_dp_from_deck/dt = R_dp_from_deck [omega_deck]x.
//
// WHAT IS RETURNED. For two times `from` and `to`, the deck's rotation between them,
//   R_deckto_from_deckfrom = R_dp_from_deck(to)^T R_dp_from_deck(from),
// so a vector fixed in the deck at `from` has the components R_deckto_from_deckfrom b in the
// deck at `to`. A head's stars taken at `from`, b_deck = R_deck_from_sensor w_sensor, are
// brought to the epoch `to` by it. Its error is a small rotation of those vectors, with the
// covariance covariance_deck (rad^2, deck axes).
//
// TWO SOURCES.
//   1. An angular-rate input (gyro or INS), when a sample is at most max_rate_age_s from the
//      epoch: the rate integrated from `from` to `to` (piecewise linear between the samples,
//      held constant beyond the first and last), R = the ordered product of exp([omega dt]x);
//      its covariance sum_i w_i^2 C_i, w_i the time each sample's noise is integrated over
//      (white noise per sample).
//   2. Otherwise the recent attitude samples (single-head ship attitudes of every head, each
//      with its information matrix in deck axes, singular-ish about that head's boresight):
//      R_dp_from_deck(t) = R_anchor exp([phi(t - epoch)]x) with phi a polynomial of degree
//      polynomial_degree per axis, fitted by weighted least squares over window_s before the
//      epoch (information-weighted, so each head counts on the axes it measures). Each source
//      (head) has its own constant term: a head's calibration error, or a head that has moved
//      in its mount, offsets all its samples, and must not be read as motion between the
//      alternating samples of two heads. Only the shared terms move a frame in time. The
//      covariance is that of phi(from) - phi(to) from the fit's parameter covariance; it does
//      not include the model's bias (a cubic ship motion seen by a quadratic, for example):
//      docs/fusion.md gives the budget.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "astrodeck/core/config.hpp"
#include "astrodeck/core/frames.hpp"

namespace astrodeck {

// One attitude sample: a single head's (or any) ship attitude at one time.
struct AttitudeSample {
  std::uint32_t source = 0;  // e.g. the head's id: its own constant offset in the fit
  std::int64_t utc_unix_ns = 0;
  Mat3 R_dp_from_deck = Mat3::Identity();
  // 1/rad^2, of the small rotation d in deck axes (R_true = R exp([d]x)); may be weak on an
  // axis (a head's boresight), must be symmetric positive semi-definite.
  Mat3 information_deck = Mat3::Zero();
};

// One angular-rate measurement (gyro, INS).
struct AngularRateSample {
  std::int64_t utc_unix_ns = 0;
  Vec3 omega_deck = Vec3::Zero();          // rad/s, deck axes
  Mat3 covariance_deck = Mat3::Zero();     // rad^2/s^2
};

struct DeckMotion {
  Mat3 R_deckto_from_deckfrom = Mat3::Identity();
  Mat3 covariance_deck = Mat3::Zero();  // rad^2
};

// A fitted motion around one epoch (see the header comment).
class MotionFit {
 public:
  // The rotation from `from_unix_ns` to `to_unix_ns`; exact identity when they are equal.
  DeckMotion Between(std::int64_t from_unix_ns, std::int64_t to_unix_ns) const;
  const std::string& source() const { return source_; }  // "gyro" or "history, N samples"
  // The rate at the epoch, rad/s, deck axes (constant for the gyro).
  Vec3 OmegaDeck() const;
  // A frame's stars give the attitude averaged over its exposure, not the one at its
  // mid-exposure: with an angular acceleration alpha they differ by alpha T^2 / 24 (0.6" at
  // 1.6 deg/s^2 and 50 ms). Returns d, deck axes, with R_mean = R(mid) exp([d]x): the mean of
  // phi over the exposure minus phi(mid) (3-point Gauss, exact for the cubic), from the
  // history fit (also when a gyro gives the rate). Zero without a fit of degree 2 or more, and
  // for exposure_s = 0.
  Vec3 ExposureMeanOffset(std::int64_t mid_unix_ns, double exposure_s) const;

 private:
  friend class AngularMotionModel;
  std::int64_t epoch_unix_ns_ = 0;
  std::string source_;
  DeckMotion Integrate(std::int64_t a_unix_ns, std::int64_t b_unix_ns) const;  // a < b: R_deckb_from_decka^T
  // Gyro: the rate samples around the epoch.
  bool gyro_ = false;
  std::vector<AngularRateSample> rates_;
  // History (also kept with a gyro, for the exposure offset): R(t) = R_anchor exp(c_0 + phi(tau)), phi = sum_{p>=1} c_p tau^p (tau in s from
  // the epoch), c_0 the anchor source's constant.
  int degree_ = 0;
  Mat3 R_anchor_ = Mat3::Identity();
  Vec3 constant_ = Vec3::Zero();
  Eigen::Matrix<double, 3, 3> coefficients_ = Eigen::Matrix<double, 3, 3>::Zero();  // c_1..c_3
  Eigen::Matrix<double, 9, 9> coefficient_covariance_ = Eigen::Matrix<double, 9, 9>::Zero();
};

// Keeps the recent samples and rates and fits them on request. Samples may come in any order;
// those older than window_s (plus a margin) before the newest are dropped.
class AngularMotionModel {
 public:
  explicit AngularMotionModel(const MotionModelConfig& config = {});

  void AddSample(const AttitudeSample& sample);
  void AddRate(const AngularRateSample& rate);
  void Clear();

  // The motion around `epoch`: the gyro when a rate is close enough, else the history fit over
  // the window before (and at) the epoch. nullopt, with `why`, when neither is possible (too
  // few samples for even a constant rate).
  std::optional<MotionFit> Fit(std::int64_t epoch_unix_ns, std::string* why = nullptr) const;

  std::size_t samples() const { return samples_.size(); }

 private:
  MotionModelConfig config_;
  std::deque<AttitudeSample> samples_;  // time order
  std::deque<AngularRateSample> rates_;  // time order
};

}  // namespace astrodeck
