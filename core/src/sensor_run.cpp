#include "astrodeck/core/sensor_run.hpp"

namespace astrodeck {

SensorRun::SensorRun(SensorPipeline& pipeline, const Mat3& R_deck_from_sensor, bool tracking)
    : pipeline_(pipeline),
      tracker_(pipeline.config().tracking),
      tracking_(tracking),
      R_deck_from_sensor_(R_deck_from_sensor) {}

void SensorRun::SetShipAttitude(const std::optional<Mat3>& R_dp_from_deck) {
  R_dp_from_deck_ = R_dp_from_deck;
  UpdateFallback();
}

void SensorRun::SetInstallation(const Mat3& R_deck_from_sensor) {
  R_deck_from_sensor_ = R_deck_from_sensor;
  UpdateFallback();
}

void SensorRun::UpdateFallback() {
  tracker_.SetFallbackPrior(R_dp_from_deck_ ? std::optional<Mat3>(*R_dp_from_deck_ * R_deck_from_sensor_)
                                            : std::nullopt);
}

std::optional<Mat3> SensorRun::Prior(const UtcTime& utc) const {
  if (!tracking_) return std::nullopt;
  return tracker_.Predict(utc);
}

FrameSolution SensorRun::Process(const cv::Mat& image, const FrameConditions& conditions) {
  FrameSolution solution = pipeline_.Process(image, conditions, Prior(conditions.utc));
  if (const auto R_dp_from_sensor = solution.R_dp_from_sensor()) tracker_.Update(conditions.utc, *R_dp_from_sensor);
  return solution;
}

void SensorRun::Reset() { tracker_.Reset(); }

Mat3 DpFromDeckViaSensor(const Mat3& R_dp_from_sensor, const Mat3& R_deck_from_sensor) {
  return NearestRotation(R_dp_from_sensor * R_deck_from_sensor.transpose());
}

DeckAttitudeEstimate DeckAttitudeFromSensor(const AttitudeEstimate& sensor, const InstallationCalibration& calibration) {
  const Mat3& R_deck_from_sensor = calibration.R_deck_from_sensor;
  DeckAttitudeEstimate deck;
  deck.R_dp_from_deck = DpFromDeckViaSensor(sensor.R_ref_from_sensor, R_deck_from_sensor);
  deck.covariance_deck =
      R_deck_from_sensor * (sensor.covariance_sensor + calibration.covariance_sensor) * R_deck_from_sensor.transpose();
  return deck;
}

}  // namespace astrodeck
