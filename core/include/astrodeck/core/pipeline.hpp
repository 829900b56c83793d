// One star-sensor frame from pixels to the sensor attitude relative to DP.
//
//   image --extraction--> detections (pixels)
//         --identification--> catalog stars: tracking around a predicted attitude when there
//                              is one, else (or when tracking finds too few) lost-in-space
//         --reference vectors--> per identified star: w_sensor (camera model, eq. 4) and
//                              v_dp, the refraction-corrected apparent direction in DP at the
//                              frame's mid-exposure, for the frame's site and weather
//         --attitude--> QUEST with outlier rejection and Shuster covariance:
//                              R_dp_from_sensor, w_sensor ~= R_sensor_from_dp * v_dp.
//
// FRAMES: as in frames.hpp. DP is the local North-Up-East frame at the frame's site; the
// attitude R_dp_from_sensor maps sensor components to DP components.
//
// TRACKING. A prior R_dp_from_sensor (AttitudeTracker: the last solutions extrapolated at
// their angular rate, or the design installation combined with a ship attitude) predicts
// where the navigation stars fall in the image:
//   1. tracking stars (the navigation-star rules down to magnitude_limit + extra_magnitudes)
//      within the half-diagonal (+ margin) of the predicted boresight,
//      found in ICRS with SkyFrame::CoarseIcrsFromDp, are observed (apparent place +
//      refraction) and projected with the prior;
//   2. coarse: mutual nearest neighbours between predicted stars and detections within
//      coarse_gate_px; their median pixel offset is the prior's error in the image plane;
//   3. fine: predictions shifted by that offset are matched within fine_gate_arcsec, QUEST;
//      the predictions are made again with that attitude and matched within the fine gate.
// At least min_tracked_stars fine matches (and an attitude that passes) make a tracking
// solution; otherwise the frame falls back to lost-in-space (FrameSolution::fell_back).
//
// WINDOWS. With a prior and tracking.windowed, the frame is not searched whole: the tracking
// stars predicted in step 1 (all of them, including those up to coarse_gate_px outside the
// image, which are about to enter it) each get a square window of half-size
//   window_margin_px + 0.75 * (the previous frame's median trail, px) + the extractor's margin,
// and only those are extracted (StarExtractor::ExtractWindows: the same steps as a whole
// frame). The margin covers the prior's error in the image (at 10 Hz a few px) and the trail
// growing between frames. Every full_frame_every-th frame with a prior is extracted whole, so
// that stars the prior does not predict (a wrong prior, a bright new object) are found, and
// the hot-pixel learner sees whole frames only. Windows are used only right after a solved
// frame, and not when the prior's coarse offset (step 2) exceeds half window_margin_px. A
// windowed frame that does not make a
// tracking solution is extracted again whole and goes the usual way (tracking, then
// lost-in-space): FrameSolution::window_fallback. A star entering the field is predicted, and
// windowed, from the frame its prediction is within coarse_gate_px of the image.
//
// WEIGHTS. Each star's 1-sigma per-axis direction error (the Shuster measurement model):
//   sigma_px  = sqrt((centroid_scale * size_px / snr)^2 + centroid_floor_px^2)
//   sigma_rad = sqrt((sigma_px * plate scale)^2 + systematic_arcsec^2)
// size_px is the spot's major-axis sigma (at least the PSF's): a compact star's centroid
// error is ~sqrt(2) psf_sigma / snr (Cramer-Rao, docs/extraction.md); along a motion-blur
// streak it grows with the streak's length, and the weight must follow or a few long
// streaks dominate the solution. A streak fitted by the extractor uses at least
// streak_fit_scale times its fit's along-trail sigma. systematic_arcsec is the floor of
// what the centroid SNR does not know: seeing and residual refraction.
// A trail (a streak fit, or an elongated spot) is anisotropic (attitude.hpp): the formula
// above with the major axis is its sigma along the trail (sigma_along_rad, direction
// along_sensor from the spot's major-axis angle), and with the minor axis (at least the
// PSF's) its sigma across (sigma_rad). Across a trail the centroid error is ~1.4 psf_sigma /
// snr as for a compact spot (the whole flux locates the line); along it, it grows with the
// length. At sea every trail of a frame runs the same way, so one isotropic sigma per star
// put the along-trail error on the wrong attitude axis.
//
// THE FRAME'S OWN RESIDUALS. The model above is a prior: seeing, scintillation or a worse
// focus than assumed show up as star residuals larger than the sigmas. With
// noise.residual_scaling, after the first solve the variance factor
//   F = (prior_dof + chi2) / (prior_dof + 2 N - 3),  chi2 = sum over the used stars of
//   |w_i - R v_i|^2 / sigma_i^2 (attitude.hpp ChiSquarePerDof)
// scales every star's sigma by sqrt(F) and the attitude is solved again with them (so the
// outlier test judges residuals against the honest sigmas). For a trail with F > 1 only the
// isotropic part of its variance scales (sigma^2 -> F sigma^2 across and along, the
// along-trail excess of the trail model kept: seeing adds to both axes alike), and F solves
// F = (prior_dof + F chi2(F)) / (prior_dof + 2 N - 3) by iteration. The factor of that second solve
// scales its covariance once more. prior_dof (default 8) is how many degrees of freedom the
// noise model is worth: with few stars F stays near 1, with many it follows the data.
// FrameSolution::variance_factor is the product. The covariance is Shuster's,
// P = [sum sigma_i^-2 (I - w_i w_i^T)]^-1 with those sigmas, in sensor axes;
// sigma_cross_arcsec = sqrt((P_yy + P_zz) / 2) (the RMS of the two cross-boresight axes) and
// sigma_roll_arcsec = sqrt(P_xx) (about the boresight).
//
// What no frame can see: a rotation common to all its stars (the sensor moving in its mount,
// image motion) is absorbed by the attitude. It is part of the sensor's actual attitude,
// which is what the frame estimates; for the installation it is an error, which dock
// calibration models (calibration.hpp).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "astrodeck/core/apparent_place.hpp"
#include "astrodeck/core/attitude.hpp"
#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/catalog.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/extraction.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/identification.hpp"
#include "astrodeck/core/time.hpp"

