// astrodeck record and replay between real processes: this test publishes ship attitudes,
// a real `astrodeck record` writes them to MCAP, the MCAP project's own reader (Node, npm
// @mcap/core + Foxglove's omgidl deserializer) checks the file, and a real `astrodeck
// replay` republishes it to a subscriber here. A recorder killed with SIGKILL leaves a file
// that still replays.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "astrodeck/dds/cdr.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/types.hpp"
#include "astrodeck/dds/writer.hpp"
#include "astrodeck/mcap/mcap.hpp"
#include "test_support.hpp"

namespace astrodeck::dds {
namespace {

namespace fs = std::filesystem;

class RecordReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("astrodeck_record_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static msg::ShipAttitude Attitude(int k) {
    msg::ShipAttitude a;
    a.source_id(k % 2 == 0 ? msg::SOURCE_ID_FUSED : msg::SOURCE_ID_A1);
    a.utc_unix_ns(1'700'000'000'000'000'000LL + static_cast<std::int64_t>(k) * 20'000'000LL);
    a.heading_deg(10.0 + 0.123456789 * k);
    a.pitch_deg(-0.5 + 0.001 * k);
    a.roll_deg(2.0 - 0.01 * k);
    a.status(msg::SOLUTION_OK);
    return a;
  }

  // Publishes `count` attitudes, 20 ms apart, once the recorder's reader has matched, and
  // waits until it acknowledged all of them.
  static void PublishAttitudes(const Participant& participant, int count) {
    Writer<msg::ShipAttitude> writer(participant, topics::kShipAttitude);
    ASSERT_TRUE(writer.WaitForMatched(std::chrono::seconds(20))) << "the recorder did not subscribe";
    for (int k = 0; k < count; ++k) {
      ASSERT_TRUE(writer.Write(Attitude(k)));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(writer.WaitForAcknowledgments(std::chrono::seconds(20)));
  }

  // `astrodeck record` of `count` attitudes published from `participant`, closed cleanly
  // (SIGTERM) into `out`.
  void RecordAttitudes(const Participant& participant, const std::string& out, std::uint32_t domain, int count) {
    test::ChildProcess recorder = Record(out, domain);
    PublishAttitudes(participant, count);
    const int status = recorder.Stop(std::chrono::seconds(20));
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "record exit status " << status;
  }

  test::ChildProcess Record(const std::string& out, std::uint32_t domain) {
    return test::ChildProcess({ASTRODECK_EXE, "record", "--out", out, "--topics", "ship_attitude,service_status",
                               "--domain", std::to_string(domain), "--dds-profile", kParticipantProfileLocal});
  }

  fs::path dir_;
};

std::map<std::int64_t, msg::ShipAttitude> ReadAttitudes(const std::string& path, mcap::FileInfo* info) {
  std::map<std::int64_t, msg::ShipAttitude> attitudes;
  std::string error;
  std::unique_ptr<mcap::Reader> reader = mcap::Reader::Open(path, &error);
  EXPECT_NE(reader, nullptr) << error;
  if (reader == nullptr) return attitudes;
  EXPECT_TRUE(reader->ReadAll(
      [&](const mcap::Channel& channel, const mcap::Message& message) {
        EXPECT_EQ(channel.topic, topics::kShipAttitude.name);
        msg::ShipAttitude attitude;
        EXPECT_TRUE(FromCdr(message.data, &attitude));
        EXPECT_GE(message.log_time_ns, message.publish_time_ns - 1'000'000'000ull);  // one host, one clock
        attitudes[attitude.utc_unix_ns()] = attitude;
        return true;
      },
      &error))
      << error;
  *info = reader->info();
  return attitudes;
}

TEST_F(RecordReplay, RecordsEverySampleAsRealMcapAndReplaysItUnchanged) {
  constexpr int kCount = 40;
  const std::uint32_t domain = test::TestDomainId();
  const std::string file = (dir_ / "run.mcap").string();
  {
    const Participant participant(test::LocalParticipantOptions(domain));
    ASSERT_NO_FATAL_FAILURE(RecordAttitudes(participant, file, domain, kCount));
  }
  ASSERT_TRUE(fs::exists(file));
  EXPECT_FALSE(fs::exists(file + ".part"));

  // Our reader: every sample, CRCs and summary sound.
  mcap::FileInfo info;
  const std::map<std::int64_t, msg::ShipAttitude> recorded = ReadAttitudes(file, &info);
  EXPECT_TRUE(info.problems.empty()) << info.problems.front();
  EXPECT_FALSE(info.truncated);
  ASSERT_EQ(recorded.size(), static_cast<std::size_t>(kCount));
  for (int k = 0; k < kCount; ++k) {
    const msg::ShipAttitude want = Attitude(k);
    ASSERT_EQ(recorded.count(want.utc_unix_ns()), 1u) << k;
    EXPECT_EQ(recorded.at(want.utc_unix_ns()).heading_deg(), want.heading_deg());
    EXPECT_EQ(recorded.at(want.utc_unix_ns()).source_id(), want.source_id());
  }
  ASSERT_EQ(info.channels.size(), 2u);
  const mcap::Channel& channel = info.channels.begin()->second;
  EXPECT_EQ(channel.topic, topics::kShipAttitude.name);
  EXPECT_EQ(channel.message_encoding, "cdr");
  EXPECT_EQ(channel.metadata.at("key"), "source_id");
  EXPECT_EQ(channel.metadata.at("writer_qos_profile"), topics::kShipAttitude.writer_profile);
  const mcap::Schema& schema = info.schemas.at(channel.schema_id);
  EXPECT_EQ(schema.name, "astrodeck::msg::ShipAttitude");
  EXPECT_EQ(schema.encoding, "omgidl");
  EXPECT_EQ(schema.data.find("#include"), std::string::npos);
  EXPECT_NE(schema.data.find("struct Quaternion"), std::string::npos);  // common.idl flattened in

  // The MCAP project's reader and Foxglove's omgidl deserializer, with the published headings.
  const std::string checker = std::string(ASTRODECK_SOURCE_DIR) + "/tools/mcap-check";
  ASSERT_TRUE(fs::exists(checker + "/node_modules/@mcap/core"))
      << "the npm packages of tools/mcap-check are not installed: run tools/setup.sh deps";
  {
    std::ofstream expect(dir_ / "expect.json");
    expect.precision(17);
    expect << "{\"min_messages\": {\"" << topics::kShipAttitude.name << "\": " << kCount << "}, \"ship_attitude\": [";
    for (int k = 0; k < kCount; ++k) {
      const msg::ShipAttitude a = Attitude(k);
      expect << (k > 0 ? ", " : "") << "{\"source_id\": " << a.source_id() << ", \"utc_unix_ns\": \""
             << a.utc_unix_ns() << "\", \"heading_deg\": " << a.heading_deg() << "}";
    }
    expect << "], \"tolerance_deg\": 0}\n";
  }
  test::ChildProcess node({"/usr/bin/env", "node", checker + "/check.js", file, (dir_ / "expect.json").string()});
  for (int i = 0; i < 600 && node.Running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int node_status = node.Stop(std::chrono::seconds(1));
  EXPECT_TRUE(WIFEXITED(node_status) && WEXITSTATUS(node_status) == 0)
      << "tools/mcap-check/check.js rejected " << file << " (status " << node_status << ")";

  // Replay at the recorded pace into a subscriber: every sample back, no faster than recorded.
  const Participant participant(test::LocalParticipantOptions(domain));
  Reader<msg::ShipAttitude> reader(participant, topics::kShipAttitude);
  test::ChildProcess replay({ASTRODECK_EXE, "replay", file, "--domain", std::to_string(domain), "--dds-profile",
                             kParticipantProfileLocal, "--wait", "20"});
  std::map<std::int64_t, msg::ShipAttitude> replayed;
  std::int64_t first_ns = 0, last_ns = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (replayed.size() < static_cast<std::size_t>(kCount) && std::chrono::steady_clock::now() < deadline) {
    if (!reader.WaitForData(std::chrono::milliseconds(200))) continue;
    for (const auto& stamped : reader.TakeAllStamped()) {
      replayed[stamped.sample.utc_unix_ns()] = stamped.sample;
      if (first_ns == 0) first_ns = stamped.source_unix_ns;
      last_ns = stamped.source_unix_ns;
    }
  }
  const int replay_status = replay.Stop(std::chrono::seconds(20));
  EXPECT_TRUE(WIFEXITED(replay_status) && WEXITSTATUS(replay_status) == 0) << "replay exit status " << replay_status;
  ASSERT_EQ(replayed.size(), static_cast<std::size_t>(kCount));
  for (const auto& [stamp, attitude] : recorded) EXPECT_EQ(replayed.at(stamp).heading_deg(), attitude.heading_deg());
  const double recorded_span_s = static_cast<double>(info.counted.message_end_time_ns - info.counted.message_start_time_ns) * 1e-9;
  EXPECT_GE(static_cast<double>(last_ns - first_ns) * 1e-9, 0.9 * recorded_span_s);

  // A window of the recording (--start, --end, from the first message's log time): exactly
  // the messages logged inside it, and no other topic than asked for.
  std::set<std::int64_t> inside;
  {
    std::string error;
    std::unique_ptr<mcap::Reader> file_reader = mcap::Reader::Open(file, &error);
    ASSERT_NE(file_reader, nullptr) << error;
    std::uint64_t first_log = 0;
    ASSERT_TRUE(file_reader->ReadAll(
        [&](const mcap::Channel&, const mcap::Message& message) {
          if (first_log == 0) first_log = message.log_time_ns;
          const double t_s = static_cast<double>(message.log_time_ns - first_log) * 1e-9;
          msg::ShipAttitude attitude;
          if (t_s >= 0.2 && t_s <= 0.5 && FromCdr(message.data, &attitude)) inside.insert(attitude.utc_unix_ns());
          return true;
        },
        &error));
  }
  ASSERT_GT(inside.size(), 5u);
  test::ChildProcess window({ASTRODECK_EXE, "replay", file, "--start", "0.2", "--end", "0.5", "--topics",
                             "ship_attitude", "--domain", std::to_string(domain), "--dds-profile",
                             kParticipantProfileLocal, "--wait", "20"});
  std::set<std::int64_t> windowed;
  while (window.Running() || reader.WaitForData(std::chrono::milliseconds(500))) {
    if (!reader.WaitForData(std::chrono::milliseconds(100))) continue;
    for (const msg::ShipAttitude& a : reader.TakeAll()) windowed.insert(a.utc_unix_ns());
  }
  EXPECT_EQ(windowed, inside);
}

// `replay --readers 2` holds the first message until both subscribers have matched: the
// second one here subscribes 1.5 s after the first, past the one second the replay gives
// other readers without --readers. Both receive every sample.
TEST_F(RecordReplay, ReplayWithReadersWaitsForEverySubscriber) {
  constexpr int kCount = 20;
  const std::uint32_t domain = test::TestDomainId();
  const std::string file = (dir_ / "run.mcap").string();
  const Participant participant(test::LocalParticipantOptions(domain));
  ASSERT_NO_FATAL_FAILURE(RecordAttitudes(participant, file, domain, kCount));
  mcap::FileInfo info;
  const std::map<std::int64_t, msg::ShipAttitude> recorded = ReadAttitudes(file, &info);
  ASSERT_EQ(recorded.size(), static_cast<std::size_t>(kCount));

  Reader<msg::ShipAttitude> early(participant, topics::kShipAttitude);
  test::ChildProcess replay({ASTRODECK_EXE, "replay", file, "--topics", "ship_attitude", "--readers", "2", "--wait",
                             "30", "--domain", std::to_string(domain), "--dds-profile", kParticipantProfileLocal});
  ASSERT_TRUE(early.WaitForMatched(std::chrono::seconds(20))) << "the replay's writer did not appear";
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // a late subscriber, by construction
  const Participant late_participant(test::LocalParticipantOptions(domain));
  Reader<msg::ShipAttitude> late(late_participant, topics::kShipAttitude);
  std::set<std::int64_t> heard_early, heard_late;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while ((heard_early.size() < recorded.size() || heard_late.size() < recorded.size()) &&
         std::chrono::steady_clock::now() < deadline) {
    (void)early.WaitForData(std::chrono::milliseconds(100));
    for (const msg::ShipAttitude& a : early.TakeAll()) heard_early.insert(a.utc_unix_ns());
    for (const msg::ShipAttitude& a : late.TakeAll()) heard_late.insert(a.utc_unix_ns());
  }
  const int status = replay.Stop(std::chrono::seconds(20));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "replay exit status " << status;
  EXPECT_EQ(heard_early.size(), recorded.size());
  EXPECT_EQ(heard_late.size(), recorded.size()) << "the late subscriber missed samples";
}

TEST_F(RecordReplay, AKilledRecorderLeavesAFileThatStillReplays) {
  constexpr int kCount = 30;
  const std::uint32_t domain = test::TestDomainId();
  const std::string file = (dir_ / "killed.mcap").string();
  const Participant participant(test::LocalParticipantOptions(domain));
  test::ChildProcess recorder = Record(file, domain);
  PublishAttitudes(participant, kCount);
  // The recorder closes a chunk within a second: wait for the file to hold all of them.
  mcap::FileInfo info;
  for (int i = 0; i < 100; ++i) {
    if (fs::exists(file + ".part") && ReadAttitudes(file + ".part", &info).size() == kCount) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ::kill(recorder.pid(), SIGKILL);
  recorder.Stop(std::chrono::seconds(5));
  EXPECT_FALSE(fs::exists(file));
  ASSERT_TRUE(fs::exists(file + ".part"));
  const std::map<std::int64_t, msg::ShipAttitude> recovered = ReadAttitudes(file + ".part", &info);
  EXPECT_TRUE(info.truncated);
  EXPECT_EQ(recovered.size(), static_cast<std::size_t>(kCount));
  // `replay --info` reads it and says it was not closed; exit 0 (readable).
  test::ChildProcess check({ASTRODECK_EXE, "replay", "--info", file + ".part"});
  for (int i = 0; i < 300 && check.Running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int status = check.Stop(std::chrono::seconds(1));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "replay --info status " << status;
  // A second recording never overwrites the first's .part.
  test::ChildProcess again({ASTRODECK_EXE, "record", "--out", file, "--duration", "1"});
  for (int i = 0; i < 300 && again.Running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int again_status = again.Stop(std::chrono::seconds(1));
  EXPECT_TRUE(WIFEXITED(again_status) && WEXITSTATUS(again_status) == 1) << "status " << again_status;
}

}  // namespace
}  // namespace astrodeck::dds
