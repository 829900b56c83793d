#include "astrodeck/core/fusion.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <sstream>

#include "astrodeck/core/attitude.hpp"
#include "astrodeck/core/format.hpp"

namespace astrodeck {
namespace {

// One head's stars in deck axes at the epoch, with its information and common error.
struct PreparedHead {
  const FusionHeadInput* input = nullptr;
  std::vector<AttitudeStar> stars;  // w_sensor holds b_deck, v_ref holds v_dp
  Mat3 information = Mat3::Zero();  // I_k, deck axes
  Mat3 common = Mat3::Zero();       // G_k, deck axes
};

PreparedHead Prepare(const FusionHeadInput& input) {
  assert(input.frame != nullptr && input.calibration != nullptr);
  PreparedHead head;
  head.input = &input;
  const Mat3& R_deck_from_sensor = input.calibration->R_deck_from_sensor;
  const Mat3 R_deckepoch_from_sensor = input.motion.R_deckto_from_deckfrom * R_deck_from_sensor;
  head.stars.reserve(input.frame->stars.size());
  for (const FusionStar& star : input.frame->stars) {
    assert(star.sigma_rad > 0.0);
    const Vec3 b_deck = R_deckepoch_from_sensor * star.w_sensor;
    head.stars.push_back({star.hip, b_deck, star.v_dp, star.sigma_rad, R_deckepoch_from_sensor * star.along_sensor,
                          star.sigma_along_rad});
    head.information += StarInformation(head.stars.back());
  }
  head.common =
      R_deck_from_sensor * (input.calibration->covariance_sensor + input.mount_covariance_sensor) * R_deck_from_sensor.transpose() +
      input.motion.covariance_deck;
  return head;
}

// The joint solution of a set of heads, covariance without the dock reference.
struct Joint {
  bool ok = false;
  std::string why;
  Mat3 R_dp_from_deck = Mat3::Identity();
  Mat3 covariance = Mat3::Zero();
  int stars = 0;
};

Joint SolveJoint(const std::vector<const PreparedHead*>& heads) {
  Joint joint;
  std::vector<AttitudeStar> stars;
  Mat3 information = Mat3::Zero();
  for (const PreparedHead* head : heads) {
    stars.insert(stars.end(), head->stars.begin(), head->stars.end());
    information += head->information;
  }
  joint.stars = static_cast<int>(stars.size());
  if (stars.size() < 3) {
    joint.why = std::to_string(stars.size()) + " stars";
    return joint;
  }
  Eigen::SelfAdjointEigenSolver<Mat3> eigen;
  eigen.computeDirect(information);
  const Vec3 eigenvalues = eigen.eigenvalues();
  if (!(eigenvalues.minCoeff() > 1e-10 * eigenvalues.maxCoeff())) {
    joint.why = "the stars are (nearly) collinear";
    return joint;
  }
  const WahbaSolution wahba = SolveWeighted(stars, WahbaMethod::kQuest);
  if (!wahba.converged) {
    joint.why = "QUEST did not converge";
    return joint;
  }
  // "sensor" is the deck here, "ref" DP: R_sensor_from_ref = R_deck_from_dp.
  joint.R_dp_from_deck = wahba.R_sensor_from_ref.transpose();
  const Mat3 P_stars = eigen.eigenvectors() * eigenvalues.cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  Mat3 common = Mat3::Zero();
  for (const PreparedHead* head : heads) common += head->information * head->common * head->information;
  joint.covariance = P_stars + P_stars * common * P_stars;
  joint.covariance = 0.5 * (joint.covariance + joint.covariance.transpose());
  joint.ok = true;
  return joint;
}

std::vector<const PreparedHead*> Without(const std::vector<const PreparedHead*>& heads, std::size_t skip) {
  std::vector<const PreparedHead*> out;
  for (std::size_t i = 0; i < heads.size(); ++i) {
    if (i != skip) out.push_back(heads[i]);
  }
  return out;
}

// chi2 of a head's own solution against the others': r^T (P_own + P_others)^-1 r.
double Chi2(const Joint& own, const Joint& others) {
  if (!own.ok || !others.ok) return 0.0;
  const Vec3 r = LogRotation(others.R_dp_from_deck.transpose() * own.R_dp_from_deck);
  const Mat3 S = own.covariance + others.covariance;
  return r.dot(S.ldlt().solve(r));
}

HeadContribution& ContributionOf(std::vector<HeadContribution>& heads, SensorId id) {
  const auto found = std::find_if(heads.begin(), heads.end(), [id](const HeadContribution& h) { return h.head == id; });
  assert(found != heads.end());
  return *found;
}

}  // namespace

HeadFrame HeadFrameFrom(SensorId head, std::int64_t utc_unix_ns, double exposure_s, const FrameSolution& solution) {
  HeadFrame frame;
  frame.head = head;
  frame.utc_unix_ns = utc_unix_ns;
  frame.exposure_s = exposure_s;
  for (const ObservedStar& star : solution.stars) {
    if (!star.rejected) {
      frame.stars.push_back({star.hip, star.w_sensor, star.v_dp, star.sigma_rad, star.along_sensor, star.sigma_along_rad});
    }
  }
  return frame;
}

const char* FusionStatusName(FusionStatus status) {
  switch (status) {
    case FusionStatus::kFused: return "fused";
    case FusionStatus::kSingle: return "single";
    case FusionStatus::kInvalid: return "invalid";
  }
  return "?";
}

std::string FusedAttitude::HeadsUsedText() const {
  std::string text;
  for (const HeadContribution& head : heads) {
    if (!head.used) continue;
    if (!text.empty()) text += "+";
    text += SensorIdName(head.head);
  }
  return text;
}

std::optional<HeadSolution> SolveHead(const FusionHeadInput& input) {
  const PreparedHead head = Prepare(input);
  const Joint joint = SolveJoint({&head});
  if (!joint.ok) return std::nullopt;
  HeadSolution solution;
  solution.R_dp_from_deck = joint.R_dp_from_deck;
  solution.information_stars_deck = head.information;
  const Mat3& R_deck_from_sensor = input.calibration->R_deck_from_sensor;
  solution.calibration_covariance_deck =
      R_deck_from_sensor * input.calibration->covariance_sensor * R_deck_from_sensor.transpose();
  solution.covariance_deck = joint.covariance;
  return solution;
}

FusedAttitude FuseHeads(const std::vector<FusionHeadInput>& inputs, const FusionConfig& config,
                        std::vector<std::optional<HeadSolution>>* head_solutions) {
  FusedAttitude out;
  std::vector<PreparedHead> prepared;
  prepared.reserve(inputs.size());
  for (const FusionHeadInput& input : inputs) {
    prepared.push_back(Prepare(input));
    HeadContribution contribution;
    contribution.head = input.frame->head;
    contribution.stars = static_cast<int>(input.frame->stars.size());
    contribution.used = true;
    contribution.reason = "used";
    out.heads.push_back(contribution);
  }
  // Each head's own solution, once: for the consistency test and the caller's monitor.
  std::vector<Joint> own(prepared.size());
  std::vector<const PreparedHead*> used;
  for (std::size_t k = 0; k < prepared.size(); ++k) {
    own[k] = SolveJoint({&prepared[k]});
    used.push_back(&prepared[k]);
  }
  if (head_solutions != nullptr) {
    head_solutions->clear();
    for (std::size_t k = 0; k < prepared.size(); ++k) {
      if (!own[k].ok) {
        head_solutions->emplace_back(std::nullopt);
        continue;
      }
      const Mat3& R_deck_from_sensor = inputs[k].calibration->R_deck_from_sensor;
      HeadSolution solution;
      solution.R_dp_from_deck = own[k].R_dp_from_deck;
      solution.information_stars_deck = prepared[k].information;
      solution.calibration_covariance_deck =
          R_deck_from_sensor * inputs[k].calibration->covariance_sensor * R_deck_from_sensor.transpose();
      solution.covariance_deck = own[k].covariance;
      head_solutions->emplace_back(solution);
    }
  }
  auto own_of = [&](const PreparedHead* head) -> const Joint& {
    return own[static_cast<std::size_t>(head - prepared.data())];
  };

  // Consistency: leave out the worst head while it disagrees (see the header).
  std::string inconsistency;
  while (used.size() >= 2) {
    std::vector<double> chi2(used.size());
    for (std::size_t k = 0; k < used.size(); ++k) {
      // With two heads "the others" is the other head's own solution (and both chi2 agree).
      chi2[k] = used.size() == 2 ? Chi2(own_of(used[k]), own_of(used[1 - k])) : Chi2(own_of(used[k]), SolveJoint(Without(used, k)));
      ContributionOf(out.heads, used[k]->input->frame->head).chi2 = chi2[k];
    }
    std::size_t worst = 0;
    for (std::size_t k = 1; k < chi2.size(); ++k) {
      if (chi2[k] > chi2[worst]) worst = k;
    }
    if (chi2[worst] <= config.consistency_chi2) break;
    std::ostringstream why;
    if (used.size() == 2) {
      worst = 1;  // keep the reference head: two heads cannot say which one is wrong
      why << "inconsistent with " << SensorIdName(used[0]->input->frame->head) << ": chi2 " << FormatFixed(chi2[worst], 1)
          << " > " << FormatFixed(config.consistency_chi2, 1) << " (two heads: the first is kept)";
    } else {
      why << "inconsistent with the others: chi2 " << FormatFixed(chi2[worst], 1) << " > "
          << FormatFixed(config.consistency_chi2, 1);
    }
    HeadContribution& dropped = ContributionOf(out.heads, used[worst]->input->frame->head);
    dropped.used = false;
    dropped.reason = why.str();
    inconsistency += (inconsistency.empty() ? "" : "; ") + std::string(SensorIdName(dropped.head)) + " " + why.str();
    used.erase(used.begin() + static_cast<std::ptrdiff_t>(worst));
  }

  if (used.empty()) {
    out.reason = "no head to fuse";
    return out;
  }
  const Joint joint = SolveJoint(used);
  if (!joint.ok) {
    for (HeadContribution& head : out.heads) head.used = false;
    out.reason = "joint solve failed: " + joint.why;
    return out;
  }
  double sigma_heading_arcsec = 0.0;
  double sigma_level_arcsec = 0.0;
  for (const PreparedHead* head : used) {
    sigma_heading_arcsec = std::max(sigma_heading_arcsec, head->input->calibration->reference_sigma_heading_arcsec);
    sigma_level_arcsec = std::max(sigma_level_arcsec, head->input->calibration->reference_sigma_level_arcsec);
  }
  const double level2 = std::pow(sigma_level_arcsec * kArcsecToRad, 2);
  const Mat3 C_ref = Vec3(level2, std::pow(sigma_heading_arcsec * kArcsecToRad, 2), level2).asDiagonal();

  // WEIGHTING: with a head's mount motion known, the heads' own solutions are combined.
  Mat3 R_dp_from_deck = joint.R_dp_from_deck;
  Mat3 covariance = joint.covariance;
  const bool mount_known = std::any_of(used.begin(), used.end(), [](const PreparedHead* head) {
    return !head->input->mount_covariance_sensor.isZero(0.0);
  });
  const bool all_own = std::all_of(used.begin(), used.end(), [&](const PreparedHead* head) { return own_of(head).ok; });
  if (used.size() >= 2 && mount_known && all_own) {
    Mat3 information = Mat3::Zero();
    Vec3 weighted = Vec3::Zero();
    for (const PreparedHead* head : used) {
      const Joint& solution = own_of(head);
      const Mat3 F = solution.covariance.inverse();
      information += F;
      weighted += F * LogRotation(joint.R_dp_from_deck.transpose() * solution.R_dp_from_deck);
    }
    const Vec3 d = information.ldlt().solve(weighted);
    R_dp_from_deck = joint.R_dp_from_deck * ExpRotation(d);
    covariance = information.inverse();
    covariance = 0.5 * (covariance + covariance.transpose());
  }

  out.status = used.size() >= 2 ? FusionStatus::kFused : FusionStatus::kSingle;
  out.R_dp_from_deck = R_dp_from_deck;
  out.q_dp_from_deck = Quat(R_dp_from_deck);
  if (out.q_dp_from_deck.w() < 0.0) out.q_dp_from_deck.coeffs() *= -1.0;
  out.angles = ShipAttitudeFromMatrix(R_dp_from_deck);
  out.covariance_deck = covariance + C_ref;
  out.sigma_rad = EulerAngleSigmas(out.R_dp_from_deck, out.covariance_deck);
  out.heads_used = static_cast<int>(used.size());
  out.stars_used = joint.stars;
  out.reason = inconsistency.empty() ? "ok" : inconsistency;
  return out;
}

MountAttitude MountAttitudeFrom(const FusedAttitude& ship, const RadarMountConfig& mount) {
  assert(ship.valid());
  MountAttitude out;
  out.mount_id = mount.id;
  out.name = mount.name;
  const Mat3 R_deck_from_mount = DeckFromSensor(InstallationAnglesFromDeg(mount.installation));
  out.R_dp_from_mount = ship.R_dp_from_deck * R_deck_from_mount;
  out.q_dp_from_mount = Quat(out.R_dp_from_mount);
  if (out.q_dp_from_mount.w() < 0.0) out.q_dp_from_mount.coeffs() *= -1.0;
  const EulerAzElRoll euler = EulerFromMatrix(out.R_dp_from_mount);
  out.angles = {euler.a_rad, euler.b_rad, euler.c_rad};
  const double own = std::pow(mount.sigma_arcsec * kArcsecToRad, 2);
  out.covariance_mount =
      R_deck_from_mount.transpose() * ship.covariance_deck * R_deck_from_mount + own * Mat3::Identity();
  out.sigma_rad = EulerAngleSigmas(out.R_dp_from_mount, out.covariance_mount);
  return out;
}

}  // namespace astrodeck