namespace astrodeck {

struct TrackingConfig {
  bool enabled = true;
  // Pixel radius of the coarse match around the prior's prediction.
  double coarse_gate_px = 25.0;
  // Radius of the fine match after the coarse offset is removed, arcsec.
  double fine_gate_arcsec = 60.0;
  // Fewer fine matches than this: fall back to lost-in-space. >= 3.
  int min_tracked_stars = 5;
  // Tracking matches stars down to the sensor's magnitude_limit plus this (the prior makes
  // fainter stars safe to match; blended ones are left out as for identification), mag.
  double extra_magnitudes = 1.0;
  // AttitudeTracker: a prior from solutions older than this is not used, s.
  double max_prior_age_s = 2.0;
  // AttitudeTracker: solutions further apart than this give no angular rate, s.
  double max_rate_baseline_s = 1.0;
  // Windowed extraction with a prior (WINDOWS above).
  bool windowed = true;
  double window_margin_px = 8.0;  // (0, 200]
  int full_frame_every = 10;       // [1, 10000]; 1: every frame whole
  // SensorRun (sensor_run.hpp): bring the exposure-mean attitude the stars give to the
  // mid-exposure, with the angular acceleration of a cubic fitted over this window of the
  // recent solutions.
  bool exposure_correction = true;
  double exposure_correction_window_s = 1.0;  // (0, 60] s
  ConfigIssues Validate() const;
};

struct StarNoiseModel {
  double centroid_scale = 1.5;
  // Streaks fitted by the extractor (CentroidMethod::kStreakFit): at least this many times
  // the fit's own along-trail sigma (measured 1.4-1.9 times too small on simulated streaks).
  double streak_fit_scale = 1.7;
  double centroid_floor_px = 0.01;
  double systematic_arcsec = 1.0;
  // Scale the sigmas by the frame's own chi-square per degree of freedom (WEIGHTS above).
  bool residual_scaling = true;
  double residual_prior_dof = 8.0;
  ConfigIssues Validate() const;
};

// Motion blur: every star of a frame is smeared by the same rotation, so its trails have about
// the same length. When the frame's fitted trails are long, a matched detection that is not a
// fitted trail of about their median length is a fragment of a broken-up faint streak (its
// centroid is pixels off the trail's centre) and is left out of the attitude.
struct StreakCheckConfig {
  bool enabled = true;
  // Applied when the median of the frame's fitted trails (CentroidMethod::kStreakFit, >= 3 of
  // them among all detections) is at least this long, px.
  double min_median_length_px = 4.0;
  // Detections shorter than this fraction of the median are fragments.
  double min_length_fraction = 0.6;
  ConfigIssues Validate() const;
};

// Everything the pipeline needs besides the sensor's own SensorConfig. Parsed from the
// `pipeline:` section of the sensor's YAML (docs/configuration.md).
struct PipelineConfig {
  ExtractionConfig extraction;
  // Known hot pixels (x = column, y = row), masked in every frame.
  std::vector<cv::Point> hot_pixels;
  // Learn further hot pixels over successive frames (HotPixelLearner).
  bool learn_hot_pixels = true;
  HotPixelLearnerConfig hot_pixel_learner;
  IdentificationConfig identification;
  TrackingConfig tracking;
  AttitudeConfig attitude;
  StarNoiseModel noise;
  StreakCheckConfig streak_check;
  ConfigIssues Validate() const;
};

// Validation of IdentificationConfig (kept here: identification.hpp has no config checks).
ConfigIssues ValidateIdentificationConfig(const IdentificationConfig& config);

// Where and when a frame was taken.
struct FrameConditions {
  UtcTime utc;  // mid-exposure
  SiteConfig site;
  WeatherConfig weather;
  EarthOrientationConfig earth_orientation;
  double exposure_s = 0.0;  // s; 0: unknown (SensorRun then makes no exposure-mean correction)
};

enum class FrameStatus {
  kOk,
  kBadImage,            // extraction refused the image: empty, wrong type or size, saturated
  kBadConditions,       // time, site or weather unusable for the apparent place
  kTooFewStars,         // fewer detections (or identified stars) than needed
  kNoMatch,             // lost-in-space found no verified match
  kAmbiguous,           // lost-in-space found several different matches
  kDegenerateGeometry,  // identified stars (nearly) collinear
  kNoConvergence,       // QUEST did not converge
  kHighResidual,        // a star stays above the outlier limit: not trusted
};
// Short snake_case names, as in the solve CSV: ok, bad_image, bad_conditions, too_few_stars,
// no_match, ambiguous, degenerate_geometry, no_convergence, high_residual.
const char* FrameStatusName(FrameStatus status);

enum class IdentificationMode { kNone, kLostInSpace, kTracking };
// none, lis, track
const char* IdentificationModeName(IdentificationMode mode);

// One identified star with its two unit vectors.
struct ObservedStar {
  std::size_t detection_index = 0;  // into FrameSolution::extraction.stars
  std::uint32_t hip = 0;
  std::size_t catalog_index = 0;
  PixelCoord centroid;
  Vec3 w_sensor = Vec3::UnitX();  // observation, sensor frame
  Vec3 v_dp = Vec3::UnitX();      // refraction-corrected apparent direction, DP
  double observed_elevation_rad = 0.0;
  double refraction_rad = 0.0;
  double sigma_rad = 0.0;          // per-axis 1 sigma; for a trail, across it (WEIGHTS above)
  // A trail's direction (unit, sensor axes, perpendicular to w_sensor) and its sigma along
  // it (attitude.hpp ANISOTROPIC STARS); zero for a compact star.
  Vec3 along_sensor = Vec3::Zero();
  double sigma_along_rad = 0.0;
  double snr = 0.0;
  double v_mag = 0.0;
  double residual_arcsec = 0.0;    // with the final attitude
  bool rejected = false;           // by the attitude's outlier rejection
  // The attitude solver's view of this star (v_ref = v_dp).
  AttitudeStar ToAttitudeStar() const { return {hip, w_sensor, v_dp, sigma_rad, along_sensor, sigma_along_rad}; }
};

struct FrameSolution {
  FrameStatus status = FrameStatus::kBadImage;
  std::string reason;  // human-readable, also for kOk ("ok")
  IdentificationMode mode = IdentificationMode::kNone;
  bool had_prior = false;
  bool fell_back = false;  // a prior was given but tracking did not hold
  ExtractionResult extraction;
  std::vector<ObservedStar> stars;  // identified, in the attitude input
  int detected = 0;
  int identified = 0;   // stars.size()
  int used = 0;         // not rejected by the attitude solution
  int tracking_matches = 0;  // fine matches of the tracking attempt (diagnostic)
  double tracking_offset_px = 0.0;  // the prior's coarse image-plane error (TRACKING step 2), px
  int fragments_dropped = 0;  // by StreakCheckConfig
  bool windowed = false;         // extracted in windows only (WINDOWS); extraction.windows says how many
  bool window_fallback = false;  // windows were tried and did not hold: extracted whole again
  double variance_factor = 1.0;  // F applied to the noise model's star variances (WEIGHTS)
  double median_trail_px = 0.0;  // median fitted trail length of the detections, 0 if < 3
  // SensorRun's exposure-mean correction d, sensor axes, rad: the stars gave
  // R_mean = R_mid exp([d]x), and the attitude reported is R_mid (sensor_run.hpp).
  Vec3 exposure_mean_offset_rad = Vec3::Zero();
  std::optional<IdentificationResult> lost_in_space;  // when it ran
  AttitudeResult attitude;
  double extraction_ms = 0.0;
  double identification_ms = 0.0;  // tracking and/or lost-in-space, incl. reference vectors
  double attitude_ms = 0.0;
  bool ok() const { return status == FrameStatus::kOk; }
  // The estimate when ok().
  std::optional<Mat3> R_dp_from_sensor() const;
};

// Stateless apart from its work buffers and the hot-pixel learner: frames in any order
// (the learner wants time order). Not thread-safe. `catalog` and `database` (built from
// that catalog) must outlive the pipeline.
class SensorPipeline {
 public:
  // Configs must validate (asserted in debug builds; callers check Validate() first).
  SensorPipeline(const SensorConfig& sensor, const PipelineConfig& config,
                 const StarCatalog& catalog, const IdentificationDatabase& database);

