// Integration tests with recorded streams: the recordings under tests/data/recordings
// (written by tools/make_recordings.sh from the simulator through the real services) are
// replayed by a real `astrodeck replay` into real services, whose outputs a real
// `astrodeck record` records again; the new recording is compared with what the original
// run published, within the tolerances stated in each test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "astrodeck/dds/cdr.hpp"
#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/types.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/mcap/mcap.hpp"
#include "test_support.hpp"

namespace astrodeck::dds {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string Recording(const std::string& name) {
  return std::string(ASTRODECK_SOURCE_DIR) + "/tests/data/recordings/" + name;
}

// Every sample of `topic` in a recording, decoded, in file order.
template <typename T>
std::vector<T> Samples(const std::string& path, const TopicSpec& topic) {
  std::vector<T> samples;
  std::string error;
  std::unique_ptr<mcap::Reader> reader = mcap::Reader::Open(path, &error);
  EXPECT_NE(reader, nullptr) << error;
  if (reader == nullptr) return samples;
  EXPECT_TRUE(reader->ReadAll(
      [&](const mcap::Channel& channel, const mcap::Message& message) {
        if (channel.topic != topic.name) return true;
        T sample;
        EXPECT_TRUE(FromCdr(message.data, &sample)) << topic.name;
        samples.push_back(sample);
        return true;
      },
      &error))
      << error;
  EXPECT_TRUE(reader->info().problems.empty()) << path << ": " << reader->info().problems.front();
  return samples;
}

// The fused ship attitudes of a recording by epoch.
std::map<std::int64_t, msg::ShipAttitude> Fused(const std::string& path) {
  std::map<std::int64_t, msg::ShipAttitude> fused;
  for (const msg::ShipAttitude& m : Samples<msg::ShipAttitude>(path, topics::kShipAttitude)) {
    if (m.source_id() == msg::SOURCE_ID_FUSED) fused[m.utc_unix_ns()] = m;
  }
  return fused;
}

double AngleArcsec(double a_deg, double b_deg) { return std::abs(std::remainder(a_deg - b_deg, 360.0)) * 3600.0; }

int WaitForExit(test::ChildProcess* process, std::chrono::seconds limit) {
  const auto deadline = Clock::now() + limit;
  while (process->Running() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return process->Stop(std::chrono::seconds(2));
}

class RecordedStreams : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("astrodeck_streams_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    domain_ = test::TestDomainId();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> Dds() const {
    return {"--domain", std::to_string(domain_), "--dds-profile", kParticipantProfileLocal};
  }
  std::vector<std::string> WithDds(std::vector<std::string> argv) const {
    for (const std::string& a : Dds()) argv.push_back(a);
    return argv;
  }
  test::ChildProcess Start(const std::vector<std::string>& argv) const { return test::ChildProcess(WithDds(argv)); }

  // Replays `topics` of `recording` into the running services (all of them up and matched
  // first), while `astrodeck record` records `outputs`; returns the new recording's path once
  // the sample `done` says the services have published their last output.
  template <typename T>
  std::string ReplayAndRecord(const Participant& participant, const std::string& recording, const std::string& topics,
                              const std::string& outputs, Reader<T>* watch, int services,
                              const std::function<bool(const T&)>& done) {
    const std::string out = (dir_ / "replayed.mcap").string();
    // The recorder says on stderr when each of its topics has matched the services' writers
    // (--wait-for-writers): until then it would miss their first outputs.
    const std::string record_log = (dir_ / "record.err").string();
    std::string record_command = std::string("exec ") + ASTRODECK_EXE + " record --out " + out + " --topics " + outputs +
                                 " --wait-for-writers " + std::to_string(services);
    for (const std::string& a : Dds()) record_command += " " + a;
    test::ChildProcess recorder({"/bin/sh", "-c", record_command + " 2>" + record_log});
    // Every service is up once this reader sees them all as writers.
    EXPECT_TRUE(watch->WaitForMatched(std::chrono::seconds(60), services)) << "the services did not come up";
    const auto record_deadline = Clock::now() + std::chrono::seconds(40);
    bool recorder_ready = false;
    while (!recorder_ready && Clock::now() < record_deadline && recorder.Running()) {
      std::ifstream log(record_log);
      for (std::string line; !recorder_ready && std::getline(log, line);) {
        recorder_ready = line.find("matched writer(s)") != std::string::npos;
      }
      if (!recorder_ready) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_TRUE(recorder_ready) << "the recorder did not hear every service's writers";
    // `watch` seeing a service's writer does not mean that writer has taken in `watch` yet, and
    // until it has, its outputs are dropped (volatile). This participant announces its readers
    // in order over reliable discovery: a status from every service, on a reader announced
    // after `watch`, means each of them has matched `watch` too.
    Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);
    std::set<std::uint32_t> heard;
    const auto status_deadline = Clock::now() + std::chrono::seconds(30);
    while (static_cast<int>(heard.size()) < services && Clock::now() < status_deadline) {
      if (!status.WaitForData(std::chrono::milliseconds(200))) continue;
      for (const msg::ServiceStatus& m : status.TakeAll()) {
        if (m.kind() == msg::SERVICE_KIND_SENSOR || m.kind() == msg::SERVICE_KIND_FUSION) heard.insert(m.service_id());
      }
    }
    EXPECT_GE(static_cast<int>(heard.size()), services) << "not every service's status arrived";
    // --readers: every replayed topic waits for each service's reader (the services read
    // every topic they are given here).
    test::ChildProcess replay = Start(
        {ASTRODECK_EXE, "replay", recording, "--topics", topics, "--wait", "30", "--readers", std::to_string(services)});
    bool finished = false;
    // Well inside the test's timeout, so that a missing output is reported (the recordings
    // span under 60 s).
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (!finished && Clock::now() < deadline) {
      if (!watch->WaitForData(std::chrono::milliseconds(200))) continue;
      for (const T& sample : watch->TakeAll()) finished = finished || done(sample);
    }
    EXPECT_TRUE(finished) << "the services never published their last output";
    const int replay_status = WaitForExit(&replay, std::chrono::seconds(60));
    EXPECT_TRUE(WIFEXITED(replay_status) && WEXITSTATUS(replay_status) == 0) << "replay status " << replay_status;
    // The last output was seen here; the recorder, subscribed as long, has it too once its
    // reliable reader acknowledged: SIGTERM closes its file after what it took.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const int record_status = recorder.Stop(std::chrono::seconds(20));
    EXPECT_TRUE(WIFEXITED(record_status) && WEXITSTATUS(record_status) == 0) << "record status " << record_status;
    return out;
  }

  fs::path dir_;
  std::uint32_t domain_ = 0;
};

// Fusion alone, on the recorded heads: the same fused attitude at (nearly) every epoch.
// Tolerances: `min_share` of the recorded fused epochs fused again with the same status, and
// of those 90 % within 0.05" on heading, pitch and roll with sigmas within 1 %, every one
// within 1" and 30 %. The same code on the same inputs; what may differ is what had arrived
// when an epoch was fused (the first epochs' time alignment uses the INS rate or, before it
// arrives, the attitude history), as on the ship.
void ExpectFusedAsRecorded(const std::map<std::int64_t, msg::ShipAttitude>& recorded,
                           const std::map<std::int64_t, msg::ShipAttitude>& replayed, double min_share) {
  int matched = 0, compared = 0, identical = 0;
  double worst = 0.0, worst_sigma = 0.0;
  for (const auto& [epoch, original] : recorded) {
    if (original.status() != msg::SOLUTION_OK && original.status() != msg::SOLUTION_DEGRADED) continue;
    ++compared;
    const auto again = replayed.find(epoch);
    if (again == replayed.end() || again->second.status() != original.status()) continue;
    ++matched;
    const msg::ShipAttitude& a = again->second;
    EXPECT_EQ(a.heads_used_mask(), original.heads_used_mask()) << epoch;
    const double angle = std::max({AngleArcsec(a.heading_deg(), original.heading_deg()),
                                   AngleArcsec(a.pitch_deg(), original.pitch_deg()),
                                   AngleArcsec(a.roll_deg(), original.roll_deg())});
    double sigma = 0.0;
    for (std::size_t i = 0; i < 9; i += 4) {
      sigma = std::max(sigma, std::abs(a.covariance_deck()[i] / original.covariance_deck()[i] - 1.0));
    }
    worst = std::max(worst, angle);
    worst_sigma = std::max(worst_sigma, sigma);
    if (angle <= 0.05 && sigma <= 0.01) ++identical;
  }
  ASSERT_GT(compared, 20);
  std::printf("[measured] %d of %d recorded epochs fused again with the same status, %d of them within 0.05\" and 1 %%; "
              "largest differences %.4f\" and %.1f %% (variance)\n",
              matched, compared, identical, worst, 100.0 * worst_sigma);
  EXPECT_GE(matched, static_cast<int>(min_share * compared));
  EXPECT_GE(identical, static_cast<int>(0.9 * matched));
  EXPECT_LE(worst, 1.0);
  EXPECT_LE(worst_sigma, 0.3);
}

TEST_F(RecordedStreams, FusionReproducesTheRecordedSeaRun) {
  const std::string recording = Recording("at-sea.mcap");
  const std::map<std::int64_t, msg::ShipAttitude> recorded = Fused(recording);
  ASSERT_FALSE(recorded.empty());
  const std::int64_t last_epoch = recorded.rbegin()->first;

  const Participant participant(test::LocalParticipantOptions(domain_));
  Reader<msg::ShipAttitude> ships(participant, topics::kShipAttitude);
  test::ChildProcess fusion = Start({ASTRODECK_FUSION_EXE, "--config", "config/fusion.yaml"});
  // The watch reader matches fusion's writer; the recorder is a reader, seen by fusion.
  const std::string out = ReplayAndRecord<msg::ShipAttitude>(
      participant, recording, "star_observations,installation_calibration,angular_rate", "ship_attitude,head_alignment", &ships, 1,
      [&](const msg::ShipAttitude& m) { return m.source_id() == msg::SOURCE_ID_FUSED && m.utc_unix_ns() >= last_epoch; });
  const std::map<std::int64_t, msg::ShipAttitude> replayed = Fused(out);
  ExpectFusedAsRecorded(recorded, replayed, 0.95);
  int fused_ok = 0;
  for (const auto& [epoch, m] : replayed) fused_ok += m.status() == msg::SOLUTION_OK && m.heads_used_mask() == 3u;
  EXPECT_GE(fused_ok, 80);  // both heads at most of A1's 100 frames (a head with too few stars in a frame is left out)
}

TEST_F(RecordedStreams, FusionDegradesAndRecoversOnTheRecordedFault) {
  const std::string recording = Recording("fault.mcap");
  const std::map<std::int64_t, msg::ShipAttitude> recorded = Fused(recording);
  ASSERT_FALSE(recorded.empty());
  const std::int64_t last_epoch = recorded.rbegin()->first;
  // The recording holds both heads, then A1 alone (A2 killed), then both again.
  auto phases = [](const std::map<std::int64_t, msg::ShipAttitude>& fused) {
    std::string sequence;
    for (const auto& [epoch, m] : fused) {
      const char c = m.status() == msg::SOLUTION_OK ? 'F' : m.status() == msg::SOLUTION_DEGRADED ? 's' : '-';
      if (sequence.empty() || sequence.back() != c) sequence += c;
    }
    return sequence;
  };
  ASSERT_NE(phases(recorded).find("FsF"), std::string::npos) << phases(recorded);

  const Participant participant(test::LocalParticipantOptions(domain_));
  Reader<msg::ShipAttitude> ships(participant, topics::kShipAttitude);
  test::ChildProcess fusion = Start({ASTRODECK_FUSION_EXE, "--config", "config/fusion.yaml"});
  const std::string out = ReplayAndRecord<msg::ShipAttitude>(
      participant, recording, "star_observations,installation_calibration,angular_rate", "ship_attitude", &ships, 1,
      [&](const msg::ShipAttitude& m) { return m.source_id() == msg::SOURCE_ID_FUSED && m.utc_unix_ns() >= last_epoch; });
  const std::map<std::int64_t, msg::ShipAttitude> replayed = Fused(out);
  EXPECT_NE(phases(replayed).find("FsF"), std::string::npos) << phases(replayed);
  ExpectFusedAsRecorded(recorded, replayed, 0.9);
  // While A2 was dead, A1 alone (a head can also drop out for a frame of too few stars).
  int a1_alone = 0;
  for (const auto& [epoch, m] : replayed) a1_alone += m.status() == msg::SOLUTION_DEGRADED && m.heads_used_mask() == 1u;
  EXPECT_GE(a1_alone, 10);
}

// In dock (the paper's Table 3): fusion on the recorded dock night gives the theodolite's
// heading and the level's pitch and roll, as the original run did. Tolerances: as above for
// the original, and 1" from the dock reference on every axis.
TEST_F(RecordedStreams, FusionInDockGivesTheReferenceAttitude) {
  const std::string recording = Recording("dock.mcap");
  const std::map<std::int64_t, msg::ShipAttitude> recorded = Fused(recording);
  ASSERT_FALSE(recorded.empty());
  const std::vector<msg::ReferenceAttitude> reference =
      Samples<msg::ReferenceAttitude>(recording, topics::kReferenceAttitude);
  ASSERT_FALSE(reference.empty());
  const std::int64_t last_epoch = recorded.rbegin()->first;

  const Participant participant(test::LocalParticipantOptions(domain_));
  Reader<msg::ShipAttitude> ships(participant, topics::kShipAttitude);
  test::ChildProcess fusion = Start({ASTRODECK_FUSION_EXE, "--config", "config/fusion.yaml"});
  const std::string out = ReplayAndRecord<msg::ShipAttitude>(
      participant, recording, "star_observations,installation_calibration", "ship_attitude", &ships, 1,
      [&](const msg::ShipAttitude& m) { return m.source_id() == msg::SOURCE_ID_FUSED && m.utc_unix_ns() >= last_epoch; });
  const std::map<std::int64_t, msg::ShipAttitude> replayed = Fused(out);
  ExpectFusedAsRecorded(recorded, replayed, 0.95);
  const msg::ReferenceAttitude& truth = reference.back();
  double worst = 0.0;
  int fused = 0;
  for (const auto& [epoch, m] : replayed) {
    if (m.status() != msg::SOLUTION_OK) continue;
    ++fused;
    worst = std::max({worst, AngleArcsec(m.heading_deg(), truth.heading_deg()), AngleArcsec(m.pitch_deg(), truth.pitch_deg()),
                      AngleArcsec(m.roll_deg(), truth.roll_deg())});
  }
  std::printf("[measured] %d fused dock epochs, largest difference from the dock reference %.3f\"\n", fused, worst);
  EXPECT_GT(fused, 30);
  EXPECT_LE(worst, 1.0);
}

// The sensor services, on recorded raw images, with the calibrations the recorded services
// published (InstallationCalibration, written back to files): the same attitude of every
// frame, from the same stars. Tolerance: 0.01" (the same images through the same pipeline).
TEST_F(RecordedStreams, SensorServicesReproduceTheirAttitudesFromRecordedImages) {
  const std::string recording = Recording("dock-images.mcap");
  std::map<std::pair<std::uint32_t, std::int64_t>, msg::SensorAttitude> recorded;
  for (const msg::SensorAttitude& m : Samples<msg::SensorAttitude>(recording, topics::kSensorAttitude)) {
    if (m.status() == msg::ATTITUDE_OK) recorded[{m.sensor_id(), m.utc_unix_ns()}] = m;
  }
  ASSERT_GE(recorded.size(), 3u);

  for (const msg::InstallationCalibration& m :
       Samples<msg::InstallationCalibration>(recording, topics::kInstallationCalibration)) {
    std::string error;
    ASSERT_TRUE(io::WriteCalibrationFile((dir_ / ("cal-a" + std::to_string(m.sensor_id()) + ".yaml")).string(),
                                         CalibrationFromMsg(m), &error))
        << error;
  }
  const Participant participant(test::LocalParticipantOptions(domain_));
  Reader<msg::SensorAttitude> attitudes(participant, topics::kSensorAttitude);
  std::vector<std::unique_ptr<test::ChildProcess>> sensors;
  for (int s : {1, 2}) {
    sensors.push_back(std::make_unique<test::ChildProcess>(WithDds({ASTRODECK_SENSOR_EXE, "--config", "config/sensors/a" + std::to_string(s) + ".yaml",
                             "--environment", "config/site.yaml", "--mode", "measure", "--calibration-file",
                             (dir_ / ("cal-a" + std::to_string(s) + ".yaml")).string(), "--cache-dir",
                             ASTRODECK_TEST_CACHE_DIR})));
  }
  std::map<std::pair<std::uint32_t, std::int64_t>, msg::SensorAttitude> seen;
  const std::string out = ReplayAndRecord<msg::SensorAttitude>(
      participant, recording, "raw_image,reference_attitude,weather,ship_position", "sensor_attitude,star_observations", &attitudes, 2,
      [&](const msg::SensorAttitude& m) {
        seen[{m.sensor_id(), m.utc_unix_ns()}] = m;
        for (const auto& [key, original] : recorded) {
          if (seen.count(key) == 0) return false;
        }
        return true;
      });
  std::map<std::pair<std::uint32_t, std::int64_t>, msg::SensorAttitude> replayed;
  for (const msg::SensorAttitude& m : Samples<msg::SensorAttitude>(out, topics::kSensorAttitude)) {
    replayed[{m.sensor_id(), m.utc_unix_ns()}] = m;
  }
  double worst = 0.0;
  for (const auto& [key, original] : recorded) {
    ASSERT_EQ(replayed.count(key), 1u) << "sensor " << key.first << " frame at " << key.second;
    const msg::SensorAttitude& again = replayed.at(key);
    EXPECT_EQ(again.status(), msg::ATTITUDE_OK);
    EXPECT_EQ(again.identified(), original.identified());
    const msg::Quaternion& a = again.q_dp_from_sensor();
    const msg::Quaternion& b = original.q_dp_from_sensor();
    const double dot = std::abs(a.w() * b.w() + a.x() * b.x() + a.y() * b.y() + a.z() * b.z());
    worst = std::max(worst, 2.0 * std::acos(std::min(1.0, dot)) * 180.0 / M_PI * 3600.0);
  }
  std::printf("[measured] %zu frames, largest attitude difference %.5f\"\n", recorded.size(), worst);
  EXPECT_LE(worst, 0.01);
  EXPECT_FALSE(Samples<msg::StarObservations>(out, topics::kStarObservations).empty());
}

}  // namespace
}  // namespace astrodeck::dds
