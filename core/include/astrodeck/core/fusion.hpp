// One ship attitude from the stars of all heads at one epoch, with an honest covariance, and
// the radar-mount attitudes that follow from it.
//
// FRAMES: as in frames.hpp. Head k's installation is R_k = R_deck_from_sensor_k; its star i
// gives the observation w_i (sensor axes) and the reference v_i (DP, refraction corrected, at
// the head's mid-exposure t_k). Small errors are right-multiplied: R_true = R_est exp([d]x).
//
// JOINT SOLVE. Every star of every used head, in deck axes and brought to the epoch t_e,
//   b_i = M_k R_k w_i,   M_k = R_deckepoch_from_deckframe (angular_motion.hpp),
// enters one weighted Wahba problem b_i = R_deck_from_dp v_i, solved by QUEST (attitude.hpp,
// no star rejection: each head's own solution already judged its stars) for R_dp_from_deck.
//
// COVARIANCE (deck axes, rad^2). With I_k = sum_i sigma_i^-2 (I - b_i b_i^T) the star
// information of head k and P_s = (sum_k I_k)^-1:
//   P = P_s + P_s (sum_k I_k G_k I_k) P_s + C_ref
//   G_k = R_k (C_k + M_k) R_k^T + D_k    head k's errors common to all its stars: its
//                                calibration (C_k, sensor axes), its motion in its mount (M_k,
//                                sensor axes, configured) and its time alignment (D_k, deck axes)
//   C_ref = diag(s_level^2, s_heading^2, s_level^2)   the dock reference (theodolite, level),
//                                common to every calibration, so it passes in whole (the
//                                largest of the used heads' calibrations)
// With one head this is that head's single-head covariance, R_k (P_att + C_k) R_k^T + D_k +
// C_ref: large about its boresight.
//
// WEIGHTING. The joint solve weights every star by its own sigma, so a head's common error
// passes into the fused attitude by how much its stars weigh (the P_s I_k G_k I_k P_s term).
// When a used head has a configured mount motion (M_k != 0), two or more heads are instead
// combined by their own solutions R_k (P_k = I_k^-1 + G_k): about the joint solution R_j,
//   d_k = log(R_j^T R_k),   d = (sum_k P_k^-1)^-1 sum_k P_k^-1 d_k,   R = R_j exp([d]x),
//   P = (sum_k P_k^-1)^-1 + C_ref,
// the minimum-variance combination when the heads' common errors are independent (the
// Cramer-Rao bound's F_k = P_k^-1, cramer_rao.hpp). With M_k = 0 everywhere the joint solve
// stands: the calibrations' C_k are then small against the stars, and both agree to first order.
//
// CONSISTENCY. Each used head's own solution (its stars alone, the same b_i) is compared with
// the solution of the other used heads: r = log(R_others^T R_k), chi2 = r^T (P_k + P_others)^-1 r
// (3 degrees of freedom; P_k and P_others with their G and without C_ref, which cancels). The
// head with the largest chi2 above consistency_chi2 is left out and the test repeated. With two
// heads both chi2 are the same, so the disagreement cannot be attributed: the reference head
// (the first in the configuration) is kept, and the reason says so.
//
// ANGLES. Heading, pitch and roll (paper eq. 3, R_dp_from_deck = Ry(K) Rz(-P) Rx(-R)) and their
// 1 sigma by linearisation (frames.hpp EulerAngleSigmas). A radar mount:
//   R_dp_from_mount = R_dp_from_deck R_deck_from_mount,
//   P_mount = R_deck_from_mount^T P R_deck_from_mount + s_mount^2 I   (mount axes).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "astrodeck/core/angular_motion.hpp"
#include "astrodeck/core/calibration.hpp"
#include "astrodeck/core/config.hpp"
#include "astrodeck/core/frames.hpp"

