#include "astrodeck/core/dock_calibration.hpp"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

namespace astrodeck {

const char* DockCalibrationStatusName(DockCalibrationStatus status) {
  switch (status) {
    case DockCalibrationStatus::kOk: return "ok";
    case DockCalibrationStatus::kNotCollecting: return "not_collecting";
    case DockCalibrationStatus::kNoReference: return "no_reference";
    case DockCalibrationStatus::kSolveFailed: return "solve_failed";
  }
  return "unknown";
}

DockCalibration::DockCalibration(const DockCalibrationSettings& settings) : settings_(settings) {
  assert(settings_.calibration.Validate().empty());
  assert(settings_.target_solved_frames >= 0);
}

void DockCalibration::Start(const std::optional<SessionReference>& reference) {
  collecting_ = true;
  reference_ = reference;
  frames_.clear();
  solved_frames_ = 0;
}

bool DockCalibration::OfferReference(const SessionReference& offered, std::string* why) {
  if (!collecting_) return true;
  if (!reference_) {
    reference_ = offered;
    return true;
  }
  const ShipAttitudeAngles& a = reference_->value.attitude;
  const ShipAttitudeAngles& b = offered.value.attitude;
  const double tolerance_rad = kReferenceToleranceArcsec * kArcsecToRad;
  const bool same = offered.reference_id == reference_->reference_id &&
                    std::abs(WrapPi(b.heading_rad - a.heading_rad)) <= tolerance_rad &&
                    std::abs(b.pitch_rad - a.pitch_rad) <= tolerance_rad && std::abs(b.roll_rad - a.roll_rad) <= tolerance_rad;
  if (same) return true;
  std::ostringstream text;
  text.precision(10);
  text << "dock calibration aborted: the reference attitude changed during it (reference_id "
       << reference_->reference_id << " -> " << offered.reference_id << "; heading " << a.heading_rad * kRadToDeg
       << " -> " << b.heading_rad * kRadToDeg << " deg, pitch " << a.pitch_rad * kRadToDeg << " -> "
       << b.pitch_rad * kRadToDeg << " deg, roll " << a.roll_rad * kRadToDeg << " -> " << b.roll_rad * kRadToDeg
       << " deg); the session used only the first; start again once the reference is settled";
  if (why != nullptr) *why = text.str();
  Abort();
  return false;
}

bool DockCalibration::Abort() {
  const bool was_collecting = collecting_;
  collecting_ = false;
  reference_.reset();
  frames_.clear();
  solved_frames_ = 0;
  return was_collecting;
}

bool DockCalibration::Add(const FrameSolution& solution, const std::string& label, const UtcTime& utc) {
  if (!collecting_) return false;
  if (solution.ok()) ++solved_frames_;
  frames_.push_back(CalibrationFrameFrom(solution, label, utc));
  return settings_.target_solved_frames > 0 && solved_frames_ >= settings_.target_solved_frames;
}

DockCalibrationOutcome DockCalibration::Finish(const std::optional<DockReference>& reference) {
  DockCalibrationOutcome outcome;
  if (!collecting_) {
    outcome.status = DockCalibrationStatus::kNotCollecting;
    outcome.reason = "no dock calibration in progress";
    return outcome;
  }
  collecting_ = false;
  reference_.reset();
  const std::vector<CalibrationFrame> frames = std::move(frames_);
  frames_.clear();
  solved_frames_ = 0;
  if (!reference) {
    outcome.status = DockCalibrationStatus::kNoReference;
    outcome.reason = "no reference attitude (theodolite heading, level)";
    return outcome;
  }
  outcome.result = CalibrateInstallation(frames, DpFromDeck(reference->attitude), settings_.calibration);
  if (!outcome.result.ok()) {
    outcome.status = DockCalibrationStatus::kSolveFailed;
    outcome.reason = std::string("calibration failed (") + CalibrationStatusName(outcome.result.status) +
                     "): " + outcome.result.reason;
    return outcome;
  }
  outcome.status = DockCalibrationStatus::kOk;
  outcome.calibration = MakeCalibration(settings_.sensor, outcome.result, *reference, settings_.refraction_model);
  char text[160];
  std::snprintf(text, sizeof text, "%d frames, %d stars", outcome.result.frames_used, outcome.result.stars_used);
  outcome.reason = text;
  return outcome;
}

}  // namespace astrodeck
