// Two real processes, two real participants: this test publishes one sample of every
// message type, astrodeck_dds_echo (a child process) republishes each on "echo/<topic>", and
// the test compares what comes back field by field. Every field carries a distinct,
// non-default value, so a dropped, swapped or truncated field fails.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"
#include "test_support.hpp"

namespace astrodeck::dds {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

// Discovery over shared memory takes well under a second; these leave room for a loaded CI.
constexpr milliseconds kMatchTimeout = seconds(10);
constexpr milliseconds kEchoTimeout = seconds(10);

// --- samples --------------------------------------------------------------------------------

std::array<double, 9> Nine(double base) {
  std::array<double, 9> a{};
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = base + 0.125 * static_cast<double>(i) - 1.0;
  return a;
}

msg::Quaternion Q(double w, double x, double y, double z) {
  msg::Quaternion q;
  q.w(w);
  q.x(x);
  q.y(y);
  q.z(z);
  return q;
}

msg::RawImage MakeRawImage() {
  msg::RawImage m;
  m.sensor_id(msg::SENSOR_ID_A2);
  m.frame_seq(0x0123456789ABCDEFULL);  // > 32 bits: catches truncation
  m.utc_unix_ns(1'700'000'000'123'456'789LL);
  m.exposure_s(0.0375);
  m.width(1024);
  m.height(1024);
  m.encoding(msg::ENCODING_MONO16);
  // 2 MiB of pixels that differ byte to byte (a multiplicative hash), so reordered or lost
  // fragments change the content.
  m.data().resize(std::size_t{1024} * 1024 * 2);
  for (std::size_t i = 0; i < m.data().size(); ++i) {
    m.data()[i] = static_cast<std::uint8_t>((i * 2654435761U) >> 13);
  }
  return m;
}

msg::StarObservation MakeStar(int k) {
  const double d = static_cast<double>(k);
  msg::StarObservation s;
  s.catalog_id(32349U + static_cast<std::uint32_t>(k));
  s.w_sensor({0.99 - 0.01 * d, 0.1 + 0.001 * d, -0.05 - 0.002 * d});
  s.v_dp({0.3 + 0.01 * d, 0.6 - 0.003 * d, -0.7 + 0.004 * d});
  s.weight(2.0e9 + d);
  s.along_sensor({0.0, 0.6 + 0.01 * d, -0.8});
  s.along_weight(1.0e8 + d);
  s.column_px(511.25 + d);
  s.row_px(-3.5 + 2.0 * d);  // sub-pixel, negative: just off the top edge
  s.magnitude(-1.46 + 0.5 * d);
  s.refraction_arcsec(57.3 + 0.25 * d);
  return s;
}

msg::StarObservations MakeStarObservations() {
  msg::StarObservations m;
  m.sensor_id(msg::SENSOR_ID_A1);
  m.frame_seq(4'000'000'001ULL);
  m.utc_unix_ns(1'700'000'001'000'000'001LL);
  for (int k = 0; k < 17; ++k) m.stars().push_back(MakeStar(k));
  return m;
}

msg::SensorAttitude MakeSensorAttitude() {
  msg::SensorAttitude m;
  m.sensor_id(msg::SENSOR_ID_A2);
  m.frame_seq(77ULL);
  m.utc_unix_ns(-1'000'000'007LL);  // before 1970: the type is signed
  m.status(msg::ATTITUDE_DEGRADED);
  m.mode(msg::MODE_TRACKING);
  m.q_dp_from_sensor(Q(0.5, -0.5, 0.5, -0.5));
  m.covariance_sensor(Nine(1.0e-10));
  m.detected(41);
  m.identified(23);
  m.residual_rms_arcsec(3.25);
  m.sigma_cross_arcsec(1.5);
  m.sigma_roll_arcsec(19.75);
  return m;
}

msg::InstallationCalibration MakeInstallationCalibration() {
  msg::InstallationCalibration m;
  m.sensor_id(msg::SENSOR_ID_A1);
  m.R_deck_from_sensor(Nine(0.33));
  m.azimuth_deg(185.0123);
  m.elevation_deg(40.0456);
  m.roll_deg(-0.0789);
  m.std_arcsec({2.1, 2.2, 12.3});
  m.sigma_arcsec({0.31, 0.32, 1.33});
  m.frames_used(600);
  m.frames_rejected(12);
  m.stars_used(13'457);
  m.effective_frames({3.1, 2.9, 3.25});
  m.span_start_utc_unix_ns(1'700'000'100'000'000'000LL);
  m.span_end_utc_unix_ns(1'700'000'700'000'000'001LL);
  m.computed_utc_unix_ns(1'700'000'701'999'999'999LL);
  m.refraction_model(msg::REFRACTION_ERFA);
  m.reference_heading_deg(271.5);
  m.reference_pitch_deg(0.0625);
  m.reference_roll_deg(-0.1875);
  return m;
}

msg::ShipAttitude MakeShipAttitude() {
  msg::ShipAttitude m;
  m.source_id(msg::SOURCE_ID_FUSED);
  m.utc_unix_ns(1'700'000'002'500'000'000LL);
  m.q_dp_from_deck(Q(0.9, 0.1, -0.3, 0.2));
  m.heading_deg(359.999);
  m.pitch_deg(-1.25);
  m.roll_deg(2.5);
  m.covariance_deck(Nine(4.0e-11));
  m.status(msg::SOLUTION_STALE);
  return m;
}

msg::RadarMountAttitude MakeRadarMountAttitude() {
  msg::RadarMountAttitude m;
  m.mount_id(2);
  m.utc_unix_ns(1'700'000'003'000'000'003LL);
  m.q_dp_from_mount(Q(-0.1, 0.7, 0.7, 0.1));
  m.heading_deg(90.5);
  m.pitch_deg(3.75);
  m.roll_deg(-4.125);
  m.covariance_mount(Nine(7.0e-11));
  m.status(msg::SOLUTION_DEGRADED);
  return m;
}

msg::ShipPosition MakeShipPosition() {
  msg::ShipPosition m;
  m.source_id(5);
  m.utc_unix_ns(1'700'000'004'000'000'004LL);
  m.latitude_deg(31.9012345678);
  m.longitude_deg(120.2612345678);
  m.height_m(5.125);
  m.velocity_north_mps(-3.5);
  m.velocity_east_mps(7.25);
  m.velocity_up_mps(0.0625);
  return m;
}

msg::Weather MakeWeather() {
  msg::Weather m;
  m.station_id(3);
  m.utc_unix_ns(1'700'000'005'000'000'005LL);
  m.temperature_c(-11.1);
  m.pressure_hpa(1021.7);
  m.relative_humidity(0.55);
  return m;
}

// A full series (the wire's bound of 800 days), observed then predicted.
msg::EarthOrientationSeries MakeEarthOrientationSeries() {
  msg::EarthOrientationSeries m;
  m.source_id(2);
  m.utc_unix_ns(1'700'000'006'000'000'006LL);
  std::vector<msg::EarthOrientationDay> days(800);
  for (std::size_t i = 0; i < days.size(); ++i) {
    days[i].mjd_utc(60000.0 + static_cast<double>(i));
    days[i].xp_arcsec(0.1 + 1e-4 * static_cast<double>(i));
    days[i].yp_arcsec(0.3 - 1e-4 * static_cast<double>(i));
    days[i].dut1_s(-0.05 - 1e-4 * static_cast<double>(i));
    days[i].predicted(i >= 435);
  }
  m.days(days);
  return m;
}

msg::ReferenceAttitude MakeReferenceAttitude() {
  msg::ReferenceAttitude m;
  m.reference_id(9);
  m.utc_unix_ns(1'700'000'006'000'000'006LL);
  m.heading_deg(12.345);
  m.pitch_deg(-0.0234);
  m.roll_deg(0.0456);
  m.sigma_heading_arcsec(5.5);
  m.sigma_level_arcsec(2.25);
  return m;
}

msg::ServiceStatus MakeServiceStatus() {
  msg::ServiceStatus m;
  m.service_id(42);
  m.kind(msg::SERVICE_KIND_RECORDER);
  m.sensor_id(msg::SENSOR_ID_A2);
  m.state(msg::SERVICE_STATE_ERROR);
  m.mode(msg::SERVICE_MODE_CALIBRATING);
  m.frame_rate_hz(9.875);
  m.frames_processed(5'000'000'000ULL);
  m.frames_rejected(4'294'967'297ULL);
  m.utc_unix_ns(1'700'000'007'000'000'007LL);
  // 256 characters, the bound: the longest string the type allows.
  std::string error = "camera A2: frame timeout; ";
  while (error.size() < 256) error.push_back(static_cast<char>('a' + error.size() % 26));
  m.last_error(error);
  m.participant_guid("010f1a2b3c4d5e6f70819203");
  m.frames_ignored(77);
  return m;
}

msg::CalibrationCommand MakeCalibrationCommand() {
  msg::CalibrationCommand m;
  m.sensor_id(msg::SENSOR_ID_A1);
  m.request_id(0xDEADBEEFU);
  m.command(msg::CALIBRATION_ABORT);
  m.utc_unix_ns(1'700'000'008'000'000'008LL);
  return m;
}

// --- field-by-field comparison ---------------------------------------------------------------
// Written out rather than relying on the generated operator== alone, so that a failure names
// the field.

void ExpectEq(const msg::Quaternion& a, const msg::Quaternion& b) {
  EXPECT_EQ(a.w(), b.w());
  EXPECT_EQ(a.x(), b.x());
  EXPECT_EQ(a.y(), b.y());
  EXPECT_EQ(a.z(), b.z());
}

void ExpectEq(const msg::RawImage& a, const msg::RawImage& b) {
  EXPECT_EQ(a.sensor_id(), b.sensor_id());
  EXPECT_EQ(a.frame_seq(), b.frame_seq());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  EXPECT_EQ(a.exposure_s(), b.exposure_s());
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  EXPECT_EQ(a.encoding(), b.encoding());
  ASSERT_EQ(a.data().size(), b.data().size());
  EXPECT_TRUE(a.data() == b.data()) << "pixel data differ";
}

void ExpectEq(const msg::StarObservation& a, const msg::StarObservation& b) {
  EXPECT_EQ(a.catalog_id(), b.catalog_id());
  EXPECT_EQ(a.w_sensor(), b.w_sensor());
  EXPECT_EQ(a.v_dp(), b.v_dp());
  EXPECT_EQ(a.weight(), b.weight());
  EXPECT_EQ(a.along_sensor(), b.along_sensor());
  EXPECT_EQ(a.along_weight(), b.along_weight());
  EXPECT_EQ(a.column_px(), b.column_px());
  EXPECT_EQ(a.row_px(), b.row_px());
  EXPECT_EQ(a.magnitude(), b.magnitude());
  EXPECT_EQ(a.refraction_arcsec(), b.refraction_arcsec());
}

void ExpectEq(const msg::StarObservations& a, const msg::StarObservations& b) {
  EXPECT_EQ(a.sensor_id(), b.sensor_id());
  EXPECT_EQ(a.frame_seq(), b.frame_seq());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  ASSERT_EQ(a.stars().size(), b.stars().size());
  for (std::size_t i = 0; i < a.stars().size(); ++i) {
    SCOPED_TRACE("star " + std::to_string(i));
    ExpectEq(a.stars()[i], b.stars()[i]);
  }
}

void ExpectEq(const msg::SensorAttitude& a, const msg::SensorAttitude& b) {
  EXPECT_EQ(a.sensor_id(), b.sensor_id());
  EXPECT_EQ(a.frame_seq(), b.frame_seq());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  EXPECT_EQ(a.status(), b.status());
  EXPECT_EQ(a.mode(), b.mode());
  ExpectEq(a.q_dp_from_sensor(), b.q_dp_from_sensor());
  EXPECT_EQ(a.covariance_sensor(), b.covariance_sensor());
  EXPECT_EQ(a.detected(), b.detected());
  EXPECT_EQ(a.identified(), b.identified());
  EXPECT_EQ(a.residual_rms_arcsec(), b.residual_rms_arcsec());
  EXPECT_EQ(a.sigma_cross_arcsec(), b.sigma_cross_arcsec());
  EXPECT_EQ(a.sigma_roll_arcsec(), b.sigma_roll_arcsec());
}

void ExpectEq(const msg::InstallationCalibration& a, const msg::InstallationCalibration& b) {
  EXPECT_EQ(a.sensor_id(), b.sensor_id());
  EXPECT_EQ(a.R_deck_from_sensor(), b.R_deck_from_sensor());
  EXPECT_EQ(a.azimuth_deg(), b.azimuth_deg());
  EXPECT_EQ(a.elevation_deg(), b.elevation_deg());
  EXPECT_EQ(a.roll_deg(), b.roll_deg());
  EXPECT_EQ(a.std_arcsec(), b.std_arcsec());
  EXPECT_EQ(a.sigma_arcsec(), b.sigma_arcsec());
  EXPECT_EQ(a.frames_used(), b.frames_used());
  EXPECT_EQ(a.frames_rejected(), b.frames_rejected());
  EXPECT_EQ(a.stars_used(), b.stars_used());
  EXPECT_EQ(a.effective_frames(), b.effective_frames());
  EXPECT_EQ(a.span_start_utc_unix_ns(), b.span_start_utc_unix_ns());
  EXPECT_EQ(a.span_end_utc_unix_ns(), b.span_end_utc_unix_ns());
  EXPECT_EQ(a.computed_utc_unix_ns(), b.computed_utc_unix_ns());
  EXPECT_EQ(a.refraction_model(), b.refraction_model());
  EXPECT_EQ(a.reference_heading_deg(), b.reference_heading_deg());
  EXPECT_EQ(a.reference_pitch_deg(), b.reference_pitch_deg());
  EXPECT_EQ(a.reference_roll_deg(), b.reference_roll_deg());
}

void ExpectEq(const msg::ShipAttitude& a, const msg::ShipAttitude& b) {
  EXPECT_EQ(a.source_id(), b.source_id());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  ExpectEq(a.q_dp_from_deck(), b.q_dp_from_deck());
  EXPECT_EQ(a.heading_deg(), b.heading_deg());
  EXPECT_EQ(a.pitch_deg(), b.pitch_deg());
  EXPECT_EQ(a.roll_deg(), b.roll_deg());
  EXPECT_EQ(a.covariance_deck(), b.covariance_deck());
  EXPECT_EQ(a.status(), b.status());
}

void ExpectEq(const msg::RadarMountAttitude& a, const msg::RadarMountAttitude& b) {
  EXPECT_EQ(a.mount_id(), b.mount_id());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  ExpectEq(a.q_dp_from_mount(), b.q_dp_from_mount());
  EXPECT_EQ(a.heading_deg(), b.heading_deg());
  EXPECT_EQ(a.pitch_deg(), b.pitch_deg());
  EXPECT_EQ(a.roll_deg(), b.roll_deg());
  EXPECT_EQ(a.covariance_mount(), b.covariance_mount());
  EXPECT_EQ(a.status(), b.status());
}

void ExpectEq(const msg::ShipPosition& a, const msg::ShipPosition& b) {
  EXPECT_EQ(a.source_id(), b.source_id());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  EXPECT_EQ(a.latitude_deg(), b.latitude_deg());
  EXPECT_EQ(a.longitude_deg(), b.longitude_deg());
  EXPECT_EQ(a.height_m(), b.height_m());
  EXPECT_EQ(a.velocity_north_mps(), b.velocity_north_mps());
  EXPECT_EQ(a.velocity_east_mps(), b.velocity_east_mps());
  EXPECT_EQ(a.velocity_up_mps(), b.velocity_up_mps());
}

void ExpectEq(const msg::Weather& a, const msg::Weather& b) {
  EXPECT_EQ(a.station_id(), b.station_id());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  EXPECT_EQ(a.temperature_c(), b.temperature_c());
  EXPECT_EQ(a.pressure_hpa(), b.pressure_hpa());
  EXPECT_EQ(a.relative_humidity(), b.relative_humidity());
}

void ExpectEq(const msg::EarthOrientationSeries& a, const msg::EarthOrientationSeries& b) {
  EXPECT_EQ(a.source_id(), b.source_id());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  ASSERT_EQ(a.days().size(), b.days().size());
  for (std::size_t i = 0; i < a.days().size(); ++i) {
    EXPECT_EQ(a.days()[i].mjd_utc(), b.days()[i].mjd_utc());
    EXPECT_EQ(a.days()[i].dut1_s(), b.days()[i].dut1_s());
    EXPECT_EQ(a.days()[i].xp_arcsec(), b.days()[i].xp_arcsec());
    EXPECT_EQ(a.days()[i].yp_arcsec(), b.days()[i].yp_arcsec());
    EXPECT_EQ(a.days()[i].predicted(), b.days()[i].predicted());
  }
}

void ExpectEq(const msg::ReferenceAttitude& a, const msg::ReferenceAttitude& b) {
  EXPECT_EQ(a.reference_id(), b.reference_id());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  EXPECT_EQ(a.heading_deg(), b.heading_deg());
  EXPECT_EQ(a.pitch_deg(), b.pitch_deg());
  EXPECT_EQ(a.roll_deg(), b.roll_deg());
  EXPECT_EQ(a.sigma_heading_arcsec(), b.sigma_heading_arcsec());
  EXPECT_EQ(a.sigma_level_arcsec(), b.sigma_level_arcsec());
}

void ExpectEq(const msg::ServiceStatus& a, const msg::ServiceStatus& b) {
  EXPECT_EQ(a.service_id(), b.service_id());
  EXPECT_EQ(a.kind(), b.kind());
  EXPECT_EQ(a.sensor_id(), b.sensor_id());
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(a.mode(), b.mode());
  EXPECT_EQ(a.frame_rate_hz(), b.frame_rate_hz());
  EXPECT_EQ(a.frames_processed(), b.frames_processed());
  EXPECT_EQ(a.frames_rejected(), b.frames_rejected());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
  EXPECT_EQ(a.last_error().to_string(), b.last_error().to_string());
  EXPECT_EQ(a.participant_guid().to_string(), b.participant_guid().to_string());
  EXPECT_EQ(a.frames_ignored(), b.frames_ignored());
}

void ExpectEq(const msg::CalibrationCommand& a, const msg::CalibrationCommand& b) {
  EXPECT_EQ(a.sensor_id(), b.sensor_id());
  EXPECT_EQ(a.request_id(), b.request_id());
  EXPECT_EQ(a.command(), b.command());
  EXPECT_EQ(a.utc_unix_ns(), b.utc_unix_ns());
}

// --- the two-process set-up, shared by the tests below ------------------------------------------

// The echo process plus this process' participant. Built once for the suite: starting a
// process and discovering it is the slow part.
struct EchoPeer {
  EchoPeer()
      : echo({ASTRODECK_DDS_ECHO_PATH, "--domain", std::to_string(test::TestDomainId()),
              "--qos", ASTRODECK_TEST_QOS_FILE, "--timeout-s", "50"}),
        participant(Options()) {}

  static ParticipantOptions Options() {
    ParticipantOptions o;
    o.domain_id = test::TestDomainId();
    o.profile = kParticipantProfileLocal;
    o.qos_file = ASTRODECK_TEST_QOS_FILE;
    o.name = "test_dds_roundtrip";
    return o;
  }

  test::ChildProcess echo;
  Participant participant;
};

class RoundTrip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { peer_ = std::make_unique<EchoPeer>(); }
  static void TearDownTestSuite() {
    if (!peer_) return;
    // The echo exits 0 on SIGTERM only if it relayed every sample it received.
    const int status = peer_->echo.Stop(seconds(5));
    const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    peer_.reset();
    if (!clean) {
      ADD_FAILURE() << "astrodeck_dds_echo did not exit cleanly, wait status " << status;
    }
  }

  // Waits for `condition` while checking that the echo is still alive.
  template <typename Condition>
  static bool WaitWhileEchoRuns(milliseconds timeout, Condition condition) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (condition()) return true;
      if (!peer_->echo.Running()) return false;
      std::this_thread::sleep_for(milliseconds(5));
    }
    return condition();
  }

  // Publishes `sent` on `spec` and returns what comes back on the mirror topic.
  template <typename T>
  static std::optional<T> Echo(const TopicSpec& spec, const T& sent) {
    const Participant& p = peer_->participant;
    // A per-head family's sample goes out on its head's topic; the echo (registry endpoints)
    // hears every head and mirrors it on the same head of "echo/<family>".
    Writer<T> writer = spec.per_head ? Writer<T>(p, spec, ForHead{SampleHead(sent)}) : Writer<T>(p, spec);
    Reader<T> reader(p, std::string(test::kEchoPrefix) + spec.name, spec.reader_profile, spec.partition,
                     spec.per_head ? AllHeadNames() : std::vector<std::string>{});
    if (!WaitWhileEchoRuns(kMatchTimeout, [&] {
          return writer.MatchedCount() >= 1 && reader.MatchedCount() >= 1;
        })) {
      ADD_FAILURE() << "no match on " << spec.name << " (writer " << writer.MatchedCount()
                    << ", mirror reader " << reader.MatchedCount() << ", echo running "
                    << peer_->echo.Running() << ")";
      return std::nullopt;
    }
    if (!writer.Write(sent)) {
      ADD_FAILURE() << "write failed on " << spec.name;
      return std::nullopt;
    }
    std::optional<T> received;
    WaitWhileEchoRuns(kEchoTimeout, [&] {
      if (!received) received = reader.TakeOne();
      return received.has_value();
    });
    if (!received) ADD_FAILURE() << "no echo on " << spec.name;
    EXPECT_EQ(reader.SamplesLostCount(), 0U);
    EXPECT_EQ(writer.IncompatibleQosCount(), 0U);
    return received;
  }

  static std::unique_ptr<EchoPeer> peer_;
};

std::unique_ptr<EchoPeer> RoundTrip::peer_;

// Each test publishes one sample and checks every field of its echo; TRUE(==) also checks the
// generated equality, which covers any member the explicit list might miss.
#define ASTRODECK_EXPECT_ROUND_TRIP(spec, sample)              \
  do {                                                         \
    const auto round_trip_sent = (sample);                     \
    const auto round_trip_back = Echo(spec, round_trip_sent);  \
    ASSERT_TRUE(round_trip_back.has_value());                  \
    ExpectEq(round_trip_sent, *round_trip_back);               \
    EXPECT_TRUE(round_trip_sent == *round_trip_back);          \
  } while (false)

TEST_F(RoundTrip, RawImage1024x1024Mono16) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kRawImage, MakeRawImage());
}
TEST_F(RoundTrip, StarObservations) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kStarObservations, MakeStarObservations());
}
TEST_F(RoundTrip, SensorAttitude) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kSensorAttitude, MakeSensorAttitude());
}
TEST_F(RoundTrip, InstallationCalibration) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kInstallationCalibration, MakeInstallationCalibration());
}
TEST_F(RoundTrip, ShipAttitude) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kShipAttitude, MakeShipAttitude());
}
TEST_F(RoundTrip, RadarMountAttitude) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kRadarMountAttitude, MakeRadarMountAttitude());
}
TEST_F(RoundTrip, ShipPosition) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kShipPosition, MakeShipPosition());
}
TEST_F(RoundTrip, Weather) { ASTRODECK_EXPECT_ROUND_TRIP(topics::kWeather, MakeWeather()); }
TEST_F(RoundTrip, EarthOrientationSeriesOf800Days) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kEarthOrientation, MakeEarthOrientationSeries());
}
TEST_F(RoundTrip, ReferenceAttitude) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kReferenceAttitude, MakeReferenceAttitude());
}
TEST_F(RoundTrip, ServiceStatusWithFullLengthError) {
  const msg::ServiceStatus status = MakeServiceStatus();
  ASSERT_EQ(status.last_error().size(), 256U);  // string<256> holds all 256 characters
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kServiceStatus, status);
}
TEST_F(RoundTrip, CalibrationCommand) {
  ASTRODECK_EXPECT_ROUND_TRIP(topics::kCalibrationCommand, MakeCalibrationCommand());
}

}  // namespace
}  // namespace astrodeck::dds
