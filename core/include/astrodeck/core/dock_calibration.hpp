// The dock calibration of one sensor as a session: frames are collected while it is active,
// then one joint solve (calibration.hpp) against the dock reference attitude gives the
// installation calibration. astrodeck calibrate (a frame folder) and astrodeck-sensor (live
// frames, started and stopped by commands) both run their frames through this class.
//
// STATES
//   idle --Start()--> collecting --Add() ... (target reached: Add() returns true)
//   collecting --Finish(reference)--> idle, with an outcome (a calibration or the reason)
//   collecting --Abort()--> idle, frames dropped
// Start() while collecting starts over (the frames so far are dropped). Add() while idle is
// ignored (returns false). Finish() while idle reports kNotCollecting.
//
// THE SESSION'S REFERENCE. A live session (the sensor service) takes the dock reference from
// the ReferenceAttitude topic, which anyone on the domain can write. A session therefore uses
// only the reference it started with (or the first offered, when none was known at Start()):
// OfferReference() with the same one is a no-op; with another (a new reference_id, or
// heading, pitch or roll more than kReferenceToleranceArcsec away) it aborts the session and
// says why. Finish() then solves against that reference, not the latest one.
//
// No I/O here: the caller stores the calibration (io::WriteCalibrationFile) and publishes it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/pipeline.hpp"
#include "astrodeck/core/time.hpp"

namespace astrodeck {

struct DockCalibrationSettings {
  SensorId sensor = SensorId::kA1;
  RefractionModel refraction_model = RefractionModel::kErfa;  // recorded with the calibration
  CalibrationConfig calibration;
  // Add() reports the session complete after this many solved frames; 0: never (the caller
  // finishes, e.g. on CALIBRATION_STOP or at the end of a folder).
  int target_solved_frames = 0;
};

enum class DockCalibrationStatus {
  kOk,
  kNotCollecting,  // Finish() with no session started
  kNoReference,    // no dock reference attitude (theodolite heading, level)
  kSolveFailed,    // CalibrateInstallation failed: see result.status and reason
};
const char* DockCalibrationStatusName(DockCalibrationStatus status);  // ok, not_collecting, ...

struct DockCalibrationOutcome {
  DockCalibrationStatus status = DockCalibrationStatus::kNotCollecting;
  std::string reason;                                // readable, also for kOk
  CalibrationResult result;                          // when solved (kOk, kSolveFailed)
  std::optional<InstallationCalibration> calibration;  // kOk only
  bool ok() const { return status == DockCalibrationStatus::kOk; }
};

// A dock reference as the live topic gives it: its id (the topic key) and value.
struct SessionReference {
  std::uint32_t reference_id = 0;
  DockReference value;
};

// Angles closer than this are the same reference (a republication, rounding), arcsec.
inline constexpr double kReferenceToleranceArcsec = 0.01;

class DockCalibration {
 public:
  // settings.calibration must validate (asserted).
  explicit DockCalibration(const DockCalibrationSettings& settings);

  // `reference`: the reference known when the session starts, used for all of it.
  void Start(const std::optional<SessionReference>& reference = std::nullopt);
  // While collecting: pins the first reference; a different one aborts the session (false,
  // with why). True when idle or the same.
  bool OfferReference(const SessionReference& reference, std::string* why);
  // The reference this session uses (nullopt: none yet).
  const std::optional<SessionReference>& session_reference() const { return reference_; }
  // True if a session was dropped.
  bool Abort();
  bool collecting() const { return collecting_; }

  // Adds a frame (solved or not: unsolved ones appear in the report) while collecting.
  // Returns true when the target number of solved frames is reached.
  bool Add(const FrameSolution& solution, const std::string& label, const UtcTime& utc);

  // Ends the session: the joint solve against the dock reference attitude.
  DockCalibrationOutcome Finish(const std::optional<DockReference>& reference);

  int frames() const { return static_cast<int>(frames_.size()); }
  int solved_frames() const { return solved_frames_; }
  const DockCalibrationSettings& settings() const { return settings_; }

 private:
  DockCalibrationSettings settings_;
  bool collecting_ = false;
  std::optional<SessionReference> reference_;
  std::vector<CalibrationFrame> frames_;
  int solved_frames_ = 0;
};

}  // namespace astrodeck
