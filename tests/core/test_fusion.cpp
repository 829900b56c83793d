// Fusion of several heads (core/fusion.hpp, angular_motion.hpp, head_alignment.hpp,
// fusion_engine.hpp) on synthetic stars: exact geometry, Gaussian star noise, known
// calibration errors. The simulator-rendered end-to-end checks are in bench_fusion and the
// fuse command's tests.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>
#include <utility>

#include "astrodeck/core/fusion.hpp"
#include "astrodeck/core/fusion_engine.hpp"
#include "astrodeck/core/sensor_run.hpp"

namespace astrodeck {
namespace {

constexpr double kStarSigmaArcsec = 3.0;

// The bundled heads' installations (scenario truth): A1 astern, A2 to port.
const InstallationAngles kA1{185.1093 * kDegToRad, 39.3734 * kDegToRad, -0.2262 * kDegToRad};
const InstallationAngles kA2{274.9246 * kDegToRad, 35.1031 * kDegToRad, 0.0789 * kDegToRad};
const InstallationAngles kA3{90.0 * kDegToRad, 60.0 * kDegToRad, 10.0 * kDegToRad};

InstallationCalibration Calibration(SensorId head, const InstallationAngles& angles, double sigma_arcsec = 0.0,
                                    const Vec3& error_rad = Vec3::Zero()) {
  InstallationCalibration c;
  c.sensor = head;
  c.R_deck_from_sensor = DeckFromSensor(angles) * ExpRotation(error_rad);
  c.angles = InstallationFromMatrix(c.R_deck_from_sensor);
  c.covariance_sensor = std::pow(sigma_arcsec * kArcsecToRad, 2) * Mat3::Identity();
  return c;
}

// `count` stars within 5 deg of the boresight of a head whose true attitude is
// R_dp_from_deck * R_deck_from_sensor, observed with kStarSigmaArcsec per axis.
HeadFrame Observe(SensorId head, std::int64_t utc_unix_ns, const Mat3& R_dp_from_sensor, int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> offset(-5.0 * kDegToRad, 5.0 * kDegToRad);
  std::normal_distribution<double> noise(0.0, kStarSigmaArcsec * kArcsecToRad);
  HeadFrame frame;
  frame.head = head;
  frame.utc_unix_ns = utc_unix_ns;
  for (int i = 0; i < count; ++i) {
    const Vec3 w_true = Vec3(1.0, offset(rng), offset(rng)).normalized();
    const Vec3 v_dp = R_dp_from_sensor * w_true;
    // Tangent-plane noise, 2 axes.
    const Vec3 e1 = w_true.unitOrthogonal();
    const Vec3 e2 = w_true.cross(e1);
    const Vec3 w = (w_true + noise(rng) * e1 + noise(rng) * e2).normalized();
    frame.stars.push_back({static_cast<std::uint32_t>(i + 1), w, v_dp, kStarSigmaArcsec * kArcsecToRad});
  }
  return frame;
}

Mat3 Ship(double heading_deg, double pitch_deg, double roll_deg) {
  return DpFromDeck({heading_deg * kDegToRad, pitch_deg * kDegToRad, roll_deg * kDegToRad});
}

// The deck-axes error of an estimate: R_true = R_est exp([e]x).
Vec3 DeckError(const Mat3& R_est, const Mat3& R_true) { return LogRotation(R_est.transpose() * R_true); }

FusionConfig TwoHeads() {
  FusionConfig config;
  config.heads = {{SensorId::kA1, "a1.yaml"}, {SensorId::kA2, "a2.yaml"}};
  return config;
}

TEST(FuseHeads, OneHeadGivesThatHeadsSingleHeadCovariance) {
  std::mt19937 rng(1);
  const Mat3 R_ship = Ship(46.47, 0.2, -0.3);
  const InstallationCalibration cal = Calibration(SensorId::kA1, kA1, 0.5);
  const HeadFrame frame = Observe(SensorId::kA1, 0, R_ship * cal.R_deck_from_sensor, 40, rng);
  const FusedAttitude fused = FuseHeads({{&frame, &cal, {}}}, TwoHeads());
  ASSERT_EQ(fused.status, FusionStatus::kSingle) << fused.reason;

  // The same head through the sensor path: attitude with Shuster covariance, then eq. 16.
  AttitudeInput input;
  for (const FusionStar& s : frame.stars) input.stars.push_back({s.hip, s.w_sensor, s.v_dp, s.sigma_rad});
  AttitudeConfig no_rejection;
  no_rejection.reject_outliers = false;
  const AttitudeResult sensor = EstimateAttitude(input, no_rejection);
  ASSERT_TRUE(sensor.ok());
  const DeckAttitudeEstimate single = DeckAttitudeFromSensor(*sensor.estimate, cal);
  EXPECT_LT(RotationAngleBetween(fused.R_dp_from_deck, single.R_dp_from_deck), 1e-9);
  EXPECT_LT((fused.covariance_deck - single.covariance_deck).norm(), 1e-6 * single.covariance_deck.norm());
  EXPECT_EQ(fused.heads_used, 1);
  EXPECT_EQ(fused.stars_used, 40);
}

TEST(FuseHeads, TwoHeadsAgreeWithTheInformationWeightedMeanOfTheSingleHeadAttitudes) {
  std::mt19937 rng(2);
  const Mat3 R_ship = Ship(120.0, 1.0, 4.0);
  const InstallationCalibration a1 = Calibration(SensorId::kA1, kA1);
  const InstallationCalibration a2 = Calibration(SensorId::kA2, kA2);
  const HeadFrame f1 = Observe(SensorId::kA1, 0, R_ship * a1.R_deck_from_sensor, 50, rng);
  const HeadFrame f2 = Observe(SensorId::kA2, 0, R_ship * a2.R_deck_from_sensor, 50, rng);
  const FusedAttitude fused = FuseHeads({{&f1, &a1, {}}, {&f2, &a2, {}}}, TwoHeads());
  ASSERT_EQ(fused.status, FusionStatus::kFused) << fused.reason;

  // d = P (sum P_k^-1 d_k), each d_k the single head's deck error from a common base.
  const std::optional<HeadSolution> h1 = SolveHead({&f1, &a1, {}});
  const std::optional<HeadSolution> h2 = SolveHead({&f2, &a2, {}});
  ASSERT_TRUE(h1 && h2);
  const Mat3 base = h1->R_dp_from_deck;
  const Mat3 W1 = h1->covariance_deck.inverse();
  const Mat3 W2 = h2->covariance_deck.inverse();
  const Vec3 d = (W1 + W2).inverse() * (W1 * Vec3::Zero() + W2 * DeckError(base, h2->R_dp_from_deck));
  const Mat3 R_mean = base * ExpRotation(d);
  EXPECT_LT(RotationAngleBetween(R_mean, fused.R_dp_from_deck) * kRadToArcsec, 0.05);
  EXPECT_LT((fused.covariance_deck - (W1 + W2).inverse()).norm(), 1e-3 * fused.covariance_deck.norm());
}

TEST(FuseHeads, SigmasAreHonestWithStarNoiseCalibrationErrorsAndTheDockReference) {
  std::mt19937 rng(3);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Mat3 R_ship = Ship(300.0, -1.5, 3.0);
  const double cal_sigma_arcsec = 2.0;
  Vec3 z2 = Vec3::Zero();  // sum of squared normalised errors: heading, pitch, roll
  double worst = 0.0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const Vec3 e1(unit(rng), unit(rng), unit(rng));
    const Vec3 e2(unit(rng), unit(rng), unit(rng));
    InstallationCalibration a1 = Calibration(SensorId::kA1, kA1, cal_sigma_arcsec, e1 * cal_sigma_arcsec * kArcsecToRad);
    InstallationCalibration a2 = Calibration(SensorId::kA2, kA2, cal_sigma_arcsec, e2 * cal_sigma_arcsec * kArcsecToRad);
    // A dock reference 1" in heading and 0.5" in level off, common to both calibrations: the
    // deck frame the calibrations define is turned by it.
    const Vec3 ref(0.5 * unit(rng), 1.0 * unit(rng), 0.5 * unit(rng));
    const Mat3 R_ref = ExpRotation(ref * kArcsecToRad);
    a1.R_deck_from_sensor = R_ref * a1.R_deck_from_sensor;
    a2.R_deck_from_sensor = R_ref * a2.R_deck_from_sensor;
    for (InstallationCalibration* c : {&a1, &a2}) {
      c->reference_sigma_heading_arcsec = 1.0;
      c->reference_sigma_level_arcsec = 0.5;
    }
    const HeadFrame f1 = Observe(SensorId::kA1, 0, R_ship * DeckFromSensor(kA1), 30, rng);
    const HeadFrame f2 = Observe(SensorId::kA2, 0, R_ship * DeckFromSensor(kA2), 30, rng);
    const FusedAttitude fused = FuseHeads({{&f1, &a1, {}}, {&f2, &a2, {}}}, TwoHeads());
    ASSERT_TRUE(fused.valid());
    const ShipAttitudeAngles truth = ShipAttitudeFromMatrix(R_ship);
    const Vec3 error(WrapPi(fused.angles.heading_rad - truth.heading_rad), fused.angles.pitch_rad - truth.pitch_rad,
                     WrapPi(fused.angles.roll_rad - truth.roll_rad));
    const Vec3 z = error.cwiseQuotient(fused.sigma_rad);
    z2 += z.cwiseProduct(z);
    worst = std::max(worst, z.cwiseAbs().maxCoeff());
  }
  const Vec3 rms = (z2 / trials).cwiseSqrt();
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_GT(rms[axis], 0.85) << "axis " << axis;
    EXPECT_LT(rms[axis], 1.15) << "axis " << axis;
  }
  EXPECT_LT(worst, 4.5);
}

