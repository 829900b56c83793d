// Wire <-> core conversions (astrodeck/dds/convert.hpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <ctime>

#include "astrodeck/dds/convert.hpp"
#include "astrodeck/testing/rotation_matchers.hpp"

namespace astrodeck::dds {
namespace {

TEST(QuaternionConversion, WritesScalarFirst) {
  const Quat q(0.1, 0.2, 0.3, 0.4);  // Eigen: (w, x, y, z)
  const msg::Quaternion m = MsgFromQuat(q);
  EXPECT_EQ(m.w(), 0.1);
  EXPECT_EQ(m.x(), 0.2);
  EXPECT_EQ(m.y(), 0.3);
  EXPECT_EQ(m.z(), 0.4);
}

TEST(QuaternionConversion, RoundTripIsExactAndKeepsSign) {
  // Not normalised and w < 0: the conversion must copy, not canonicalise.
  const Quat q(-0.7071067811865476, 0.1234567890123, -0.5, 0.3333333333333333);
  const Quat back = QuatFromMsg(MsgFromQuat(q));
  EXPECT_EQ(back.w(), q.w());
  EXPECT_EQ(back.x(), q.x());
  EXPECT_EQ(back.y(), q.y());
  EXPECT_EQ(back.z(), q.z());
}

TEST(QuaternionConversion, MessageRotatesAsHamiltonQuaternion) {
  // q_dp_from_sensor for +90 deg about Z (Hamilton): sensor X maps to DP Y.
  msg::Quaternion m;
  m.w(std::sqrt(0.5));
  m.x(0.0);
  m.y(0.0);
  m.z(std::sqrt(0.5));
  const Vec3 v_dp = QuatFromMsg(m).toRotationMatrix() * Vec3::UnitX();
  EXPECT_NEAR(v_dp.x(), 0.0, 1e-15);
  EXPECT_NEAR(v_dp.y(), 1.0, 1e-15);
  EXPECT_NEAR(v_dp.z(), 0.0, 1e-15);
}

TEST(MatrixConversion, IsRowMajor) {
  Mat3 m;
  m << 1, 2, 3,
       4, 5, 6,
       7, 8, 9;
  const std::array<double, 9> a = RowMajorFromMat3(m);
  for (std::size_t i = 0; i < 9; ++i) EXPECT_EQ(a[i], static_cast<double>(i + 1)) << i;
  const Mat3 back = Mat3FromRowMajor({1, 2, 3, 4, 5, 6, 7, 8, 9});
  EXPECT_EQ(back(0, 1), 2.0);  // row 0, column 1
  EXPECT_EQ(back(1, 0), 4.0);
  EXPECT_EQ(back(2, 1), 8.0);
}

TEST(MatrixConversion, CovarianceRoundTripIsExact) {
  // Deliberately not symmetric: the conversion must not symmetrise or transpose.
  Mat3 cov;
  cov << 1.1e-10, 2.3e-12, -4.7e-13,
         2.9e-12, 3.7e-11, 5.3e-14,
         -6.1e-13, 7.9e-14, 8.3e-9;
  const Mat3 back = Mat3FromRowMajor(RowMajorFromMat3(cov));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(back(r, c), cov(r, c)) << r << "," << c;
  }
}

TEST(VectorConversion, RoundTripIsExact) {
  const Vec3 v(0.1, -0.7, 0.7071067811865476);
  const std::array<double, 3> a = ArrayFromVec3(v);
  EXPECT_EQ(a[0], 0.1);
  EXPECT_EQ(a[1], -0.7);
  EXPECT_EQ(a[2], 0.7071067811865476);
  EXPECT_EQ(Vec3FromArray(a), v);
}

TEST(AngleConversion, ShipAttitudeDegreesBecomeRadians) {
  msg::ShipAttitude m;
  m.heading_deg(90.0);
  m.pitch_deg(-45.0);
  m.roll_deg(180.0);
  const ShipAttitudeAngles a = ShipAttitudeAnglesFromMsg(m);
  EXPECT_NEAR(a.heading_rad, kPi / 2, 1e-15);
  EXPECT_NEAR(a.pitch_rad, -kPi / 4, 1e-15);
  EXPECT_NEAR(a.roll_rad, kPi, 1e-15);
}

TEST(AngleConversion, ShipAttitudeRoundTripKeepsEachAngleInItsField) {
  const ShipAttitudeAngles a{1.1, -0.2, 0.03};
  msg::ShipAttitude m;
  SetAngles(a, &m);
  EXPECT_NEAR(m.heading_deg(), 1.1 * kRadToDeg, 1e-12);
  EXPECT_NEAR(m.pitch_deg(), -0.2 * kRadToDeg, 1e-12);
  EXPECT_NEAR(m.roll_deg(), 0.03 * kRadToDeg, 1e-12);
  const ShipAttitudeAngles back = ShipAttitudeAnglesFromMsg(m);
  EXPECT_NEAR(back.heading_rad, a.heading_rad, 1e-15);
  EXPECT_NEAR(back.pitch_rad, a.pitch_rad, 1e-15);
  EXPECT_NEAR(back.roll_rad, a.roll_rad, 1e-15);
}

TEST(AngleConversion, ReferenceAttitudeRoundTrip) {
  const ShipAttitudeAngles a{6.0, 0.001, -0.002};
  msg::ReferenceAttitude m;
  SetAngles(a, &m);
  const ShipAttitudeAngles back = ShipAttitudeAnglesFromMsg(m);
  EXPECT_NEAR(back.heading_rad, a.heading_rad, 1e-15);
  EXPECT_NEAR(back.pitch_rad, a.pitch_rad, 1e-15);
  EXPECT_NEAR(back.roll_rad, a.roll_rad, 1e-15);
}

TEST(AngleConversion, RadarMountRoundTrip) {
  const ShipAttitudeAngles a{3.0, 0.25, -1.5};
  msg::RadarMountAttitude m;
  SetAngles(a, &m);
  EXPECT_NEAR(m.heading_deg(), 3.0 * kRadToDeg, 1e-12);
  const ShipAttitudeAngles back = MountAttitudeAnglesFromMsg(m);
  EXPECT_NEAR(back.heading_rad, a.heading_rad, 1e-15);
  EXPECT_NEAR(back.pitch_rad, a.pitch_rad, 1e-15);
  EXPECT_NEAR(back.roll_rad, a.roll_rad, 1e-15);
}

TEST(AngleConversion, InstallationAndReferenceAnglesAreSeparateFields) {
  msg::InstallationCalibration m;
  const InstallationAngles installation{185.0 * kDegToRad, 40.0 * kDegToRad, -0.5 * kDegToRad};
  const ShipAttitudeAngles reference{271.0 * kDegToRad, 0.1 * kDegToRad, -0.2 * kDegToRad};
  SetAngles(installation, &m);
  SetReferenceAngles(reference, &m);

  EXPECT_NEAR(m.azimuth_deg(), 185.0, 1e-12);
  EXPECT_NEAR(m.elevation_deg(), 40.0, 1e-12);
  EXPECT_NEAR(m.roll_deg(), -0.5, 1e-12);
  EXPECT_NEAR(m.reference_heading_deg(), 271.0, 1e-12);
  EXPECT_NEAR(m.reference_pitch_deg(), 0.1, 1e-12);
  EXPECT_NEAR(m.reference_roll_deg(), -0.2, 1e-12);

  const InstallationAngles i = InstallationAnglesFromMsg(m);
  EXPECT_NEAR(i.azimuth_rad, installation.azimuth_rad, 1e-15);
  EXPECT_NEAR(i.elevation_rad, installation.elevation_rad, 1e-15);
  EXPECT_NEAR(i.roll_rad, installation.roll_rad, 1e-15);
  const ShipAttitudeAngles r = ReferenceAnglesFromMsg(m);
  EXPECT_NEAR(r.heading_rad, reference.heading_rad, 1e-15);
  EXPECT_NEAR(r.pitch_rad, reference.pitch_rad, 1e-15);
  EXPECT_NEAR(r.roll_rad, reference.roll_rad, 1e-15);
}

// The wire forms agree with core's frame conventions: a message built from a core rotation
// decodes, through either its quaternion or its angles, to the same rotation.
TEST(CoreAgreement, ShipAttitudeQuaternionAndAnglesDescribeOneRotation) {
  const ShipAttitudeAngles angles{271.25 * kDegToRad, 1.5 * kDegToRad, -3.25 * kDegToRad};
  const Mat3 R_dp_from_deck = DpFromDeck(angles);
  msg::ShipAttitude m;
  m.q_dp_from_deck(MsgFromQuat(Quat(R_dp_from_deck)));
  SetAngles(angles, &m);

  const Mat3 from_q = QuatFromMsg(m.q_dp_from_deck()).toRotationMatrix();
  const Mat3 from_angles = DpFromDeck(ShipAttitudeAnglesFromMsg(m));
  EXPECT_THAT(from_q, astrodeck::testing::RotationNear(R_dp_from_deck, 1e-6));
  EXPECT_THAT(from_angles, astrodeck::testing::RotationNear(R_dp_from_deck, 1e-6));
}

TEST(CoreAgreement, InstallationMatrixIsStoredRowMajor) {
  // A transposed (column-major) store would decode to the inverse rotation.
  const InstallationAngles angles{185.0 * kDegToRad, 40.0 * kDegToRad, 2.0 * kDegToRad};
  msg::InstallationCalibration m;
  m.R_deck_from_sensor(RowMajorFromMat3(DeckFromSensor(angles)));
  SetAngles(angles, &m);

  EXPECT_EQ(m.R_deck_from_sensor()[1], DeckFromSensor(angles)(0, 1));
  EXPECT_THAT(Mat3FromRowMajor(m.R_deck_from_sensor()),
              astrodeck::testing::RotationNear(DeckFromSensor(InstallationAnglesFromMsg(m)),
                                               1e-6));
}

TEST(TimeConversion, SystemClockRoundTripKeepsNanoseconds) {
  const std::int64_t ns = 1'700'000'000'123'456'789LL;
  EXPECT_EQ(UtcUnixNsFromSystemClock(SystemClockFromUtcUnixNs(ns)), ns);
  EXPECT_EQ(UtcUnixNsFromSystemClock(SystemClockFromUtcUnixNs(-1)), -1);
}

TEST(TimeConversion, CountsFromTheUnixEpochInUtc) {
  // 2013-03-15T00:00:00Z (the paper's dock date) is 1363305600 POSIX seconds.
  const std::int64_t ns = 1'363'305'600LL * 1'000'000'000LL;
  const std::time_t t = std::chrono::system_clock::to_time_t(SystemClockFromUtcUnixNs(ns));
  std::tm utc{};
  ASSERT_NE(gmtime_r(&t, &utc), nullptr);
  EXPECT_EQ(utc.tm_year + 1900, 2013);
  EXPECT_EQ(utc.tm_mon + 1, 3);
  EXPECT_EQ(utc.tm_mday, 15);
  EXPECT_EQ(utc.tm_hour, 0);
  EXPECT_EQ(utc.tm_sec, 0);
}

TEST(CalibrationConversion, RoundTripKeepsTheMatrixSigmasAndEffectiveFrames) {
  InstallationCalibration c;
  c.sensor = SensorId::kA2;
  c.angles = {274.9246 * kDegToRad, 35.1031 * kDegToRad, 0.0789 * kDegToRad};
  c.R_deck_from_sensor = DeckFromSensor(c.angles);
  c.std_arcsec = {6.29, 2.34, 39.6};
  c.sigma_arcsec = {3.7, 1.36, 22.2};
  c.covariance_sensor = Vec3(1e-8, 2e-10, 3e-10).asDiagonal();
  c.frames_used = 120;
  c.frames_rejected = 1;
  c.stars_used = 5580;
  c.effective_frames = {2.9, 3.0, 3.05};
  c.reference_sigma_heading_arcsec = 2.5;
  c.reference_sigma_level_arcsec = 0.8;
  c.reference_attitude = {46.474586111 * kDegToRad, 0.0, 0.0};
  c.refraction_model = RefractionModel::kPaper;
  const InstallationCalibration back = CalibrationFromMsg(CalibrationMsg(c, 1363352400000000000LL));
  EXPECT_EQ(back.sensor, SensorId::kA2);
  EXPECT_EQ(back.R_deck_from_sensor, c.R_deck_from_sensor);
  EXPECT_EQ(back.covariance_sensor, c.covariance_sensor);
  EXPECT_EQ(back.sigma_arcsec.roll, 22.2);
  EXPECT_EQ(back.stars_used, 5580);
  EXPECT_EQ(back.effective_frames.azimuth, 2.9);
  EXPECT_EQ(back.effective_frames.roll, 3.05);
  EXPECT_EQ(back.reference_sigma_heading_arcsec, 2.5);
  EXPECT_EQ(back.reference_sigma_level_arcsec, 0.8);
  EXPECT_EQ(back.refraction_model, RefractionModel::kPaper);
}

TEST(LiveInputConversion, PositionWeatherAndReferenceRoundTrip) {
  const SiteConfig site{31.9012345678, 120.2612345678, 5.25};
  const msg::ShipPosition position = ShipPositionMsg(3, 1363352400123456789LL, site, Vec3(1.5, -2.5, 0.25));
  EXPECT_EQ(position.source_id(), 3u);
  EXPECT_EQ(position.utc_unix_ns(), 1363352400123456789LL);
  EXPECT_EQ(position.velocity_north_mps(), 1.5);
  EXPECT_EQ(position.velocity_east_mps(), -2.5);
  EXPECT_EQ(position.velocity_up_mps(), 0.25);
  const SiteConfig site_back = SiteFromMsg(position);
  EXPECT_EQ(site_back.latitude_deg, site.latitude_deg);
  EXPECT_EQ(site_back.longitude_deg, site.longitude_deg);
  EXPECT_EQ(site_back.height_m, site.height_m);

  WeatherConfig weather;
  weather.temperature_c = -3.25;
  weather.pressure_hpa = 1002.5;
  weather.relative_humidity = 0.875;
  const msg::Weather w = WeatherMsg(7, 1363352400000000000LL, weather);
  EXPECT_EQ(w.station_id(), 7u);
  WeatherConfig defaults;
  defaults.max_age_s = 42.0;  // not on the wire: kept from the defaults
  const WeatherConfig weather_back = WeatherFromMsg(w, defaults);
  EXPECT_EQ(weather_back.temperature_c, -3.25);
  EXPECT_EQ(weather_back.pressure_hpa, 1002.5);
  EXPECT_EQ(weather_back.relative_humidity, 0.875);
  EXPECT_EQ(weather_back.max_age_s, 42.0);

  const ShipAttitudeAngles reference{46.474586111 * kDegToRad, -0.01 * kDegToRad, 0.02 * kDegToRad};
  const msg::ReferenceAttitude r = ReferenceAttitudeMsg(1, 1363352400000000000LL, reference);
  EXPECT_NEAR(r.heading_deg(), 46.474586111, 1e-12);
  const ShipAttitudeAngles reference_back = ShipAttitudeAnglesFromMsg(r);
  EXPECT_NEAR(reference_back.pitch_rad, reference.pitch_rad, 1e-17);
  EXPECT_NEAR(reference_back.roll_rad, reference.roll_rad, 1e-17);
}

TEST(TimeConversion, NowMatchesSystemClock) {
  const std::int64_t before = UtcUnixNsFromSystemClock(std::chrono::system_clock::now());
  const std::int64_t now = NowUtcUnixNs();
  const std::int64_t after = UtcUnixNsFromSystemClock(std::chrono::system_clock::now());
  EXPECT_LE(before, now);
  EXPECT_LE(now, after);
}

}  // namespace
}  // namespace astrodeck::dds

