// Participant, Writer and Reader behaviour within one process: error reporting at creation,
// the QoS that the XML profiles promise (durability, deadline) and the wait/take API.
// Two participants per test, on a domain id derived from the pid, topics named per test.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "astrodeck/dds/cdr.hpp"
#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topic_registry.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"
#include "test_support.hpp"

namespace astrodeck::dds {
namespace {

using ::testing::HasSubstr;
using std::chrono::milliseconds;
using std::chrono::seconds;
using std::chrono::steady_clock;

ParticipantOptions LocalOptions(const std::string& name) {
  ParticipantOptions o;
  o.domain_id = test::TestDomainId();
  o.profile = kParticipantProfileLocal;
  o.qos_file = ASTRODECK_TEST_QOS_FILE;
  o.name = name;
  return o;
}

// A topic name unique to the running test, so tests never see each other's samples.
std::string TestTopic() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string("test/") + info->test_suite_name() + "/" + info->name();
}

// Expects `f` to throw std::runtime_error whose message contains every string in `parts`.
template <typename F>
void ExpectRuntimeErrorMentioning(F f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "'" << e.what() << "' does not mention '" << part << "'";
    }
  }
}

msg::InstallationCalibration Calibration(std::uint32_t sensor_id, double azimuth_deg) {
  msg::InstallationCalibration m;
  m.sensor_id(sensor_id);
  m.azimuth_deg(azimuth_deg);
  return m;
}

TEST(QosProfiles, MissingFileThrowsWithPath) {
  ExpectRuntimeErrorMentioning([] { LoadQosProfiles("/nonexistent/astrodeck_qos.xml"); },
                               {"/nonexistent/astrodeck_qos.xml"});
}

TEST(QosProfiles, LoadingTwiceIsHarmless) {
  LoadQosProfiles(ASTRODECK_TEST_QOS_FILE);
  EXPECT_NO_THROW(LoadQosProfiles(ASTRODECK_TEST_QOS_FILE));
  EXPECT_NO_THROW(Participant{LocalOptions("twice")});
}

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// Transports of a participant profile, read from the XML without creating a participant
// (the network profile would otherwise send discovery traffic).
std::vector<std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface>>
ProfileTransports(const std::string& profile) {
  LoadQosProfiles(ASTRODECK_TEST_QOS_FILE);
  fdds::DomainParticipantQos qos;
  EXPECT_EQ(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                profile, qos),
            ReturnCode_t::RETCODE_OK)
      << profile;
  EXPECT_FALSE(qos.transport().use_builtin_transports) << profile;
  return qos.transport().user_transports;
}

// Two 1024x1024 MONO16 frames (the raw-image history depth) plus room for the rest.
constexpr std::uint32_t kMinShmSegmentBytes = 2 * 1024 * 1024 * 2 + 1024 * 1024;

TEST(QosProfiles, LocalParticipantUsesOnlySharedMemoryLargeEnoughForRawFrames) {
  const auto transports = ProfileTransports(kParticipantProfileLocal);
  ASSERT_EQ(transports.size(), 1U);
  const auto* shm =
      dynamic_cast<const eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(
          transports[0].get());
  ASSERT_NE(shm, nullptr) << "the local profile must not use a network transport";
  EXPECT_GE(shm->segment_size(), kMinShmSegmentBytes);
}

TEST(QosProfiles, NetworkParticipantUsesSharedMemoryAndUdp) {
  const auto transports = ProfileTransports(kParticipantProfile);
  ASSERT_EQ(transports.size(), 2U);
  const auto* shm =
      dynamic_cast<const eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(
          transports[0].get());
  ASSERT_NE(shm, nullptr);
  EXPECT_GE(shm->segment_size(), kMinShmSegmentBytes);
  const auto* udp =
      dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(transports[1].get());
  ASSERT_NE(udp, nullptr);
  EXPECT_GE(udp->receiveBufferSize, 2U * 1024 * 1024);
}