TEST(FuseHeads, FusionIsFarBetterThanEitherHeadOnItsWeakAxis) {
  std::mt19937 rng(4);
  const Mat3 R_ship = Ship(120.0, 1.0, 4.0);
  const InstallationCalibration a1 = Calibration(SensorId::kA1, kA1, 0.05);
  const InstallationCalibration a2 = Calibration(SensorId::kA2, kA2, 0.05);
  const HeadFrame f1 = Observe(SensorId::kA1, 0, R_ship * a1.R_deck_from_sensor, 40, rng);
  const HeadFrame f2 = Observe(SensorId::kA2, 0, R_ship * a2.R_deck_from_sensor, 40, rng);
  const FusedAttitude fused = FuseHeads({{&f1, &a1, {}}, {&f2, &a2, {}}}, TwoHeads());
  const FusedAttitude only1 = FuseHeads({{&f1, &a1, {}}}, TwoHeads());
  const FusedAttitude only2 = FuseHeads({{&f2, &a2, {}}}, TwoHeads());
  for (int axis = 0; axis < 3; ++axis) {
    const double best_single = std::min(only1.sigma_rad[axis], only2.sigma_rad[axis]);
    EXPECT_LE(fused.sigma_rad[axis], best_single * 1.0001) << "axis " << axis;
  }
  // Each head's weakest axis (about its boresight) is at least 5x better fused.
  const double weak1 = std::sqrt(Eigen::SelfAdjointEigenSolver<Mat3>(only1.covariance_deck).eigenvalues().maxCoeff());
  const double weak2 = std::sqrt(Eigen::SelfAdjointEigenSolver<Mat3>(only2.covariance_deck).eigenvalues().maxCoeff());
  const double fused_worst = std::sqrt(Eigen::SelfAdjointEigenSolver<Mat3>(fused.covariance_deck).eigenvalues().maxCoeff());
  EXPECT_LT(5.0 * fused_worst, std::min(weak1, weak2));
}

