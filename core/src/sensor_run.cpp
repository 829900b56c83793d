#include "astrodeck/core/sensor_run.hpp"

namespace astrodeck {

namespace {

// Fewer solved frames in the window than this: no correction (a cubic through 4 noisy
// attitudes would add more noise than it removes).
constexpr std::size_t kMinCorrectionSamples = 6;

MotionModelConfig ExposureMotionConfig(const TrackingConfig& tracking) {
  MotionModelConfig config;
  config.window_s = tracking.exposure_correction_window_s;
  config.polynomial_degree = 3;
  return config;
}

}  // namespace

SensorRun::SensorRun(SensorPipeline& pipeline, const Mat3& R_deck_from_sensor, bool tracking)
    : pipeline_(pipeline),
      tracker_(pipeline.config().tracking),
      motion_(ExposureMotionConfig(pipeline.config().tracking)),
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
  if (solution.ok() && pipeline_.config().tracking.exposure_correction) CorrectToMidExposure(conditions, &solution);
  if (const auto R_dp_from_sensor = solution.R_dp_from_sensor()) tracker_.Update(conditions.utc, *R_dp_from_sensor);
  return solution;
}

void SensorRun::CorrectToMidExposure(const FrameConditions& conditions, FrameSolution* solution) {
  AttitudeEstimate& estimate = *solution->attitude.estimate;
  const std::int64_t mid_unix_ns = UnixNsFromUtc(conditions.utc);
  // The model's "deck" is the sensor here: R_dp_from_sensor and its information in sensor axes.
  AttitudeSample sample;
  sample.utc_unix_ns = mid_unix_ns;
  sample.R_dp_from_deck = estimate.R_ref_from_sensor;
  sample.information_deck = estimate.covariance_sensor.inverse();
  if (!sample.information_deck.allFinite()) return;
  motion_.AddSample(sample);
  if (conditions.exposure_s <= 0.0 || motion_.samples() < kMinCorrectionSamples) return;
  const std::optional<MotionFit> fit = motion_.Fit(mid_unix_ns);
  if (!fit) return;
  const Vec3 d = fit->ExposureMeanOffset(mid_unix_ns, conditions.exposure_s);
  if (!d.allFinite()) return;
  solution->exposure_mean_offset_rad = d;
  const Mat3 R_dp_from_sensor_mid = NearestRotation(estimate.R_ref_from_sensor * ExpRotation(-d));
  estimate.R_ref_from_sensor = R_dp_from_sensor_mid;
  estimate.R_sensor_from_ref = R_dp_from_sensor_mid.transpose();
  estimate.q_ref_from_sensor = Quat(R_dp_from_sensor_mid);
  if (estimate.q_ref_from_sensor.w() < 0.0) estimate.q_ref_from_sensor.coeffs() *= -1.0;
}

void SensorRun::Reset() {
  tracker_.Reset();
  motion_.Clear();
}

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