// For every topic: both profiles exist and a writer with the writer profile would match a
// reader with the reader profile (the request/offer rules of reliability, durability and
// deadline), checked from the XML alone.
TEST(QosProfiles, EveryTopicsWriterAndReaderProfilesMatch) {
  Participant p(LocalOptions("profiles"));
  fdds::Publisher* publisher = p.native()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* subscriber = p.native()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  ASSERT_NE(publisher, nullptr);
  ASSERT_NE(subscriber, nullptr);
  for (const TopicSpec& topic : topics::kAll) {
    SCOPED_TRACE(topic.name);
    fdds::DataWriterQos w;
    fdds::DataReaderQos r;
    ASSERT_EQ(publisher->get_datawriter_qos_from_profile(topic.writer_profile, w),
              ReturnCode_t::RETCODE_OK);
    ASSERT_EQ(subscriber->get_datareader_qos_from_profile(topic.reader_profile, r),
              ReturnCode_t::RETCODE_OK);
    EXPECT_EQ(w.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
    EXPECT_EQ(r.reliability().kind, w.reliability().kind);
    EXPECT_EQ(r.durability().kind, w.durability().kind);
    EXPECT_EQ(w.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
    EXPECT_EQ(r.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
    EXPECT_TRUE(w.deadline().period <= r.deadline().period);
  }
  // The sensor services' deadline reader also matches the raw image writer.
  fdds::DataWriterQos w;
  fdds::DataReaderQos r;
  ASSERT_EQ(publisher->get_datawriter_qos_from_profile(kRawImageWriterProfile, w),
            ReturnCode_t::RETCODE_OK);
  ASSERT_EQ(subscriber->get_datareader_qos_from_profile(kRawImageDeadlineReaderProfile, r),
            ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(w.deadline().period <= r.deadline().period);
  EXPECT_FALSE(r.deadline().period == eprosima::fastrtps::c_TimeInfinite);
  // So does fusion's deadline reader with the star-observation writer.
  ASSERT_EQ(publisher->get_datawriter_qos_from_profile(topics::kStarObservations.writer_profile, w),
            ReturnCode_t::RETCODE_OK);
  ASSERT_EQ(subscriber->get_datareader_qos_from_profile(kObservationDeadlineReaderProfile, r),
            ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(w.deadline().period <= r.deadline().period);
  EXPECT_FALSE(r.deadline().period == eprosima::fastrtps::c_TimeInfinite);
  EXPECT_TRUE(w.liveliness().lease_duration <= r.liveliness().lease_duration);
  p.native()->delete_publisher(publisher);
  p.native()->delete_subscriber(subscriber);
}

TEST(Participant, UnknownProfileThrowsWithProfileName) {
  ParticipantOptions o = LocalOptions("unknown");
  o.profile = "no_such_participant_profile";
  ExpectRuntimeErrorMentioning([&] { Participant p(o); }, {"no_such_participant_profile"});
}

// The discovery-server profile names where its servers come from, and a server list given
// to a simple-discovery profile is refused rather than ignored.
TEST(Participant, DiscoveryServerSettingsAreCheckedWithTheVariableNamed) {
  ParticipantOptions ds = LocalOptions("ds");
  ds.profile = kParticipantProfileDs;
  ::unsetenv(kDiscoveryServerEnv);
  ExpectRuntimeErrorMentioning([&] { Participant p(ds); }, {kParticipantProfileDs, kDiscoveryServerEnv, "IP:PORT"});
  ds.discovery_servers = "ten.0.0.3:port";
  ExpectRuntimeErrorMentioning([&] { Participant p(ds); }, {"ten.0.0.3:port", "IPv4:PORT"});
  ParticipantOptions simple = LocalOptions("simple");
  simple.discovery_servers = "127.0.0.1:11811";
  ExpectRuntimeErrorMentioning([&] { Participant p(simple); },
                               {"127.0.0.1:11811", kParticipantProfileLocal, "simple", kParticipantProfileDs});
}

// Two clients of a real Fast DDS discovery server (Debian's fastdds-tools) on loopback find
// each other through it (a CLIENT never multicasts) and exchange data.
TEST(Participant, ClientsOfADiscoveryServerFindEachOtherThroughIt) {
  const std::string port = std::to_string(21000 + ::getpid() % 9000);
  test::ChildProcess server({"/usr/bin/fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", port});
  ParticipantOptions options = LocalOptions("ds-a");
  options.profile = kParticipantProfileDs;
  options.discovery_servers = "127.0.0.1:" + port;
  const Participant a(options);
  options.name = "ds-b";
  const Participant b(options);
  Writer<msg::ShipAttitude> writer(a, TestTopic(), kStreamWriterProfile);
  Reader<msg::ShipAttitude> reader(b, TestTopic(), kStreamReaderProfile);
  ASSERT_TRUE(writer.WaitForMatched(seconds(20))) << "no match through the discovery server on port " << port;
  ASSERT_TRUE(reader.WaitForMatched(seconds(5)));
  msg::ShipAttitude sample;
  sample.heading_deg(123.0);
  ASSERT_TRUE(writer.Write(sample));
  const auto got = reader.WaitAndTakeOne(seconds(5));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->heading_deg(), 123.0);
  EXPECT_TRUE(server.Running());
}

// DDS Security settings are checked before Fast DDS sees them: each refusal names what is
// missing (the PKI itself is exercised with real processes by tests/security).
TEST(Participant, SecuritySettingsAreCheckedWithTheMissingPieceNamed) {
  ParticipantOptions options = LocalOptions("secure");
  options.security_dir = "/nonexistent/pki";
  ExpectRuntimeErrorMentioning([&] { Participant p(options); }, {"no identity", kSecurityIdentityEnv});
  options.security_identity = "fusion";
  ExpectRuntimeErrorMentioning([&] { Participant p(options); }, {"/nonexistent/pki/identity_ca.pem", "make_security.sh"});
  options.profile = kParticipantProfileDs;
  options.discovery_servers = "127.0.0.1:11811";
  ExpectRuntimeErrorMentioning([&] { Participant p(options); }, {"cannot combine with DDS Security", kParticipantProfile});
  ParticipantOptions identity_only = LocalOptions("identity-only");
  identity_only.security_identity = "fusion";  // no folder: no security
  EXPECT_FALSE(Participant(identity_only).secure());
}

TEST(Writer, UnknownProfileThrowsWithTopicAndProfileName) {
  Participant p(LocalOptions("w"));
  ExpectRuntimeErrorMentioning(
      [&] { Writer<msg::Weather> w(p, "test/weather_x", "no_such_writer_profile"); },
      {"test/weather_x", "no_such_writer_profile"});
}

TEST(Reader, UnknownProfileThrowsWithTopicAndProfileName) {
  Participant p(LocalOptions("r"));
  ExpectRuntimeErrorMentioning(
      [&] { Reader<msg::Weather> r(p, "test/weather_y", "no_such_reader_profile"); },
      {"test/weather_y", "no_such_reader_profile"});
}

TEST(Participant, TopicNameReusedWithAnotherTypeThrows) {
  Participant p(LocalOptions("types"));
  Writer<msg::Weather> weather(p, TestTopic(), kStateWriterProfile);
  ExpectRuntimeErrorMentioning(
      [&] { Writer<msg::ShipPosition> position(p, TestTopic(), kStreamWriterProfile); },
      {TestTopic(), "Weather", "ShipPosition"});
}

TEST(Participant, OutlivedByItsEndpoints) {
  // Endpoints keep the participant alive: destroying the handle first must be safe.
  auto p = std::make_unique<Participant>(LocalOptions("outlived"));
  Writer<msg::Weather> writer(*p, TestTopic(), kStateWriterProfile);
  Reader<msg::Weather> reader(*p, TestTopic(), kStateReaderProfile);
  p.reset();
  ASSERT_TRUE(reader.WaitForMatched(seconds(5)));
  msg::Weather w;
  w.pressure_hpa(1013.25);
  ASSERT_TRUE(writer.Write(w));
  const auto got = reader.WaitAndTakeOne(seconds(5));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->pressure_hpa(), 1013.25);
}

TEST(Writer, WaitForMatchedTimesOutWithoutReader) {
  Participant p(LocalOptions("lonely"));
  Writer<msg::ShipAttitude> writer(p, TestTopic(), kStreamWriterProfile);
  const auto start = steady_clock::now();
  EXPECT_FALSE(writer.WaitForMatched(milliseconds(200)));
  EXPECT_GE(steady_clock::now() - start, milliseconds(200));
  EXPECT_EQ(writer.MatchedCount(), 0);
}

TEST(Reader, WaitForDataTimesOutWhenNothingIsWritten) {
  Participant a(LocalOptions("a"));
  Participant b(LocalOptions("b"));
  Writer<msg::ShipAttitude> writer(a, TestTopic(), kStreamWriterProfile);
  Reader<msg::ShipAttitude> reader(b, TestTopic(), kStreamReaderProfile);
  ASSERT_TRUE(reader.WaitForMatched(seconds(5)));
  const auto start = steady_clock::now();
  EXPECT_FALSE(reader.WaitForData(milliseconds(200)));
  EXPECT_GE(steady_clock::now() - start, milliseconds(200));
  EXPECT_TRUE(reader.TakeAll().empty());
}

TEST(Reader, TakeAllReturnsSamplesInOrderThenNothing) {
  Participant a(LocalOptions("a"));
  Participant b(LocalOptions("b"));
  Writer<msg::SensorAttitude> writer(a, TestTopic(), kStreamWriterProfile);
  Reader<msg::SensorAttitude> reader(b, TestTopic(), kStreamReaderProfile);
  ASSERT_TRUE(writer.WaitForMatched(seconds(5)));
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    msg::SensorAttitude s;
    s.sensor_id(msg::SENSOR_ID_A1);
    s.frame_seq(seq);
    ASSERT_TRUE(writer.Write(s));
  }
  std::vector<msg::SensorAttitude> got;
  const auto deadline = steady_clock::now() + seconds(5);
  while (got.size() < 5 && steady_clock::now() < deadline) {
    if (reader.WaitForData(milliseconds(100))) {
      for (auto& s : reader.TakeAll()) got.push_back(std::move(s));
    }
  }
  ASSERT_EQ(got.size(), 5U);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].frame_seq(), i + 1);
  EXPECT_TRUE(reader.TakeAll().empty());
  EXPECT_EQ(reader.UnreadCount(), 0U);
}