namespace astrodeck {

// One identified star as fusion needs it (StarObservation on the wire).
struct FusionStar {
  std::uint32_t hip = 0;
  Vec3 w_sensor = Vec3::UnitX();  // unit observation, sensor axes
  Vec3 v_dp = Vec3::UnitX();      // unit reference, DP at the head's mid-exposure
  double sigma_rad = 0.0;         // per-axis 1 sigma, > 0 (across a trail)
  // A trail's direction and sigma along it (attitude.hpp ANISOTROPIC STARS); zero: isotropic.
  Vec3 along_sensor = Vec3::Zero();
  double sigma_along_rad = 0.0;
};

// One head's frame: the stars its own solution used.
struct HeadFrame {
  SensorId head = SensorId::kA1;
  std::int64_t utc_unix_ns = 0;  // mid-exposure
  double exposure_s = 0.0;       // the stars average the attitude over it (angular_motion.hpp)
  std::vector<FusionStar> stars;
};

// A frame's used stars (not rejected by its own attitude solution). The frame must be ok.
HeadFrame HeadFrameFrom(SensorId head, std::int64_t utc_unix_ns, double exposure_s, const FrameSolution& solution);

// What the joint solve gets per head.
struct FusionHeadInput {
  const HeadFrame* frame = nullptr;            // must outlive the call
  const InstallationCalibration* calibration = nullptr;
  DeckMotion motion;  // from the frame's time to the epoch
  // The head's motion in its mount (rad^2, sensor axes; FusionHeadConfig mount_motion): part
  // of its common error M_k. Zero: none known.
  Mat3 mount_covariance_sensor = Mat3::Zero();
};

enum class FusionStatus {
  kFused,    // two or more heads
  kSingle,   // one head: its covariance is large about its boresight
  kInvalid,  // no head: the attitude fields are not valid
};
const char* FusionStatusName(FusionStatus status);  // fused, single, invalid

// Why each configured head was or was not used at this epoch.
struct HeadContribution {
  SensorId head = SensorId::kA1;
  bool used = false;
  std::string reason;  // "used", or e.g. "missing", "skew 0.080 s > 0.060 s", "inconsistent: ..."
  double skew_s = 0.0;  // frame time - epoch
  int stars = 0;
  double chi2 = 0.0;    // consistency against the other heads (0 when not tested)
};

struct FusedAttitude {
  FusionStatus status = FusionStatus::kInvalid;
  std::string reason;
  std::int64_t epoch_unix_ns = 0;
  SensorId epoch_head = SensorId::kA1;  // whose mid-exposure the epoch is
  Mat3 R_dp_from_deck = Mat3::Identity();
  Quat q_dp_from_deck = Quat::Identity();  // w >= 0
  ShipAttitudeAngles angles;
  Mat3 covariance_deck = Mat3::Zero();  // rad^2, see COVARIANCE
  Vec3 sigma_rad = Vec3::Zero();        // heading, pitch, roll, 1 sigma
  int heads_used = 0;
  int stars_used = 0;
  std::vector<HeadContribution> heads;  // configuration order
  std::string motion_source;            // how the heads were time-aligned
  bool valid() const { return status != FusionStatus::kInvalid; }
  std::string HeadsUsedText() const;    // e.g. "A1+A2"
};

// One head's own ship attitude at the epoch, with its covariance (deck axes, G_k included,
// C_ref not) and star information: what consistency, the motion history and the alignment
// monitor use.
struct HeadSolution {
  Mat3 R_dp_from_deck = Mat3::Identity();
  Mat3 information_stars_deck = Mat3::Zero();       // I_k
  Mat3 calibration_covariance_deck = Mat3::Zero();  // R_k C_k R_k^T
  Mat3 covariance_deck = Mat3::Zero();              // I_k^-1 + G_k
};
// nullopt when its stars do not solve.
std::optional<HeadSolution> SolveHead(const FusionHeadInput& input);

// The joint solve with the consistency test. `inputs` are the heads that passed the screening
// (present, calibrated, enough stars, within the skew), in configuration order. Fills
// everything but epoch, epoch_head, heads' skews and motion_source. `head_solutions`, when
// given, gets each input's own solution (SolveHead, computed anyway), in input order.
FusedAttitude FuseHeads(const std::vector<FusionHeadInput>& inputs, const FusionConfig& config,
                        std::vector<std::optional<HeadSolution>>* head_solutions = nullptr);

struct MountAttitude {
  std::uint32_t mount_id = 0;
  std::string name;
  Mat3 R_dp_from_mount = Mat3::Identity();
  Quat q_dp_from_mount = Quat::Identity();
  // The mount X axis' azimuth from north and elevation, and the roll about it (the same
  // Euler structure as the ship attitude): heading, pitch, roll.
  ShipAttitudeAngles angles;
  Mat3 covariance_mount = Mat3::Zero();  // rad^2, mount axes
  Vec3 sigma_rad = Vec3::Zero();         // heading, pitch, roll
};
// The fused attitude must be valid.
MountAttitude MountAttitudeFrom(const FusedAttitude& ship, const RadarMountConfig& mount);

}  // namespace astrodeck