  // `R_dp_from_sensor_prior`: the predicted attitude at this frame, or nullopt (lost-in-space).
  FrameSolution Process(const cv::Mat& image, const FrameConditions& conditions,
                        const std::optional<Mat3>& R_dp_from_sensor_prior);

  const PinholeCamera& camera() const { return camera_; }
  const SensorConfig& sensor() const { return sensor_; }
  const PipelineConfig& config() const { return config_; }
  std::vector<cv::Point> HotPixels() const;

 private:
  struct Candidate;
  using CandidateDetectionPairs = std::vector<std::pair<std::size_t, std::size_t>>;
  // `predicted`: the candidates of step 1 when already made (the windowed path).
  bool Track(const SkyFrame& sky, const Refraction& refraction, const Mat3& R_dp_from_sensor_prior,
             FrameSolution* solution, std::vector<Candidate> predicted = {}) const;
  // One pass over the frame: whole, or (windowed) in windows around the prior's predictions,
  // where nothing but tracking is tried.
  FrameSolution ProcessPass(const cv::Mat& image, const FrameConditions& conditions,
                            const std::optional<Mat3>& R_dp_from_sensor_prior, bool windowed);
  std::vector<cv::Rect> WindowsAround(const std::vector<Candidate>& candidates) const;
  // Tracking steps (TRACKING above): 1. the tracking stars near the prior's boresight,
  // observed and projected with the prior; the mutual nearest (candidate, detection) pairs
  // with the candidates shifted by an offset; 2. the coarse offset (median); 3. the pairs as
  // observed stars; the candidates projected again with a new attitude.
  std::vector<Candidate> PredictTrackingStars(const SkyFrame& sky, const Refraction& refraction,
                                              const Mat3& R_dp_from_sensor_prior) const;
  static CandidateDetectionPairs MutualNearest(const std::vector<Candidate>& candidates,
                                               const std::vector<DetectedStar>& detections, double offset_col,
                                               double offset_row, double gate_px);
  static PixelCoord MedianOffset(const std::vector<Candidate>& candidates, const std::vector<DetectedStar>& detections,
                                 const CandidateDetectionPairs& pairs);
  std::vector<ObservedStar> TrackedStars(const std::vector<Candidate>& candidates,
                                         const std::vector<DetectedStar>& detections,
                                         const CandidateDetectionPairs& pairs) const;
  void ProjectCandidates(const Mat3& R_sensor_from_dp, std::vector<Candidate>* candidates) const;
  bool LostInSpace(const SkyFrame& sky, const Refraction& refraction, FrameSolution* solution) const;
  void DropFragments(FrameSolution* solution) const;
  void SolveAttitude(FrameSolution* solution) const;
  void ScaleByResiduals(AttitudeInput* input, FrameSolution* solution) const;
  ObservedStar MakeStar(const DetectedStar& detection, std::size_t detection_index,
                        std::size_t catalog_index, const ObservedPlace& place) const;