TEST(Reader, StampedSamplesCarryTheWritersSourceTimeInOrder) {
  Participant a(LocalOptions("a"));
  Participant b(LocalOptions("b"));
  Writer<msg::SensorAttitude> writer(a, TestTopic(), kStreamWriterProfile);
  Reader<msg::SensorAttitude> reader(b, TestTopic(), kStreamReaderProfile);
  ASSERT_TRUE(writer.WaitForMatched(seconds(5)));
  const std::int64_t before_ns = NowUtcUnixNs();
  for (std::uint64_t seq = 1; seq <= 3; ++seq) {
    msg::SensorAttitude s;
    s.frame_seq(seq);
    ASSERT_TRUE(writer.Write(s));
  }
  const std::int64_t after_ns = NowUtcUnixNs();
  std::vector<Reader<msg::SensorAttitude>::Stamped> got;
  const auto deadline = steady_clock::now() + seconds(5);
  while (got.size() < 3 && steady_clock::now() < deadline) {
    if (reader.WaitForData(milliseconds(100))) {
      for (auto& s : reader.TakeAllStamped()) got.push_back(std::move(s));
    }
  }
  ASSERT_EQ(got.size(), 3U);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].sample.frame_seq(), i + 1);
    // The writer's system clock at write(), one host: between the two readings of it here.
    EXPECT_GE(got[i].source_unix_ns, before_ns);
    EXPECT_LE(got[i].source_unix_ns, after_ns);
    if (i > 0) {
      EXPECT_GE(got[i].source_unix_ns, got[i - 1].source_unix_ns);
    }
    // The writer's identity is its participant, not the reader's.
    EXPECT_EQ(got[i].writer_participant, a.guid_prefix());
  }
  EXPECT_NE(a.guid_prefix(), b.guid_prefix());
  EXPECT_EQ(a.guid_prefix().size(), 24u);
}