TEST(FuseHeads, ThreeHeadsLeaveOutTheOneWithAShiftedMount) {
  std::mt19937 rng(5);
  const Mat3 R_ship = Ship(10.0, 0.0, 0.0);
  const InstallationCalibration a1 = Calibration(SensorId::kA1, kA1, 0.1);
  const InstallationCalibration a2 = Calibration(SensorId::kA2, kA2, 0.1);
  const InstallationCalibration a3 = Calibration(SensorId::kA3, kA3, 0.1);
  // A3's mount moved by 1' about its image-up axis since the calibration.
  const Mat3 R_a3_actual = DeckFromSensor(kA3) * ExpRotation(Vec3(0, 60.0 * kArcsecToRad, 0));
  const HeadFrame f1 = Observe(SensorId::kA1, 0, R_ship * a1.R_deck_from_sensor, 30, rng);
  const HeadFrame f2 = Observe(SensorId::kA2, 0, R_ship * a2.R_deck_from_sensor, 30, rng);
  const HeadFrame f3 = Observe(SensorId::kA3, 0, R_ship * R_a3_actual, 30, rng);
  FusionConfig config = TwoHeads();
  config.heads.push_back({SensorId::kA3, "a3.yaml"});
  const FusedAttitude fused = FuseHeads({{&f1, &a1, {}}, {&f2, &a2, {}}, {&f3, &a3, {}}}, config);
  ASSERT_EQ(fused.status, FusionStatus::kFused) << fused.reason;
  EXPECT_EQ(fused.HeadsUsedText(), "A1+A2");
  ASSERT_EQ(fused.heads.size(), 3u);
  EXPECT_FALSE(fused.heads[2].used);
  EXPECT_NE(fused.heads[2].reason.find("inconsistent"), std::string::npos) << fused.heads[2].reason;
  EXPECT_GT(fused.heads[2].chi2, config.consistency_chi2);
  EXPECT_LT(RotationAngleBetween(fused.R_dp_from_deck, R_ship) * kRadToArcsec, 5.0);
}

