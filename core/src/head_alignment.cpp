#include "astrodeck/core/head_alignment.hpp"

#include <cassert>
#include <cmath>
#include <sstream>

#include "astrodeck/core/format.hpp"

namespace astrodeck {
namespace {

constexpr double kSignificantChi2 = 16.27;  // chi-square, 3 degrees of freedom, p = 0.001

}  // namespace

HeadAlignmentMonitor::HeadAlignmentMonitor(const AlignmentMonitorConfig& config, const std::vector<SensorId>& heads)
    : config_(config) {
  assert(config_.Validate().empty());
  for (std::size_t i = 0; i < heads.size(); ++i) {
    for (std::size_t j = i + 1; j < heads.size(); ++j) {
      HeadPairAlignment pair;
      pair.first = heads[i];
      pair.second = heads[j];
      pair.reason = "waiting: no epoch with both heads";
      pairs_.push_back(pair);
    }
  }
  windows_.resize(pairs_.size());
}

void HeadAlignmentMonitor::Add(std::int64_t epoch_unix_ns, const std::vector<AlignedHead>& heads) {
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    const AlignedHead* first = nullptr;
    const AlignedHead* second = nullptr;
    for (const AlignedHead& head : heads) {
      if (head.head == pairs_[p].first) first = &head;
      if (head.head == pairs_[p].second) second = &head;
    }
    if (first != nullptr && second != nullptr) Update(p, epoch_unix_ns, *first, *second);
  }
}

bool HeadAlignmentMonitor::AnyAlarm() const {
  for (const HeadPairAlignment& pair : pairs_) {
    if (pair.alarm) return true;
  }
  return false;
}

void HeadAlignmentMonitor::Update(std::size_t p, std::int64_t epoch_unix_ns, const AlignedHead& first,
                                  const AlignedHead& second) {
  assert(first.solution != nullptr && second.solution != nullptr && first.calibration != nullptr &&
         second.calibration != nullptr);
  const HeadSolution& a = *first.solution;
  const HeadSolution& b = *second.solution;
  const Mat3& R_deck_from_second = second.calibration->R_deck_from_sensor;
  const Vec3 delta = R_deck_from_second.transpose() * LogRotation(a.R_dp_from_deck.transpose() * b.R_dp_from_deck);
  const Mat3 noise_deck = (a.covariance_deck - a.calibration_covariance_deck) + (b.covariance_deck - b.calibration_covariance_deck);
  const Mat3 noise = R_deck_from_second.transpose() * noise_deck * R_deck_from_second;
  Entry entry;
  entry.utc_unix_ns = epoch_unix_ns;
  entry.weight = noise.ldlt().solve(Mat3::Identity());
  entry.weight = 0.5 * (entry.weight + entry.weight.transpose());
  entry.weighted_delta = entry.weight * delta;
  std::deque<Entry>& window = windows_[p];
  window.push_back(entry);
  const auto window_ns = static_cast<std::int64_t>(config_.window_s * 1e9);
  while (!window.empty() && epoch_unix_ns - window.front().utc_unix_ns > window_ns) window.pop_front();

  Mat3 weight = Mat3::Zero();
  Vec3 weighted = Vec3::Zero();
  for (const Entry& e : window) {
    weight += e.weight;
    weighted += e.weighted_delta;
  }
  HeadPairAlignment& pair = pairs_[p];
  pair.updated_unix_ns = epoch_unix_ns;
  pair.epochs = static_cast<int>(window.size());
  pair.latest_rad = delta;
  const auto solver = weight.ldlt();
  pair.mean_rad = solver.solve(weighted);
  const Mat3 calibration =
      R_deck_from_second.transpose() * (a.calibration_covariance_deck + b.calibration_covariance_deck) * R_deck_from_second;
  pair.covariance = solver.solve(Mat3::Identity()) + calibration;
  pair.sigma_rad = pair.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  pair.angle_arcsec = pair.mean_rad.norm() * kRadToArcsec;
  pair.chi2 = pair.mean_rad.dot(pair.covariance.ldlt().solve(pair.mean_rad));
  std::ostringstream reason;
  if (pair.epochs < config_.min_epochs) {
    pair.alarm = false;
    reason << "waiting: " << pair.epochs << " of " << config_.min_epochs << " epochs";
  } else if (pair.angle_arcsec > config_.alarm_arcsec && pair.chi2 > kSignificantChi2) {
    pair.alarm = true;
    reason << "alarm: " << SensorIdName(pair.second) << " turned " << FormatFixed(pair.angle_arcsec, 1) << "\" against "
           << SensorIdName(pair.first) << " since calibration (limit " << FormatFixed(config_.alarm_arcsec, 1)
           << "\", chi2 " << FormatFixed(pair.chi2, 1) << ")";
  } else {
    pair.alarm = false;
    reason << "ok";
  }
  pair.reason = reason.str();
}

}  // namespace astrodeck