// A sample that does not parse (a bad encapsulation byte, a boolean of 7) is dropped by the
// reader, which goes on with the next one. Before SafePubSubType, fastcdr's exception escaped
// take() and the sample stayed in the history: every later take threw again.
TEST(Reader, AMalformedSampleIsDroppedAndTheNextOneIsRead) {
  namespace fdds = eprosima::fastdds::dds;
  const std::string topic_name = TestTopic();
  Participant hostile(LocalOptions("hostile"));
  Participant good(LocalOptions("good"));
  Participant b(LocalOptions("b"));
  Reader<msg::HeadAlignment> reader(b, topic_name, kStreamReaderProfile);
  Writer<msg::HeadAlignment> writer(good, topic_name, kStreamWriterProfile);
  fdds::TypeSupport type(new test::RawBytesType("astrodeck::msg::HeadAlignment", 4096));
  ASSERT_EQ(type.register_type(hostile.native()), ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic = hostile.native()->create_topic(topic_name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  ASSERT_NE(topic, nullptr);
  fdds::Publisher* publisher = hostile.native()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos qos;
  ASSERT_EQ(publisher->get_datawriter_qos_from_profile(kStreamWriterProfile, qos), ReturnCode_t::RETCODE_OK);
  fdds::DataWriter* raw = publisher->create_datawriter(topic, qos);
  ASSERT_NE(raw, nullptr);
  // The writers' side of the match (a reader seeing a writer does not mean the writer sees it).
  ASSERT_TRUE(writer.WaitForMatched(seconds(10)));
  fdds::PublicationMatchedStatus matched;
  const auto match_deadline = steady_clock::now() + seconds(10);
  while (raw->get_publication_matched_status(matched) == ReturnCode_t::RETCODE_OK && matched.current_count < 1 &&
         steady_clock::now() < match_deadline) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  ASSERT_GE(matched.current_count, 1);
  // A good sample's bytes, then two ways of breaking them.
  msg::HeadAlignment sample;
  sample.first_sensor_id(1);
  sample.second_sensor_id(2);
  sample.alarm(true);
  TypeSupportFor<msg::HeadAlignment>::type support;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(support.getSerializedSizeProvider(&sample)());
  ASSERT_TRUE(support.serialize(&sample, &payload));
  std::vector<std::uint8_t> bad_encapsulation(payload.data, payload.data + payload.length);
  bad_encapsulation.at(0) = 0x05;
  std::vector<std::uint8_t> bad_boolean(payload.data, payload.data + payload.length);
  bool found = false;
  for (std::size_t i = 4; i < bad_boolean.size(); ++i) {
    if (bad_boolean[i] == 1 && i != 4 && i != 8) {  // the alarm flag (the keys are 1 and 2)
      bad_boolean[i] = 7;
      found = true;
      break;
    }
  }
  ASSERT_TRUE(found);
  ASSERT_TRUE(raw->write(&bad_encapsulation));
  ASSERT_TRUE(raw->write(&bad_boolean));
  sample.alarm(false);
  sample.epochs(42);
  ASSERT_TRUE(writer.Write(sample));
  std::vector<msg::HeadAlignment> got;
  const auto deadline = steady_clock::now() + seconds(5);
  while (got.empty() && steady_clock::now() < deadline) {
    reader.WaitForData(milliseconds(100));
    ASSERT_NO_THROW(for (auto& m : reader.TakeAll()) got.push_back(std::move(m)));
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].epochs(), 42u);
  ASSERT_NO_THROW(EXPECT_TRUE(reader.TakeAll().empty()));
  publisher->delete_datawriter(raw);
  hostile.native()->delete_publisher(publisher);
  hostile.native()->delete_topic(topic);
}

TEST(CalibrationTopic, LateReaderGetsLatestCalibrationOfEachSensor) {
  Participant fusion_host(LocalOptions("calibrator"));
  Writer<msg::InstallationCalibration> writer(fusion_host, TestTopic(),
                                              kCalibrationWriterProfile);
  ASSERT_TRUE(writer.Write(Calibration(msg::SENSOR_ID_A1, 10.0)));
  ASSERT_TRUE(writer.Write(Calibration(msg::SENSOR_ID_A1, 11.0)));  // replaces 10.0
  ASSERT_TRUE(writer.Write(Calibration(msg::SENSOR_ID_A2, 20.0)));

  // The reader joins after all writes (a fusion service started later).
  Participant late(LocalOptions("late"));
  Reader<msg::InstallationCalibration> reader(late, TestTopic(), kCalibrationReaderProfile);
  std::vector<msg::InstallationCalibration> got;
  const auto deadline = steady_clock::now() + seconds(5);
  while (got.size() < 2 && steady_clock::now() < deadline) {
    if (reader.WaitForData(milliseconds(100))) {
      for (auto& c : reader.TakeAll()) got.push_back(std::move(c));
    }
  }
  // Anything beyond the latest per sensor would arrive together with it.
  std::this_thread::sleep_for(milliseconds(200));
  for (auto& c : reader.TakeAll()) got.push_back(std::move(c));

  ASSERT_EQ(got.size(), 2U);
  for (const auto& c : got) {
    if (c.sensor_id() == msg::SENSOR_ID_A1) {
      EXPECT_EQ(c.azimuth_deg(), 11.0);
    } else {
      EXPECT_EQ(c.sensor_id(), msg::SENSOR_ID_A2);
      EXPECT_EQ(c.azimuth_deg(), 20.0);
    }
  }
  EXPECT_NE(got[0].sensor_id(), got[1].sensor_id());
}

// A decided candidate calibration is disposed: late joiners get only the other sensor's.
TEST(CalibrationTopic, ADisposedCalibrationNoLongerReachesLateReaders) {
  Participant service(LocalOptions("service"));
  Writer<msg::InstallationCalibration> writer(service, TestTopic(), kCalibrationWriterProfile);
  ASSERT_TRUE(writer.Write(Calibration(msg::SENSOR_ID_A1, 10.0)));
  ASSERT_TRUE(writer.Write(Calibration(msg::SENSOR_ID_A2, 20.0)));
  ASSERT_TRUE(writer.Dispose(Calibration(msg::SENSOR_ID_A1, 0.0)));  // only the key counts

  Participant late(LocalOptions("late"));
  Reader<msg::InstallationCalibration> reader(late, TestTopic(), kCalibrationReaderProfile);
  std::vector<msg::InstallationCalibration> got;
  const auto deadline = steady_clock::now() + seconds(5);
  while (got.empty() && steady_clock::now() < deadline) {
    if (reader.WaitForData(milliseconds(100))) {
      for (auto& c : reader.TakeAll()) got.push_back(std::move(c));
    }
  }
  std::this_thread::sleep_for(milliseconds(200));
  for (auto& c : reader.TakeAll()) got.push_back(std::move(c));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].sensor_id(), msg::SENSOR_ID_A2);
}