TEST(FuseHeads, TwoDisagreeingHeadsKeepTheReferenceHeadAndSaySo) {
  std::mt19937 rng(6);
  const Mat3 R_ship = Ship(10.0, 0.0, 0.0);
  const InstallationCalibration a1 = Calibration(SensorId::kA1, kA1, 0.1);
  const InstallationCalibration a2 = Calibration(SensorId::kA2, kA2, 0.1);
  const HeadFrame f1 = Observe(SensorId::kA1, 0, R_ship * a1.R_deck_from_sensor, 30, rng);
  const HeadFrame f2 = Observe(SensorId::kA2, 0, R_ship * a2.R_deck_from_sensor * ExpRotation(Vec3(0, 0, 2e-4)), 30, rng);
  const FusedAttitude fused = FuseHeads({{&f1, &a1, {}}, {&f2, &a2, {}}}, TwoHeads());
  EXPECT_EQ(fused.status, FusionStatus::kSingle);
  EXPECT_EQ(fused.HeadsUsedText(), "A1");
  EXPECT_NE(fused.reason.find("two heads: the first is kept"), std::string::npos) << fused.reason;
}

// Heads moving in their mounts (60" about A1's boresight, 50" about A2's, a few arcsec across)
// with the motion configured: the heads are combined by their own solutions' covariances
// (fusion.hpp WEIGHTING), the minimum-variance combination (here a little better than the star
// weights: the stars already say little about each boresight), and above all the covariance
// holds the motion; left unconfigured, the sigmas miss it by a factor of ten.
TEST(FuseHeads, AKnownMountMotionIsWeighedOutAndEntersTheCovariance) {
  const InstallationCalibration a1 = Calibration(SensorId::kA1, kA1), a2 = Calibration(SensorId::kA2, kA2);
  const Vec3 sigma1 = Vec3(60.0, 7.0, 6.0) * kArcsecToRad, sigma2 = Vec3(50.0, 5.0, 3.0) * kArcsecToRad;
  FusionConfig config = TwoHeads();
  config.consistency_chi2 = 1e12;  // unconfigured, the motion would leave A2 out as inconsistent
  std::mt19937 rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 error2[2] = {Vec3::Zero(), Vec3::Zero()};
  double z2[2] = {0.0, 0.0};
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    const Mat3 R_ship = Ship(0.9 * k, 2.0 * std::sin(0.1 * k), 5.0 * std::cos(0.07 * k));
    const Vec3 m1 = sigma1.cwiseProduct(Vec3(n(rng), n(rng), n(rng)));
    const Vec3 m2 = sigma2.cwiseProduct(Vec3(n(rng), n(rng), n(rng)));
    const HeadFrame f1 = Observe(SensorId::kA1, 0, R_ship * DeckFromSensor(kA1) * ExpRotation(m1), 30, rng);
    const HeadFrame f2 = Observe(SensorId::kA2, 0, R_ship * DeckFromSensor(kA2) * ExpRotation(m2), 30, rng);
    for (int known = 0; known < 2; ++known) {
      FusionHeadInput i1{&f1, &a1, {}}, i2{&f2, &a2, {}};
      if (known == 1) {
        i1.mount_covariance_sensor = sigma1.cwiseProduct(sigma1).asDiagonal();
        i2.mount_covariance_sensor = sigma2.cwiseProduct(sigma2).asDiagonal();
      }
      const FusedAttitude fused = FuseHeads({i1, i2}, config);
      ASSERT_EQ(fused.status, FusionStatus::kFused) << fused.reason;
      if (known == 1 && k == 0) {
        // The combination of the heads' own solutions (SolveHead: I_k^-1 + G_k each).
        const std::optional<HeadSolution> s1 = SolveHead(i1), s2 = SolveHead(i2);
        ASSERT_TRUE(s1 && s2);
        const Mat3 F1 = s1->covariance_deck.inverse(), F2 = s2->covariance_deck.inverse();
        EXPECT_TRUE(fused.covariance_deck.isApprox(Mat3((F1 + F2).inverse()), 1e-9));
        const Vec3 d1 = LogRotation(fused.R_dp_from_deck.transpose() * s1->R_dp_from_deck);
        const Vec3 d2 = LogRotation(fused.R_dp_from_deck.transpose() * s2->R_dp_from_deck);
        EXPECT_LT((F1 * d1 + F2 * d2).norm() / (F1 + F2).norm(), 1e-3 * kArcsecToRad);  // the weighted mean is zero about it
      }
      const Vec3 e = DeckError(fused.R_dp_from_deck, R_ship);
      error2[known] += e.cwiseProduct(e);
      z2[known] += e.dot(fused.covariance_deck.ldlt().solve(e)) / 3.0;
    }
  }
  const Vec3 unknown = (error2[0] / trials).cwiseSqrt() * kRadToArcsec, known = (error2[1] / trials).cwiseSqrt() * kRadToArcsec;
  std::cout << "[ info     ] RMS deck error, mount motion unconfigured " << unknown.transpose() << "\", configured "
            << known.transpose() << "\"; RMS z " << std::sqrt(z2[0] / trials) << ", " << std::sqrt(z2[1] / trials) << "\n";
  EXPECT_LT(known.norm(), unknown.norm());
  for (int a = 0; a < 3; ++a) EXPECT_LT(known[a], 1.05 * unknown[a]) << "axis " << a;
  EXPECT_GT(std::sqrt(z2[1] / trials), 0.8);
  EXPECT_LT(std::sqrt(z2[1] / trials), 1.25);
  EXPECT_GT(std::sqrt(z2[0] / trials), 2.0);  // unconfigured, its sigma misses the motion
}

