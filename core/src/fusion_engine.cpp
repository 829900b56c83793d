#include "astrodeck/core/fusion_engine.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "astrodeck/core/format.hpp"

namespace astrodeck {
namespace {

const HeadFrame* FrameOf(const std::vector<HeadFrame>& frames, SensorId head) {
  for (const HeadFrame& frame : frames) {
    if (frame.head == head) return &frame;
  }
  return nullptr;
}

}  // namespace

FusionEngine::FusionEngine(const FusionConfig& config)
    : config_(config), motion_(config.motion), monitor_(config.alignment, config.HeadIds()) {
  assert(config_.Validate().empty());
}

bool FusionEngine::SetCalibration(const InstallationCalibration& calibration) {
  bool configured = false;
  for (const FusionHeadConfig& head : config_.heads) configured |= head.id == calibration.sensor;
  if (!configured || !calibration.Check().empty()) return false;
  calibrations_[calibration.sensor] = calibration;
  return true;
}

bool FusionEngine::HasCalibration(SensorId head) const { return calibrations_.count(head) != 0; }

const FusionHeadConfig& FusionEngine::HeadConfig(SensorId head) const {
  const auto found = std::find_if(config_.heads.begin(), config_.heads.end(),
                                  [head](const FusionHeadConfig& h) { return h.id == head; });
  assert(found != config_.heads.end());
  return *found;
}

void FusionEngine::AddAngularRate(const AngularRateSample& rate) { motion_.AddRate(rate); }

FusionEpoch FusionEngine::Fuse(const std::vector<HeadFrame>& frames) {
  FusionEpoch out;
  FusedAttitude& ship = out.ship;
  // 1. The epoch.
  const HeadFrame* epoch_frame = nullptr;
  for (const FusionHeadConfig& head : config_.heads) {
    if ((epoch_frame = FrameOf(frames, head.id)) != nullptr) break;
  }
  if (epoch_frame == nullptr) {
    ship.reason = "no head";
    for (const FusionHeadConfig& head : config_.heads) ship.heads.push_back({head.id, false, "missing", 0.0, 0, 0.0});
    out.alignment = monitor_.pairs();
    return out;
  }
  const std::int64_t epoch = epoch_frame->utc_unix_ns;

  // 2. Screening, and 3. the history at each head's own time.
  std::vector<HeadContribution> contributions;
  std::vector<const HeadFrame*> screened;
  for (const FusionHeadConfig& head : config_.heads) {
    HeadContribution c;
    c.head = head.id;
    const HeadFrame* frame = FrameOf(frames, head.id);
    if (frame == nullptr) {
      c.reason = "missing";
    } else {
      c.stars = static_cast<int>(frame->stars.size());
      c.skew_s = static_cast<double>(frame->utc_unix_ns - epoch) * 1e-9;
      if (!HasCalibration(head.id)) {
        c.reason = "no calibration";
      } else if (c.stars < config_.min_stars_per_sensor) {
        c.reason = std::to_string(c.stars) + " stars < " + std::to_string(config_.min_stars_per_sensor);
      } else if (std::fabs(c.skew_s) > config_.max_skew_s) {
        c.reason = "skew " + FormatFixed(c.skew_s, 3) + " s beyond " + FormatFixed(config_.max_skew_s, 3) + " s";
      } else {
        screened.push_back(frame);
        c.reason = "screened";
      }
    }
    contributions.push_back(c);
  }
  for (const HeadFrame* frame : screened) {
    auto last = last_sample_unix_ns_.find(frame->head);
    if (last != last_sample_unix_ns_.end() && frame->utc_unix_ns <= last->second) continue;
    const std::optional<HeadSolution> own = SolveHead({frame, &calibrations_.at(frame->head), {}});
    if (!own) continue;
    motion_.AddSample({static_cast<std::uint32_t>(frame->head), frame->utc_unix_ns, own->R_dp_from_deck,
                       own->information_stars_deck});
    last_sample_unix_ns_[frame->head] = frame->utc_unix_ns;
  }
  std::string why_no_motion;
  last_fit_ = motion_.Fit(epoch, &why_no_motion);
  const std::optional<MotionFit>& fit = last_fit_;
  ship.motion_source = fit ? fit->source() : why_no_motion;

  // Time alignment: heads off the epoch need the motion.
  std::vector<FusionHeadInput> inputs;
  for (const HeadFrame* frame : screened) {
    const FusionHeadConfig& head_config = HeadConfig(frame->head);
    const Vec3 mount_sigma = Vec3(head_config.mount_sigma_roll_arcsec, head_config.mount_sigma_y_arcsec,
                                  head_config.mount_sigma_z_arcsec) * kArcsecToRad;
    FusionHeadInput input{frame, &calibrations_.at(frame->head), {}, mount_sigma.cwiseProduct(mount_sigma).asDiagonal()};
    if (frame->utc_unix_ns != epoch && !fit) {
      for (HeadContribution& c : contributions) {
        if (c.head == frame->head) c.reason = "off the epoch and " + why_no_motion;
      }
      continue;
    }
    if (fit) {
      // The deck at the exposure's mean attitude, to mid-exposure, to the epoch.
      input.motion = fit->Between(frame->utc_unix_ns, epoch);
      input.motion.R_deckto_from_deckfrom =
          input.motion.R_deckto_from_deckfrom * ExpRotation(fit->ExposureMeanOffset(frame->utc_unix_ns, frame->exposure_s));
      // The head's time stamp is uncertain: its stars are at the attitude of a time sigma_t
      // off, omega sigma_t away, common to all of them (also for the head at the epoch).
      const double sigma_t = head_config.timestamp_sigma_s;
      if (sigma_t > 0.0) {
        const Vec3 omega_deck = fit->OmegaDeck();
        input.motion.covariance_deck += (sigma_t * sigma_t) * omega_deck * omega_deck.transpose();
      }
    }
    inputs.push_back(input);
  }

  // 4. The joint solve.
  std::vector<std::optional<HeadSolution>> solutions;
  FusedAttitude fused = FuseHeads(inputs, config_, &solutions);
  ship.status = fused.status;
  ship.reason = fused.reason;
  ship.R_dp_from_deck = fused.R_dp_from_deck;
  ship.q_dp_from_deck = fused.q_dp_from_deck;
  ship.angles = fused.angles;
  ship.covariance_deck = fused.covariance_deck;
  ship.sigma_rad = fused.sigma_rad;
  ship.heads_used = fused.heads_used;
  ship.stars_used = fused.stars_used;
  ship.epoch_unix_ns = epoch;
  ship.epoch_head = epoch_frame->head;
  for (HeadContribution& c : contributions) {
    for (const HeadContribution& f : fused.heads) {
      if (f.head != c.head) continue;
      c.used = f.used;
      c.reason = f.reason;
      c.chi2 = f.chi2;
    }
  }
  ship.heads = contributions;
  // Say why a head is not in the solution (its own reason names inconsistency already).
  std::string unused;
  for (const HeadContribution& c : contributions) {
    if (c.used || c.reason.find("inconsistent") != std::string::npos) continue;
    unused += (unused.empty() ? "" : "; ") + std::string(SensorIdName(c.head)) + " " + c.reason;
  }
  if (!ship.valid()) {
    ship.reason = (fused.reason == "no head to fuse" ? "no usable head: " : fused.reason + ": ") + unused;
  } else if (!unused.empty()) {
    ship.reason = fused.reason == "ok" ? unused : fused.reason + "; " + unused;
  }

  // 5. The alignment monitor, 6. the mounts.
  std::vector<AlignedHead> aligned;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (solutions[i]) aligned.push_back({inputs[i].frame->head, &*solutions[i], inputs[i].calibration});
  }
  monitor_.Add(epoch, aligned);
  out.alignment = monitor_.pairs();
  if (ship.valid()) {
    for (const RadarMountConfig& mount : config_.radar_mounts) out.mounts.push_back(MountAttitudeFrom(ship, mount));
  }
  return out;
}

std::optional<DeckMotion> FusionEngine::Motion(std::int64_t from_unix_ns, std::int64_t to_unix_ns) const {
  if (!last_fit_) return std::nullopt;
  return last_fit_->Between(from_unix_ns, to_unix_ns);
}

long NearestFrameIndex(const std::vector<HeadFrame>& frames, std::int64_t epoch_unix_ns) {
  long best = -1;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::int64_t distance = std::llabs(frames[i].utc_unix_ns - epoch_unix_ns);
    if (best < 0 || distance < std::llabs(frames[static_cast<std::size_t>(best)].utc_unix_ns - epoch_unix_ns)) {
      best = static_cast<long>(i);
    }
  }
  return best;
}

}  // namespace astrodeck