  SensorConfig sensor_;
  PipelineConfig config_;
  const StarCatalog& catalog_;
  const IdentificationDatabase& database_;
  PinholeCamera camera_;
  StarExtractor extractor_;
  HotPixelLearner learner_;
  double plate_scale_rad_per_px_ = 0.0;
  std::vector<IdentificationStar> tracking_stars_;
  // WINDOWS state: frames with a prior since the last whole one; the last trail length.
  int windowed_since_whole_ = 0;
  double last_trail_px_ = 0.0;
  bool last_solved_ = false;  // the last frame processed was solved
};

// Predicts the attitude for the next frame from the accepted solutions: constant angular
// rate (in DP) from the last two when they are at most max_rate_baseline_s apart, else
// the last attitude; nothing once the last is older than max_prior_age_s. A fallback prior
// (design installation with a ship attitude) can be set for when there is none. SensorRun
// (sensor_run.hpp) owns one and is how callers run frames in time order.
class AttitudeTracker {
 public:
  explicit AttitudeTracker(const TrackingConfig& config = TrackingConfig{});
  void Reset();
  void Update(const UtcTime& utc, const Mat3& R_dp_from_sensor);
  // Used when no recent solution exists (e.g. R_dp_from_deck * R_deck_from_sensor_design).
  void SetFallbackPrior(const std::optional<Mat3>& R_dp_from_sensor);
  std::optional<Mat3> Predict(const UtcTime& utc) const;

 private:
  struct Sample {
    UtcTime utc;
    Mat3 R_dp_from_sensor;
  };
  TrackingConfig config_;
  std::optional<Sample> last_;
  std::optional<Sample> previous_;
  std::optional<Mat3> fallback_;
};

}  // namespace astrodeck