TEST(MountAttitude, FollowsTheShipThroughTheMountInstallation) {
  std::mt19937 rng(7);
  const Mat3 R_ship = Ship(46.0, 0.5, -1.0);
  const InstallationCalibration a1 = Calibration(SensorId::kA1, kA1, 0.1);
  const InstallationCalibration a2 = Calibration(SensorId::kA2, kA2, 0.1);
  const HeadFrame f1 = Observe(SensorId::kA1, 0, R_ship * a1.R_deck_from_sensor, 30, rng);
  const HeadFrame f2 = Observe(SensorId::kA2, 0, R_ship * a2.R_deck_from_sensor, 30, rng);
  const FusedAttitude ship = FuseHeads({{&f1, &a1, {}}, {&f2, &a2, {}}}, TwoHeads());
  RadarMountConfig mount;
  mount.installation = {270.0, 10.0, 5.0};
  mount.sigma_arcsec = 3.0;
  const MountAttitude m = MountAttitudeFrom(ship, mount);
  const Mat3 R_deck_from_mount = DeckFromSensor(InstallationAnglesFromDeg(mount.installation));
  EXPECT_LT(RotationAngleBetween(m.R_dp_from_mount, ship.R_dp_from_deck * R_deck_from_mount), 1e-12);
  EXPECT_LT(RotationAngleBetween(MatrixFromEuler(m.angles.heading_rad, m.angles.pitch_rad, m.angles.roll_rad),
                                 m.R_dp_from_mount),
            1e-12);
  // The mount's covariance is the ship's in mount axes plus its own installation sigma.
  const Mat3 expected = R_deck_from_mount.transpose() * ship.covariance_deck * R_deck_from_mount +
                        std::pow(3.0 * kArcsecToRad, 2) * Mat3::Identity();
  EXPECT_LT((m.covariance_mount - expected).norm(), 1e-9 * expected.norm());
  EXPECT_GT(m.sigma_rad.minCoeff(), 3.0 * kArcsecToRad * 0.9);
}

// A ship rolling 5 deg with an 11 s period and pitching 1.5 deg / 7.3 s.
Mat3 RollingShip(double t_s) {
  const double w_roll = 2 * kPi / 11.0;
  const double w_pitch = 2 * kPi / 7.3;
  return Ship(120.0 + 0.4 * std::sin(2 * kPi * t_s / 15.0), 1.5 * std::sin(w_pitch * t_s), 5.0 * std::cos(w_roll * t_s));
}

std::int64_t Ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

TEST(AngularMotion, TheHistoryFitBringsAFrameToTheEpochWhileTheShipRolls) {
  AngularMotionModel model;
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0.0, 0.5 * kArcsecToRad);
  const double epoch = 10.0;
  const Mat3 info = Mat3::Identity() / std::pow(0.5 * kArcsecToRad, 2);
  for (double t = epoch - 0.6; t <= epoch + 1e-9; t += 0.05) {
    const Vec3 e(noise(rng), noise(rng), noise(rng));
    model.AddSample({0, Ns(t), RollingShip(t) * ExpRotation(e), info});
  }
  std::string why;
  const std::optional<MotionFit> fit = model.Fit(Ns(epoch), &why);
  ASSERT_TRUE(fit) << why;
  const DeckMotion motion = fit->Between(Ns(epoch - 0.05), Ns(epoch));
  const Mat3 truth = RollingShip(epoch).transpose() * RollingShip(epoch - 0.05);
  const double moved_arcsec = RotationAngleBetween(truth, Mat3::Identity()) * kRadToArcsec;
  const double error_arcsec = RotationAngleBetween(motion.R_deckto_from_deckfrom, truth) * kRadToArcsec;
  EXPECT_GT(moved_arcsec, 300.0);  // the ship turned by minutes of arc in 50 ms
  EXPECT_LT(error_arcsec, 2.0);
  EXPECT_GT(motion.covariance_deck.trace(), 0.0);
  EXPECT_EQ(fit->Between(Ns(epoch), Ns(epoch)).covariance_deck.norm(), 0.0);
}

