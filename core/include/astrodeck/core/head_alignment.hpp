// Head-alignment monitor: hull flexure seen as the heads turning against each other after the
// dock calibration. Needs no outside truth: the ship attitude cancels.
//
// PER EPOCH, for each pair (i, j) of heads in configuration order, from the two heads' own
// ship attitudes D_i, D_j at the epoch (each from its stars alone, time-aligned; fusion.hpp
// SolveHead) and their calibrations R_i, R_j:
//   calibrated relative rotation  M_cal  = R_i^T R_j
//   measured                      M_meas = R_dp_from_sensor_i^T R_dp_from_sensor_j
//                                        = R_i^T D_i^T D_j R_j
//   misalignment (sensor-j axes)  delta  = log(M_cal^T M_meas) = R_j^T log(D_i^T D_j)
// with the covariance R_j^T (S_i + S_j) R_j, S = the head's star and time-alignment part
// (not its calibration: that is a constant, and is what delta is measured against).
//
// MODEL: a windowed, information-weighted mean of delta over the last window_s seconds,
//   mean = (sum W)^-1 sum W delta,  W = the inverse of each epoch's covariance,
// whose covariance is (sum W)^-1 plus the two calibrations' covariances (which do not average
// down). This treats epochs as independent: frame errors correlated over seconds (the heads
// moving in their mounts) make the sigma optimistic by sqrt(correlation time / frame period).
// ALARM: at least min_epochs in the window, the mean's angle above alarm_arcsec, and the mean
// significant (chi-square against zero above 16.27, p = 0.001 with 3 degrees of freedom).
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/fusion.hpp"

namespace astrodeck {

struct HeadPairAlignment {
  SensorId first = SensorId::kA1;
  SensorId second = SensorId::kA2;
  std::int64_t updated_unix_ns = 0;  // last epoch that measured the pair (0: never)
  int epochs = 0;                    // in the window
  Vec3 latest_rad = Vec3::Zero();    // this epoch's delta, sensor axes of `second`
  Vec3 mean_rad = Vec3::Zero();      // windowed mean, sensor axes of `second` (roll, y, z)
  Mat3 covariance = Mat3::Zero();    // of the mean, rad^2
  Vec3 sigma_rad = Vec3::Zero();     // sqrt of its diagonal
  double angle_arcsec = 0.0;         // |mean|
  double chi2 = 0.0;                 // mean^T covariance^-1 mean
  bool alarm = false;
  std::string reason;                // "ok", "alarm: ...", "waiting: 3 of 10 epochs"
};

// One head at one epoch for the monitor.
struct AlignedHead {
  SensorId head = SensorId::kA1;
  const HeadSolution* solution = nullptr;               // time-aligned to the epoch
  const InstallationCalibration* calibration = nullptr;
};

class HeadAlignmentMonitor {
 public:
  // `heads` in configuration order; every pair (i < j) is monitored.
  HeadAlignmentMonitor(const AlignmentMonitorConfig& config, const std::vector<SensorId>& heads);

  // The heads measured at this epoch (any subset); pairs with both present are updated.
  void Add(std::int64_t epoch_unix_ns, const std::vector<AlignedHead>& heads);
  const std::vector<HeadPairAlignment>& pairs() const { return pairs_; }
  bool AnyAlarm() const;

 private:
  struct Entry {
    std::int64_t utc_unix_ns = 0;
    Mat3 weight = Mat3::Zero();
    Vec3 weighted_delta = Vec3::Zero();
  };
  void Update(std::size_t pair, std::int64_t epoch_unix_ns, const AlignedHead& first, const AlignedHead& second);

  AlignmentMonitorConfig config_;
  std::vector<HeadPairAlignment> pairs_;
  std::vector<std::deque<Entry>> windows_;
};

}  // namespace astrodeck