TEST(StreamTopic, LateReaderGetsNoOldSamples) {
  Participant a(LocalOptions("a"));
  Writer<msg::ShipAttitude> writer(a, TestTopic(), kStreamWriterProfile);
  msg::ShipAttitude old;
  old.heading_deg(1.0);
  ASSERT_TRUE(writer.Write(old));

  Participant b(LocalOptions("b"));
  Reader<msg::ShipAttitude> reader(b, TestTopic(), kStreamReaderProfile);
  ASSERT_TRUE(writer.WaitForMatched(seconds(5)));
  msg::ShipAttitude fresh;
  fresh.heading_deg(2.0);
  ASSERT_TRUE(writer.Write(fresh));
  const auto got = reader.WaitAndTakeOne(seconds(5));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->heading_deg(), 2.0);  // the old attitude is not replayed
  EXPECT_FALSE(reader.WaitForData(milliseconds(200)));
}

TEST(RawImageTopic, SilentCameraMissesDeadlineOnBothSides) {
  // The writer offers 1 s and the sensor-service reader requests 2 s; after one frame and
  // 3 s of silence both report a miss, and the writer (whose 2.9.1 deadline path needs a
  // listener) does not crash.
  Participant camera(LocalOptions("camera"));
  Participant sensor(LocalOptions("sensor"));
  Writer<msg::RawImage> writer(camera, TestTopic(), kRawImageWriterProfile);
  Reader<msg::RawImage> reader(sensor, TestTopic(), kRawImageDeadlineReaderProfile);
  ASSERT_TRUE(writer.WaitForMatched(seconds(5)));
  ASSERT_TRUE(reader.WaitForMatched(seconds(5)));
  EXPECT_EQ(writer.IncompatibleQosCount(), 0U);
  // The period the service reports comes from the profile, not from code.
  ASSERT_TRUE(reader.DeadlinePeriodSeconds().has_value());
  EXPECT_DOUBLE_EQ(*reader.DeadlinePeriodSeconds(), 2.0);
  EXPECT_FALSE(Reader<msg::RawImage>(sensor, TestTopic(), kRawImageReaderProfile).DeadlinePeriodSeconds().has_value());

  msg::RawImage frame;
  frame.sensor_id(msg::SENSOR_ID_A1);
  frame.width(4);
  frame.height(2);
  frame.encoding(msg::ENCODING_MONO8);
  frame.data(std::vector<std::uint8_t>{1, 2, 3, 4, 5, 6, 7, 8});
  ASSERT_TRUE(writer.Write(frame));
  ASSERT_TRUE(reader.WaitAndTakeOne(seconds(5)).has_value());
  EXPECT_EQ(reader.DeadlineMissedCount(), 0U);

  std::this_thread::sleep_for(milliseconds(3000));
  EXPECT_GE(reader.DeadlineMissedCount(), 1U);
  EXPECT_GE(writer.DeadlineMissedCount(), 2U);
}