TEST(AngularMotion, AHeadsConstantOffsetIsNotReadAsMotion) {
  // Two sources alternating at 20 Hz, the second offset by 1' (a head off its calibration).
  AngularMotionModel model;
  const Mat3 info = Mat3::Identity() / std::pow(0.5 * kArcsecToRad, 2);
  const Mat3 offset = ExpRotation(Vec3(0, 0, 60.0 * kArcsecToRad));
  const double epoch = 4.0;
  int k = 0;
  for (double t = epoch - 0.6; t <= epoch + 1e-9; t += 0.05, ++k) {
    const bool second = k % 2 == 1;
    model.AddSample({second ? 2u : 1u, Ns(t), RollingShip(t) * (second ? offset : Mat3::Identity()), info});
  }
  const std::optional<MotionFit> fit = model.Fit(Ns(epoch));
  ASSERT_TRUE(fit);
  const Mat3 truth = RollingShip(epoch).transpose() * RollingShip(epoch - 0.05);
  EXPECT_LT(RotationAngleBetween(fit->Between(Ns(epoch - 0.05), Ns(epoch)).R_deckto_from_deckfrom, truth) * kRadToArcsec, 0.2);
}

TEST(AngularMotion, GyroSamplesAreIntegratedOverTheGapWhileTheShipRolls) {
  AngularMotionModel model;
  const double epoch = 7.3;
  for (double t = epoch - 0.3; t <= epoch + 0.3; t += 0.01) {
    const double h = 1e-5;
    const Vec3 omega = LogRotation(RollingShip(t - h).transpose() * RollingShip(t + h)) / (2 * h);
    model.AddRate({Ns(t), omega, Mat3::Identity() * std::pow(1.0 * kArcsecToRad, 2)});
  }
  const std::optional<MotionFit> fit = model.Fit(Ns(epoch));
  ASSERT_TRUE(fit);
  const Mat3 truth = RollingShip(epoch).transpose() * RollingShip(epoch - 0.05);
  EXPECT_LT(RotationAngleBetween(fit->Between(Ns(epoch - 0.05), Ns(epoch)).R_deckto_from_deckfrom, truth) * kRadToArcsec,
            0.02);
  // White noise of 1"/s per sample at 100 Hz over 50 ms: about sqrt(5) * 0.01 s * 1"/s.
  const double sigma_arcsec = std::sqrt(fit->Between(Ns(epoch - 0.05), Ns(epoch)).covariance_deck(0, 0)) * kRadToArcsec;
  EXPECT_NEAR(sigma_arcsec, std::sqrt(5.0) * 0.01, 0.01);
}

TEST(AngularMotion, AFreshRateInputIsUsedAndAStaleOneIsNot) {
  MotionModelConfig config;
  config.max_rate_age_s = 0.1;
  AngularMotionModel model(config);
  const Vec3 omega(0.05, -0.01, 0.02);  // rad/s
  model.AddRate({Ns(1.0), omega, 1e-10 * Mat3::Identity()});
  const std::optional<MotionFit> fit = model.Fit(Ns(1.05));
  ASSERT_TRUE(fit);
  EXPECT_EQ(fit->source(), "gyro");
  const DeckMotion motion = fit->Between(Ns(1.0), Ns(1.05));
  EXPECT_LT(RotationAngleBetween(motion.R_deckto_from_deckfrom, ExpRotation(-0.05 * omega)), 1e-12);
  EXPECT_NEAR(motion.covariance_deck(0, 0), 0.05 * 0.05 * 1e-10, 1e-18);
  // And back: the inverse rotation.
  const DeckMotion back = fit->Between(Ns(1.05), Ns(1.0));
  EXPECT_LT(RotationAngleBetween(back.R_deckto_from_deckfrom, ExpRotation(0.05 * omega)), 1e-12);
  std::string why;
  EXPECT_FALSE(model.Fit(Ns(1.5), &why));  // stale, and no history
  EXPECT_NE(why.find("no angular rate"), std::string::npos);
}