namespace astrodeck::dds {
namespace {

TEST(FusionConversion, StarObservationsBecomeAHeadFrameAndBadStarsAreLeftOut) {
  msg::StarObservations m;
  m.sensor_id(2);
  m.utc_unix_ns(1732111200000000000LL);
  m.exposure_s(0.05);
  msg::StarObservation good;
  good.catalog_id(32349);
  good.w_sensor({1.0, 0.0, 0.0});
  good.v_dp({0.0, 1.0, 0.0});
  good.weight(1.0 / (2e-5 * 2e-5));
  msg::StarObservation no_weight = good;
  no_weight.weight(0.0);
  msg::StarObservation not_unit = good;
  not_unit.w_sensor({2.0, 0.0, 0.0});
  msg::StarObservation trail = good;  // along +Z, 5x worse along than across
  trail.along_sensor({0.0, 0.0, 1.0});
  trail.along_weight(good.weight() / 25.0);
  msg::StarObservation trail_not_tangent = trail;
  trail_not_tangent.along_sensor({1.0, 0.0, 0.0});
  msg::StarObservation trail_better_along = trail;
  trail_better_along.along_weight(2.0 * good.weight());
  m.stars({good, no_weight, not_unit, trail, trail_not_tangent, trail_better_along});
  const HeadFrame frame = HeadFrameFromMsg(m);
  EXPECT_EQ(frame.head, SensorId::kA2);
  EXPECT_EQ(frame.exposure_s, 0.05);
  ASSERT_EQ(frame.stars.size(), 2u);
  EXPECT_EQ(frame.stars[0].hip, 32349u);
  EXPECT_NEAR(frame.stars[0].sigma_rad, 2e-5, 1e-15);
  EXPECT_EQ(frame.stars[0].sigma_along_rad, 0.0);
  EXPECT_NEAR(frame.stars[1].sigma_rad, 2e-5, 1e-15);
  EXPECT_NEAR(frame.stars[1].sigma_along_rad, 1e-4, 1e-15);
  EXPECT_EQ(frame.stars[1].along_sensor, Vec3::UnitZ());
}

TEST(FusionConversion, AnInvalidFusedAttitudeCarriesNoAttitudeAndTheHeadsAreAMask) {
  FusedAttitude fused;
  fused.epoch_unix_ns = 5;
  msg::ShipAttitude m = FusedShipAttitudeMsg(fused);
  EXPECT_EQ(m.source_id(), msg::SOURCE_ID_FUSED);
  EXPECT_EQ(m.status(), msg::SOLUTION_NO_SOLUTION);
  EXPECT_EQ(m.q_dp_from_deck().w(), 1.0);
  EXPECT_EQ(m.heading_deg(), 0.0);
  fused.status = FusionStatus::kFused;
  fused.R_dp_from_deck = DpFromDeck({1.0, 0.01, -0.02});
  fused.heads = {{SensorId::kA1, true, "used", 0.0, 30, 0.0}, {SensorId::kA3, true, "used", 0.0, 20, 0.0},
                 {SensorId::kA2, false, "missing", 0.0, 0, 0.0}};
  fused.stars_used = 50;
  m = FusedShipAttitudeMsg(fused);
  EXPECT_EQ(m.status(), msg::SOLUTION_OK);
  EXPECT_EQ(m.heads_used_mask(), 0b101u);
  EXPECT_EQ(m.stars_used(), 50u);
  EXPECT_NEAR(m.heading_deg(), 1.0 * kRadToDeg, 1e-9);
}

TEST(FusionConversion, AngularRateRoundTrip) {
  AngularRateSample rate;
  rate.utc_unix_ns = 123456789;
  rate.omega_deck = Vec3(0.01, -0.02, 0.03);
  rate.covariance_deck = 4e-12 * Mat3::Identity();
  const AngularRateSample back = AngularRateFromMsg(AngularRateMsg(1, rate));
  EXPECT_EQ(back.utc_unix_ns, rate.utc_unix_ns);
  EXPECT_EQ(back.omega_deck, rate.omega_deck);
  EXPECT_NEAR(back.covariance_deck(1, 1), 4e-12, 1e-24);
}

}  // namespace
}  // namespace astrodeck::dds