// Per-head routing: a camera's frames in its head's partition match only that head's
// reader and the every-head wildcard (recorders), never another head's reader, so they are
// never sent to it. A writer in the wildcard (a replay) reaches every head's reader.
TEST(RawImageTopic, AHeadsFramesMatchOnlyItsOwnPartitionAndTheWildcard) {
  Participant camera(LocalOptions("camera"));
  Participant hosts(LocalOptions("hosts"));
  // A2's reader first: once the writer has matched the two later ones, it has seen A2's too.
  Reader<msg::RawImage> a2(hosts, TestTopic(), kRawImageReaderProfile, SensorPartition("A2"));
  Reader<msg::RawImage> a1(hosts, TestTopic(), kRawImageReaderProfile, SensorPartition("A1"));
  Reader<msg::RawImage> every_head(hosts, TestTopic(), kRawImageReaderProfile, kAllSensorsPartition);
  Writer<msg::RawImage> a1_camera(camera, TestTopic(), kRawImageWriterProfile, SensorPartition("A1"));
  ASSERT_TRUE(a1_camera.WaitForMatched(seconds(10), 2));
  msg::RawImage frame;
  frame.sensor_id(msg::SENSOR_ID_A1);
  frame.frame_seq(7);
  ASSERT_TRUE(a1_camera.Write(frame));
  ASSERT_TRUE(a1.WaitAndTakeOne(seconds(5)).has_value());
  ASSERT_TRUE(every_head.WaitAndTakeOne(seconds(5)).has_value());
  EXPECT_EQ(a1_camera.MatchedCount(), 2);
  EXPECT_EQ(a2.MatchedCount(), 0);
  EXPECT_EQ(a2.UnreadCount(), 0U);

  Writer<msg::RawImage> replay(camera, TestTopic(), kRawImageWriterProfile, kAllSensorsPartition);
  ASSERT_TRUE(replay.WaitForMatched(seconds(10), 3));
  EXPECT_TRUE(a2.WaitForMatched(seconds(5), 1));
  // The topic's own spec is the wildcard: tools that take every topic hear every head.
  EXPECT_STREQ(topics::kRawImage.partition, kAllSensorsPartition);
  EXPECT_STREQ(topics::kShipAttitude.partition, "");
}