// Two heads 50 ms apart at 10 Hz on a rolling ship, through the engine.
struct RollingRun {
  FusionConfig config = TwoHeads();
  InstallationCalibration a1 = Calibration(SensorId::kA1, kA1, 0.05);
  InstallationCalibration a2 = Calibration(SensorId::kA2, kA2, 0.05);
  Mat3 R_a2_actual = DeckFromSensor(kA2);
  std::mt19937 rng{9};

  // Frames of A1 at k/10 s and A2 at k/10 - 0.05 s.
  std::vector<HeadFrame> Frames(int k, bool with_a1 = true, bool with_a2 = true) {
    std::vector<HeadFrame> frames;
    const double t1 = 0.1 * k;
    const double t2 = t1 - 0.05;
    if (with_a1) frames.push_back(Observe(SensorId::kA1, Ns(t1), RollingShip(t1) * DeckFromSensor(kA1), 30, rng));
    if (with_a2) frames.push_back(Observe(SensorId::kA2, Ns(t2), RollingShip(t2) * R_a2_actual, 30, rng));
    return frames;
  }
};

TEST(FusionEngine, TimeSkewedHeadsOnARollingShipAreAlignedHonestly) {
  RollingRun run;
  FusionEngine engine(run.config);
  ASSERT_TRUE(engine.SetCalibration(run.a1));
  ASSERT_TRUE(engine.SetCalibration(run.a2));
  double z2 = 0.0;
  int fused = 0;
  double worst_arcsec = 0.0;
  for (int k = 1; k <= 120; ++k) {
    const FusionEpoch epoch = engine.Fuse(run.Frames(k));
    if (k < 10) continue;  // the history settles
    ASSERT_EQ(epoch.ship.status, FusionStatus::kFused) << k << ": " << epoch.ship.reason;
    EXPECT_EQ(epoch.ship.epoch_head, SensorId::kA1);
    const Vec3 e = DeckError(epoch.ship.R_dp_from_deck, RollingShip(0.1 * k));
    z2 += e.dot(epoch.ship.covariance_deck.ldlt().solve(e)) / 3.0;
    worst_arcsec = std::max(worst_arcsec, e.norm() * kRadToArcsec);
    ++fused;
  }
  EXPECT_LT(worst_arcsec, 6.0);  // unaligned, A2's frame would be minutes of arc off
  const double rms_z = std::sqrt(z2 / fused);
  EXPECT_GT(rms_z, 0.7);
  EXPECT_LT(rms_z, 1.4);
}

// Stamps off by N(0, 3 ms) per head and frame on the rolling ship: with timestamp_sigma_s
// the fused covariance holds the omega dt error (honest against the truth at the stamped
// epoch); without it the errors are many sigma.
TEST(FusionEngine, UncertainTimeStampsEnterTheCovariance) {
  auto run_with = [](double sigma_t) {
    RollingRun run;
    for (FusionHeadConfig& head : run.config.heads) head.timestamp_sigma_s = sigma_t;
    FusionEngine engine(run.config);
    EXPECT_TRUE(engine.SetCalibration(run.a1));
    EXPECT_TRUE(engine.SetCalibration(run.a2));
    std::mt19937 clock_rng(31);
    std::normal_distribution<double> jitter(0.0, 0.003);
    double z2 = 0.0;
    int fused = 0;
    for (int k = 1; k <= 150; ++k) {
      // A gyro (the bundled at-sea setup): the true deck rate every 10 ms, tiny noise. (With the
      // attitude history alone, jittered stamps also corrupt the motion fit: not modelled.)
      for (int j = -10; j <= 0; ++j) {
        const double t = 0.1 * k + 0.01 * j;
        const Vec3 omega_deck = LogRotation(Mat3(RollingShip(t).transpose() * RollingShip(t + 1e-4))) / 1e-4;
        engine.AddAngularRate({Ns(t), omega_deck, 1e-14 * Mat3::Identity()});
      }
      std::vector<HeadFrame> frames = run.Frames(k);
      for (HeadFrame& frame : frames) frame.utc_unix_ns += static_cast<std::int64_t>(std::llround(jitter(clock_rng) * 1e9));
      const FusionEpoch epoch = engine.Fuse(frames);
      if (k < 10 || epoch.ship.status != FusionStatus::kFused) continue;
      // The truth at the stamped epoch: what a consumer of this attitude takes it for.
      const Vec3 e = DeckError(epoch.ship.R_dp_from_deck, RollingShip(static_cast<double>(epoch.ship.epoch_unix_ns) * 1e-9));
      z2 += e.dot(epoch.ship.covariance_deck.ldlt().solve(e)) / 3.0;
      ++fused;
    }
    return std::make_pair(std::sqrt(z2 / std::max(fused, 1)), fused);
  };
  const auto [honest, fused_honest] = run_with(0.003);
  const auto [ignored, fused_ignored] = run_with(0.0);
  std::cout << "[ info     ] RMS z with the stamp sigma " << honest << " (" << fused_honest << " fused), without "
            << ignored << " (" << fused_ignored << " fused; A2 mostly left out as inconsistent)\n";
  EXPECT_GT(fused_honest, 130);
  EXPECT_GT(honest, 0.7);
  EXPECT_LT(honest, 1.4);
  EXPECT_GT(ignored, 2.0);
  EXPECT_LT(fused_ignored, fused_honest);
}

