// One sensor's frames in time order, and what a sensor estimate says about the ship.
//
// SensorRun is the one per-frame path used by every caller (astrodeck solve and calibrate,
// the sensor service, the benchmarks):
//   1. predict: the tracker's extrapolation of the last solutions (AttitudeTracker), or,
//      when there is none recent, the fallback prior R_dp_from_deck * R_deck_from_sensor
//      from a known ship attitude (the dock reference) and the installation;
//   2. the pipeline (pipeline.hpp) with that prior: tracking, else lost-in-space;
//   3. the exposure-mean correction: a frame's stars give the attitude averaged over the
//      exposure, R_mean = R_mid exp([d]x), d = alpha T^2 / 24 for an angular acceleration
//      alpha (0.6" at 1.6 deg/s^2 and 50 ms at sea). The solved frames of the last
//      tracking.exposure_correction_window_s (their exposure means, weighted by their
//      covariances) are fitted by a cubic per axis (angular_motion.hpp, the fit fusion uses
//      for its heads), and with at least kMinCorrectionSamples of them the reported attitude
//      is R_mid = R_mean exp(-[d]x) (FrameSolution::exposure_mean_offset_rad). Its noise is
//      far below the frame's sigma (a cubic over 10 frames) and not added to the covariance;
//      in dock, with no motion, d is noise of ~0.01";
//   4. update the tracker with the solution when the frame solved.
//
// DeckAttitudeFromSensor turns one sensor estimate and that sensor's calibration into the
// ship attitude R_dp_from_deck with its covariance in deck axes (paper eq. 16).
//
// FRAMES: as in frames.hpp. R_dp_from_sensor maps sensor components to DP components.
#pragma once

#include <optional>

#include <opencv2/core.hpp>

#include "astrodeck/core/angular_motion.hpp"
#include "astrodeck/core/attitude.hpp"
#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/time.hpp"

namespace astrodeck {

class SensorRun {
 public:
  // `pipeline` must outlive the run. `R_deck_from_sensor` is the installation used for the
  // fallback prior: the design one, or a calibration (SetInstallation). `tracking` false:
  // every frame is identified lost-in-space (no prior at all).
  SensorRun(SensorPipeline& pipeline, const Mat3& R_deck_from_sensor, bool tracking = true);

  // The ship attitude (e.g. the dock reference) that gives the fallback prior; nullopt: none.
  void SetShipAttitude(const std::optional<Mat3>& R_dp_from_deck);
  void SetInstallation(const Mat3& R_deck_from_sensor);

  // The prior the next frame at `utc` would get (nullopt: lost-in-space).
  std::optional<Mat3> Prior(const UtcTime& utc) const;

  // One frame; frames must come in time order (conditions.utc is the mid-exposure).
  FrameSolution Process(const cv::Mat& image, const FrameConditions& conditions);

  // Forgets the tracked solutions (keeps the fallback prior).
  void Reset();

  SensorPipeline& pipeline() { return pipeline_; }

 private:
  void UpdateFallback();
  void CorrectToMidExposure(const FrameConditions& conditions, FrameSolution* solution);

  SensorPipeline& pipeline_;
  AttitudeTracker tracker_;
  AngularMotionModel motion_;  // the recent exposure-mean attitudes (sensor as the body)
  bool tracking_ = true;
  Mat3 R_deck_from_sensor_ = Mat3::Identity();
  std::optional<Mat3> R_dp_from_deck_;
};

// R_dp_from_deck of a single-sensor ship attitude: the sensor attitude with the installation,
// R_dp_from_deck = R_dp_from_sensor * R_deck_from_sensor^T (paper eq. 16), re-orthonormalised.
Mat3 DpFromDeckViaSensor(const Mat3& R_dp_from_sensor, const Mat3& R_deck_from_sensor);

// A ship attitude from one sensor, with its uncertainty.
struct DeckAttitudeEstimate {
  Mat3 R_dp_from_deck = Mat3::Identity();
  // rad^2, of the small rotation e in deck axes: R_dp_from_deck_true = R_dp_from_deck_est *
  // exp([e]x). With the sensor errors d_s (attitude.hpp) and d_c (calibration.hpp), both in
  // sensor axes, e = R_deck_from_sensor (d_s - d_c), so
  //   covariance_deck = R_deck_from_sensor (P_attitude + P_calibration) R_deck_from_sensor^T
  // (the two are independent: stars of different nights). Large about the sensor's boresight.
  Mat3 covariance_deck = Mat3::Zero();
};

// `sensor` is R_dp_from_sensor with its covariance (an AttitudeEstimate whose reference
// frame is DP, as the pipeline's); `calibration` that sensor's installation.
DeckAttitudeEstimate DeckAttitudeFromSensor(const AttitudeEstimate& sensor, const InstallationCalibration& calibration);

}  // namespace astrodeck