// A per-head family's wire names put the head before the topic's last component, so DDS
// Security grants tell the heads apart by topic name ("astrodeck/A1/*").
TEST(PerHeadTopic, WireNamesCarryTheHead) {
  EXPECT_EQ(HeadTopicName(topics::kStarObservations.name, "A1"), "astrodeck/A1/star_observations");
  EXPECT_EQ(HeadTopicName("echo/astrodeck/sensor_attitude", "A2"), "echo/astrodeck/A2/sensor_attitude");
  EXPECT_EQ(HeadTopicName("plain", "A3"), "A3/plain");
  EXPECT_EQ(AllHeadNames(), (std::vector<std::string>{"A1", "A2", "A3", "A4", "A5", "A6", "A7", "A8"}));
  for (const TopicSpec& spec : topics::kAll) {
    const std::string name = spec.name;
    const bool sensor_output = name == topics::kStarObservations.name || name == topics::kSensorAttitude.name ||
                               name == topics::kInstallationCalibration.name ||
                               name == topics::kCalibrationCandidate.name;
    EXPECT_EQ(spec.per_head, sensor_output) << name;
    if (spec.per_head) {
      EXPECT_STREQ(spec.partition, "") << name;
    }
  }
}

// Mixing a family with a single topic is a programmer error, named when the endpoint is made.
TEST(PerHeadTopic, AWriterSpeaksForOneHeadAndSingleTopicsTakeNone) {
  const Participant p(LocalOptions("per-head-misuse"));
  try {
    Writer<msg::StarObservations> writer(p, topics::kStarObservations);
    ADD_FAILURE() << "a family writer without a head was made";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("astrodeck/star_observations is a per-head topic family"));
  }
  EXPECT_THROW(Writer<msg::ShipAttitude>(p, topics::kShipAttitude, ForHead{"A1"}), std::logic_error);
  EXPECT_THROW(Reader<msg::StarObservations>(p, topics::kStarObservations, ForHead{"B7"}), std::logic_error);
  const Writer<msg::StarObservations> a1(p, topics::kStarObservations, ForHead{"A1"});
  EXPECT_EQ(a1.topic_name(), "astrodeck/A1/star_observations");
}

// One head's reader hears that head only; a reader of several heads is one reader: its
// samples, unread count and matches are over all of them; the family reader hears all.
TEST(PerHeadTopic, AHeadsReaderHearsItsHeadAndAFamilyReaderEveryHead) {
  Participant sensors(LocalOptions("sensors"));
  Participant fusion(LocalOptions("fusion"));
  const std::string family = TestTopic() + "/star_observations";
  const std::string profile = topics::kStarObservations.reader_profile;
  Reader<msg::StarObservations> a1_only(fusion, family, profile, "", {"A1"});
  Reader<msg::StarObservations> both(fusion, family, profile, "", {"A1", "A2"});
  Writer<msg::StarObservations> a1(sensors, HeadTopicName(family, "A1"), topics::kStarObservations.writer_profile);
  Writer<msg::StarObservations> a2(sensors, HeadTopicName(family, "A2"), topics::kStarObservations.writer_profile);
  ASSERT_TRUE(a1.WaitForMatched(seconds(10), 2));
  ASSERT_TRUE(a2.WaitForMatched(seconds(10), 1));
  ASSERT_TRUE(both.WaitForMatched(seconds(10), 2));
  EXPECT_EQ(a1_only.MatchedCount(), 1);
  EXPECT_EQ(both.topic_name(), family);
  msg::StarObservations sample;
  sample.sensor_id(msg::SENSOR_ID_A2);
  sample.frame_seq(20);
  ASSERT_TRUE(a2.Write(sample));
  sample.sensor_id(msg::SENSOR_ID_A1);
  sample.frame_seq(10);
  ASSERT_TRUE(a1.Write(sample));
  const auto deadline = steady_clock::now() + seconds(5);
  while (both.UnreadCount() < 2 && steady_clock::now() < deadline) ASSERT_TRUE(both.WaitForData(seconds(5)));
  std::vector<std::uint64_t> seqs;
  for (const msg::StarObservations& m : both.TakeAll()) seqs.push_back(m.frame_seq());
  std::sort(seqs.begin(), seqs.end());
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{10, 20}));
  const std::optional<msg::StarObservations> only = a1_only.WaitAndTakeOne(seconds(5));
  ASSERT_TRUE(only.has_value());
  EXPECT_EQ(only->frame_seq(), 10U);
  EXPECT_FALSE(a1_only.TakeOne().has_value());
}