TEST(FusionEngine, DegradesToOneHeadThenNoneAndRecovers) {
  RollingRun run;
  FusionEngine engine(run.config);
  engine.SetCalibration(run.a1);
  engine.SetCalibration(run.a2);
  for (int k = 1; k <= 10; ++k) engine.Fuse(run.Frames(k));
  // A2 missing: A1 alone.
  FusionEpoch epoch = engine.Fuse(run.Frames(11, true, false));
  EXPECT_EQ(epoch.ship.status, FusionStatus::kSingle);
  EXPECT_EQ(epoch.ship.HeadsUsedText(), "A1");
  EXPECT_EQ(epoch.ship.heads[1].reason, "missing");
  EXPECT_EQ(epoch.ship.reason, "A2 missing");  // the epoch's reason says why it is single
  // A1 missing: the epochs come from A2.
  epoch = engine.Fuse(run.Frames(12, false, true));
  EXPECT_EQ(epoch.ship.status, FusionStatus::kSingle);
  EXPECT_EQ(epoch.ship.epoch_head, SensorId::kA2);
  // Nothing: invalid, with no mount attitudes.
  epoch = engine.Fuse({});
  EXPECT_EQ(epoch.ship.status, FusionStatus::kInvalid);
  EXPECT_TRUE(epoch.mounts.empty());
  // A head without stars (its frame failed) is reported, the other fuses alone.
  std::vector<HeadFrame> frames = run.Frames(13);
  frames[1].stars.clear();
  epoch = engine.Fuse(frames);
  EXPECT_EQ(epoch.ship.status, FusionStatus::kSingle);
  EXPECT_EQ(epoch.ship.heads[1].reason, "0 stars < 4");
  // Both back: fused again.
  epoch = engine.Fuse(run.Frames(14));
  EXPECT_EQ(epoch.ship.status, FusionStatus::kFused) << epoch.ship.reason;
  EXPECT_EQ(epoch.mounts.size(), run.config.radar_mounts.size());
}

TEST(FusionEngine, AHeadTooFarFromTheEpochIsNotUsed) {
  RollingRun run;
  run.config.max_skew_s = 0.03;
  FusionEngine engine(run.config);
  engine.SetCalibration(run.a1);
  engine.SetCalibration(run.a2);
  const FusionEpoch epoch = engine.Fuse(run.Frames(5));
  EXPECT_EQ(epoch.ship.status, FusionStatus::kSingle);
  EXPECT_NE(epoch.ship.heads[1].reason.find("skew -0.050 s beyond 0.030 s"), std::string::npos)
      << epoch.ship.heads[1].reason;
}

TEST(HeadAlignmentMonitor, AHeadOneArcminuteOffItsCalibrationIsAlarmedAndAGoodOneIsNot) {
  for (const bool shifted : {false, true}) {
    RollingRun run;
    // A2's mount has turned by 1' about its image-right axis since the calibration.
    if (shifted) run.R_a2_actual = DeckFromSensor(kA2) * ExpRotation(Vec3(0, 0, 60.0 * kArcsecToRad));
    FusionEngine engine(run.config);
    engine.SetCalibration(run.a1);
    engine.SetCalibration(run.a2);
    FusionEpoch epoch;
    for (int k = 1; k <= 100; ++k) epoch = engine.Fuse(run.Frames(k));
    ASSERT_EQ(epoch.alignment.size(), 1u);
    const HeadPairAlignment& pair = epoch.alignment[0];
    EXPECT_EQ(pair.alarm, shifted) << pair.reason;
    if (shifted) {
      EXPECT_NEAR(pair.mean_rad.z() * kRadToArcsec, 60.0, 4.0 * pair.sigma_rad.z() * kRadToArcsec + 1.0);
      // The consistency test left A2 out as well.
      EXPECT_EQ(epoch.ship.status, FusionStatus::kSingle) << epoch.ship.reason;
    } else {
      EXPECT_LT(pair.angle_arcsec, 10.0);
    }
  }
}

}  // namespace
}  // namespace astrodeck
