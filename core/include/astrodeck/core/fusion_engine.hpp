// The fusion of one epoch after another: what `astrodeck fuse` and astrodeck-fusion share.
//
//   1. the epoch is the mid-exposure of the first configured head among the frames given (the
//      reference head; the next one when it is missing);
//   2. each configured head is screened: present, calibrated, at least min_stars_per_sensor
//      stars, at most max_skew_s from the epoch;
//   3. every screened head's own ship attitude at its own time joins the motion history
//      (angular_motion.hpp), which brings the other heads to the epoch (or an angular-rate
//      input does);
//   4. the joint solve with the consistency test (fusion.hpp);
//   5. the head-alignment monitor (head_alignment.hpp) gets every time-aligned head, also one
//      the consistency test left out (that is how a shifted head shows);
//   6. the radar mounts.
// Not thread-safe. Frames of one head must come in time order.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "astrodeck/core/angular_motion.hpp"
#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/fusion.hpp"
#include "astrodeck/core/head_alignment.hpp"

namespace astrodeck {

struct FusionEpoch {
  FusedAttitude ship;
  std::vector<MountAttitude> mounts;         // configuration order; empty when invalid
  std::vector<HeadPairAlignment> alignment;  // every pair, after this epoch
};

class FusionEngine {
 public:
  // `config` must validate (asserted).
  explicit FusionEngine(const FusionConfig& config);

  // The head's calibration (by its sensor); replaces an earlier one. False (ignored) when the
  // sensor is not a configured head or the calibration does not Check().
  bool SetCalibration(const InstallationCalibration& calibration);
  bool HasCalibration(SensorId head) const;
  void AddAngularRate(const AngularRateSample& rate);

  // `frames`: the latest frame of any configured heads (at most one each; others ignored).
  // A frame with no stars (its own solution failed) still sets the epoch. Empty: invalid.
  FusionEpoch Fuse(const std::vector<HeadFrame>& frames);

  // The deck's rotation between two times near the last epoch (angular_motion.hpp), from the
  // last epoch's motion; nullopt when it had none. For bringing a head's own attitude at its
  // frame time to the epoch (R_epoch = R_frame * R_deckto_from_deckfrom^T with from = the frame).
  std::optional<DeckMotion> Motion(std::int64_t from_unix_ns, std::int64_t to_unix_ns) const;

  const FusionConfig& config() const { return config_; }
  const HeadAlignmentMonitor& alignment() const { return monitor_; }

 private:
  const FusionHeadConfig& HeadConfig(SensorId head) const;  // a configured head (asserted)

  FusionConfig config_;
  std::map<SensorId, InstallationCalibration> calibrations_;
  std::map<SensorId, std::int64_t> last_sample_unix_ns_;
  AngularMotionModel motion_;
  std::optional<MotionFit> last_fit_;
  HeadAlignmentMonitor monitor_;
};

// Offline pairing (astrodeck fuse, the benchmark): the index of the frame nearest to `epoch`
// among a head's frames in time order, the earlier one on a tie; -1 when there are none.
long NearestFrameIndex(const std::vector<HeadFrame>& frames, std::int64_t epoch_unix_ns);

}  // namespace astrodeck