// The registry's family endpoints (recorders, replayers): the writer sends each sample on the
// topic of the head its sensor_id names and refuses an id that is no head.
TEST(PerHeadTopic, TheRegistryWriterRoutesBySensorId) {
  const Participant tool(LocalOptions("replayer"));
  const Participant hosts(LocalOptions("hosts"));
  const TopicType* type = FindTopicType(topics::kSensorAttitude.name);
  ASSERT_NE(type, nullptr);
  const std::string family = TestTopic() + "/sensor_attitude";
  Reader<msg::SensorAttitude> a2(hosts, HeadTopicName(family, "A2"), kStreamReaderProfile);
  Reader<msg::SensorAttitude> a1(hosts, HeadTopicName(family, "A1"), kStreamReaderProfile);
  std::unique_ptr<AnyWriter> writer = type->make_writer(tool, family, kStreamWriterProfile, "");
  std::unique_ptr<AnyReader> every_head = type->make_reader(hosts, family, kStreamReaderProfile, "");
  EXPECT_EQ(writer->topic_name(), family);
  ASSERT_TRUE(writer->WaitForMatched(seconds(10), 3));
  msg::SensorAttitude sample;
  sample.sensor_id(msg::SENSOR_ID_A2);
  sample.frame_seq(5);
  std::string error;
  ASSERT_TRUE(writer->WriteSerialized(ToCdr(sample), &error)) << error;
  const std::optional<msg::SensorAttitude> got = a2.WaitAndTakeOne(seconds(5));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->frame_seq(), 5U);
  ASSERT_TRUE(every_head->WaitForData(seconds(5)));
  std::vector<std::uint8_t> cdr;
  EXPECT_TRUE(every_head->TakeSerialized(&cdr));
  EXPECT_EQ(cdr, ToCdr(sample));
  sample.sensor_id(9);
  EXPECT_FALSE(writer->WriteSerialized(ToCdr(sample), &error));
  EXPECT_THAT(error, HasSubstr("sensor_id 9 is not a head"));
  std::this_thread::sleep_for(milliseconds(200));
  EXPECT_EQ(a1.UnreadCount(), 0U);
}

TEST(RawImageTopic, DeadlineReaderRefusesWriterWithoutDeadline) {
  // A reader requesting a deadline cannot match a writer that offers none: this is why
  // raw_image_writer offers one.
  Participant camera(LocalOptions("camera"));
  Participant sensor(LocalOptions("sensor"));
  Writer<msg::RawImage> writer(camera, TestTopic(), kStreamWriterProfile);
  Reader<msg::RawImage> reader(sensor, TestTopic(), kRawImageDeadlineReaderProfile);
  const auto deadline = steady_clock::now() + seconds(5);
  while (reader.IncompatibleQosCount() == 0 && steady_clock::now() < deadline) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_GE(reader.IncompatibleQosCount(), 1U);
  EXPECT_EQ(reader.MatchedCount(), 0);
}

// The registry's type-erased endpoints carry the wire bytes: a typed sample taken as CDR
// and written again on another topic arrives unchanged; bytes that are no sample are refused.
TEST(TopicRegistry, SerializedSamplesRelayUnchangedAndGarbageIsRefused) {
  const Participant a(LocalOptions("registry-a"));
  const Participant b(LocalOptions("registry-b"));
  const TopicType* type = FindTopicType(topics::kShipAttitude.name);
  ASSERT_NE(type, nullptr);
  const std::string in_topic = TestTopic() + "/in";
  const std::string out_topic = TestTopic() + "/out";
  Writer<msg::ShipAttitude> typed_writer(a, in_topic, kStreamWriterProfile);
  std::unique_ptr<AnyReader> any_reader = type->make_reader(b, in_topic, kStreamReaderProfile, "");
  std::unique_ptr<AnyWriter> any_writer = type->make_writer(b, out_topic, kStreamWriterProfile, "");
  Reader<msg::ShipAttitude> typed_reader(a, out_topic, kStreamReaderProfile);
  ASSERT_TRUE(typed_writer.WaitForMatched(seconds(10)));
  ASSERT_TRUE(any_writer->WaitForMatched(seconds(10)));
  EXPECT_EQ(any_reader->topic_name(), in_topic);

  msg::ShipAttitude sample;
  sample.source_id(7);
  sample.utc_unix_ns(1363352400123456789LL);
  sample.heading_deg(46.474586111);
  sample.pitch_deg(-0.25);
  sample.roll_deg(1.5);
  ASSERT_TRUE(typed_writer.Write(sample));
  ASSERT_TRUE(any_reader->WaitForData(milliseconds(5000)));
  std::vector<std::uint8_t> cdr;
  ASSERT_TRUE(any_reader->TakeSerialized(&cdr));
  ASSERT_GE(cdr.size(), 4u);
  EXPECT_EQ(cdr[0], 0x00);  // encapsulation: CDR, little endian
  EXPECT_EQ(cdr[1], 0x01);
  std::string error;
  ASSERT_TRUE(any_writer->WriteSerialized(cdr, &error)) << error;
  const std::optional<msg::ShipAttitude> relayed = typed_reader.WaitAndTakeOne(milliseconds(5000));
  ASSERT_TRUE(relayed.has_value());
  EXPECT_EQ(*relayed, sample);
  EXPECT_FALSE(any_reader->TakeSerialized(&cdr));

  EXPECT_FALSE(any_writer->WriteSerialized({0x00, 0x01}, &error));
  EXPECT_NE(error.find(out_topic), std::string::npos) << error;
  EXPECT_FALSE(any_writer->WriteSerialized({0x00, 0x01, 0x00, 0x00, 0x07}, &error));
}

}  // namespace
}  // namespace astrodeck::dds
