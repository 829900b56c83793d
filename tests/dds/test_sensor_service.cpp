// The per-sensor services end to end, every part real and in its own process: the simulator
// publishes the paper's dock night live, two astrodeck-sensor processes (A1, A2) calibrate
// from it and then measure, and this test subscribes like the fusion service would. It also
// injects bad frames and checks the services stay up and say what was wrong. Truth (the
// scenario's true installation) is read here only, to judge the results.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>

#include <chrono>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "astrodeck/core/scenario.hpp"
#include "astrodeck/dds/convert.hpp"
#include "astrodeck/dds/participant.hpp"
#include "astrodeck/dds/reader.hpp"
#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/writer.hpp"
#include "astrodeck/io/calibration_file.hpp"
#include "astrodeck/io/config_loader.hpp"
#include "test_support.hpp"

namespace astrodeck::dds {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

std::vector<std::string> SensorArgs(int sensor, std::uint32_t domain, const std::string& calibration_file,
                                    const std::string& mode, int frames) {
  return {ASTRODECK_SENSOR_EXE, "--config", "config/sensors/a" + std::to_string(sensor) + ".yaml", "--environment",
          "config/site.yaml", "--mode", mode, "--calibration-frames", std::to_string(frames), "--calibration-file",
          calibration_file, "--domain", std::to_string(domain), "--dds-profile", kParticipantProfileLocal, "--cache-dir",
          ASTRODECK_TEST_CACHE_DIR};
}

struct Collected {
  std::map<std::uint32_t, msg::InstallationCalibration> calibrations;
  std::map<std::uint32_t, std::vector<msg::SensorAttitude>> attitudes;
  std::map<std::uint32_t, std::vector<msg::ShipAttitude>> ships;
  std::map<std::uint32_t, msg::ServiceStatus> status;
  int observation_samples = 0;
};

TEST(SensorService, TwoServicesCalibrateFromALiveSimulatorAndSurviveBadFrames) {
  const std::uint32_t domain = test::TestDomainId();
  const Participant participant(test::LocalParticipantOptions(domain));
  Reader<msg::InstallationCalibration> calibrations(participant, topics::kInstallationCalibration);
  Reader<msg::SensorAttitude> attitudes(participant, topics::kSensorAttitude);
  Reader<msg::ShipAttitude> ships(participant, topics::kShipAttitude);
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);
  Reader<msg::StarObservations> observations(participant, topics::kStarObservations);
  Writer<msg::RawImage> bad_images(participant, topics::kRawImage);

  const std::string dir = ::testing::TempDir() + "astrodeck_service_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cal[3] = {"", dir + "/cal-a1.yaml", dir + "/cal-a2.yaml"};
  constexpr int kCalibrationFrames = 20;
  constexpr int kFrames = 40;
  test::ChildProcess a1(SensorArgs(1, domain, cal[1], "calibrate", kCalibrationFrames));
  test::ChildProcess a2(SensorArgs(2, domain, cal[2], "calibrate", kCalibrationFrames));
  ASSERT_TRUE(status.WaitForMatched(std::chrono::seconds(30), 2)) << "sensor services did not come up";
  ASSERT_TRUE(bad_images.WaitForMatched(std::chrono::seconds(30), 2));
  // Volatile replies written before this reader matched would be lost: wait for both writers.
  ASSERT_TRUE(attitudes.WaitForMatched(std::chrono::seconds(30), 2));

  Collected got;
  auto drain = [&] {
    for (auto& m : calibrations.TakeAll()) got.calibrations[m.sensor_id()] = m;
    for (auto& m : attitudes.TakeAll()) got.attitudes[m.sensor_id()].push_back(m);
    for (auto& m : ships.TakeAll()) got.ships[m.source_id()].push_back(m);
    std::vector<msg::ServiceStatus> heartbeats = status.TakeAll();
    for (const auto& m : heartbeats) got.status[m.sensor_id()] = m;
    got.observation_samples += static_cast<int>(observations.TakeAll().size());
    return heartbeats;
  };
  auto replied = [&](std::uint32_t sensor, std::uint64_t seq) {
    for (const auto& m : got.attitudes[sensor]) {
      if (m.frame_seq() == seq) return true;
    }
    return false;
  };
  // Bad frames before and during the run: wrong size, and a payload that does not match its
  // header. Each must come back as ATTITUDE_BAD_IMAGE, never a crash. They go one at a time,
  // each after both services answered the previous one: raw images are KEEP_LAST 2, so a
  // burst behind a simulated frame could be dropped by a busy service (a lost frame is
  // allowed for live images, but then this test could not count them).
  auto send_bad = [&](std::uint64_t seq) {
    for (const bool torn : {false, true}) {
      const std::uint64_t this_seq = seq + (torn ? 1 : 0);
      for (std::uint32_t sensor : {msg::SENSOR_ID_A1, msg::SENSOR_ID_A2}) {
        msg::RawImage image;
        image.sensor_id(sensor);
        image.frame_seq(this_seq);
        image.utc_unix_ns(1363352400000000000LL);
        SetImage(cv::Mat(480, 640, CV_16UC1, cv::Scalar(300)), &image);
        if (torn) image.data().resize(1000);
        EXPECT_TRUE(bad_images.Write(image));
      }
      const auto wait_until = Clock::now() + std::chrono::seconds(30);
      while (Clock::now() < wait_until && !(replied(1, this_seq) && replied(2, this_seq))) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        drain();
      }
      EXPECT_TRUE(replied(1, this_seq) && replied(2, this_seq)) << "no answer to bad frame " << this_seq;
    }
  };
  // A service's attitude writer matches this reader a moment after this reader matched it
  // (each side learns of the other from its own discovery message); until then its samples are
  // dropped. So warm up with a bad frame per head, sent again until both answered; the totals
  // below allow for the answers lost before that.
  constexpr std::uint64_t kWarmUpSeq = 80000;
  int warm_up_sent = 0;
  for (int attempt = 0; attempt < 15 && !(replied(1, kWarmUpSeq) && replied(2, kWarmUpSeq)); ++attempt) {
    for (std::uint32_t sensor : {msg::SENSOR_ID_A1, msg::SENSOR_ID_A2}) {
      msg::RawImage image;
      image.sensor_id(sensor);
      image.frame_seq(kWarmUpSeq);
      image.utc_unix_ns(1363352400000000000LL);
      SetImage(cv::Mat(480, 640, CV_16UC1, cv::Scalar(300)), &image);
      EXPECT_TRUE(bad_images.Write(image));
    }
    ++warm_up_sent;
    const auto wait_until = Clock::now() + std::chrono::seconds(2);
    while (Clock::now() < wait_until && !(replied(1, kWarmUpSeq) && replied(2, kWarmUpSeq))) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      drain();
    }
  }
  ASSERT_TRUE(replied(1, kWarmUpSeq) && replied(2, kWarmUpSeq)) << "the services never answered a frame";
  auto warm_up_replies = [&](std::uint32_t sensor) {
    int n = 0;
    for (const auto& m : got.attitudes[sensor]) n += m.frame_seq() == kWarmUpSeq ? 1 : 0;
    return n;
  };
  auto lost_before_match = [&](std::uint32_t sensor) {
    return static_cast<std::size_t>(warm_up_sent - warm_up_replies(sensor));
  };
  send_bad(90000);

  test::ChildProcess simulate({ASTRODECK_EXE, "simulate", "config/scenarios/paper-dock.yaml", "--publish", "--domain",
                               std::to_string(domain), "--dds-profile", kParticipantProfileLocal, "--rate", "1",
                               "--frames", std::to_string(kFrames), "--wait-for-readers", "2"});
  bool sent_mid_run = false;
  const auto deadline = Clock::now() + std::chrono::seconds(90);
  while (Clock::now() < deadline && simulate.Running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    drain();
    if (!sent_mid_run && got.attitudes[1].size() >= 5) {
      send_bad(90010);
      sent_mid_run = true;
    }
  }
  ASSERT_FALSE(simulate.Running()) << "simulator did not finish";
  // The simulator waited for every image to be acknowledged before it exited. The services
  // are done when two heartbeats sent after that agree with what arrived here.
  {
    const std::int64_t exit_ns = NowUtcUnixNs();
    std::map<std::uint32_t, int> settled;
    const auto settle_deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < settle_deadline && !(settled[1] >= 2 && settled[2] >= 2)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      for (const auto& m : drain()) {
        if (m.utc_unix_ns() <= exit_ns) continue;
        const bool agrees = m.frames_processed() == got.attitudes[m.sensor_id()].size() + lost_before_match(m.sensor_id());
        settled[m.sensor_id()] = agrees ? settled[m.sensor_id()] + 1 : 0;
      }
    }
    ASSERT_TRUE(settled[1] >= 2 && settled[2] >= 2) << "services did not settle after the simulator finished";
  }
  {
    int ok_frames = 0;
    for (std::uint32_t sensor : {1u, 2u}) {
      for (const auto& m : got.attitudes[sensor]) ok_frames += m.status() == msg::ATTITUDE_OK ? 1 : 0;
    }
    EXPECT_EQ(got.observation_samples, ok_frames);  // star observations for every solved frame
  }

  const io::Loaded<ScenarioConfig> scenario = io::LoadScenarioConfig("config/scenarios/paper-dock.yaml");
  ASSERT_TRUE(scenario.ok()) << scenario.ErrorText();
  for (std::uint32_t sensor : {1u, 2u}) {
    SCOPED_TRACE("A" + std::to_string(sensor));
    // Calibration, published durable and saved atomically, against truth.
    ASSERT_EQ(got.calibrations.count(sensor), 1u) << "no calibration published";
    const InstallationCalibration published = CalibrationFromMsg(got.calibrations[sensor]);
    const AngleTripleArcsec error = InstallationDifferenceArcsec(
        published.angles, InstallationAnglesFromDeg(scenario.value.sensors[sensor - 1].true_installation));
    const double d_az = error.azimuth, d_el = error.elevation, d_roll = error.roll;
    EXPECT_LE(std::abs(d_az), 1.0);
    EXPECT_LE(std::abs(d_el), 1.0);
    EXPECT_LE(std::abs(d_roll), 10.0);
    EXPECT_GE(published.frames_used, kCalibrationFrames - 1);
    const auto saved = io::ReadCalibrationFile(cal[sensor]);
    ASSERT_TRUE(saved.ok()) << saved.ErrorText();
    EXPECT_LT(RotationAngleBetween(saved.value.R_deck_from_sensor, published.R_deck_from_sensor), 1e-12);
    std::printf("[measured] service A%u calibration (%d frames): dA cosE %.3f\", dE %.3f\", dg %.3f\"\n", sensor,
                published.frames_used, d_az, d_el, d_roll);

    // A sensor attitude for every frame received, the bad ones flagged. Raw images are
    // KEEP_LAST 2 (a live service wants the newest frame): on a loaded machine a service
    // may skip a few frames, never report them wrong.
    int ok = 0, bad = 0, received = 0;
    for (const msg::SensorAttitude& m : got.attitudes[sensor]) {
      ++received;
      if (m.status() == msg::ATTITUDE_OK) ++ok;
      if (m.frame_seq() >= 90000) {
        EXPECT_EQ(m.status(), msg::ATTITUDE_BAD_IMAGE) << m.frame_seq();
        ++bad;
      }
    }
    EXPECT_EQ(bad, 4);
    EXPECT_GE(ok, kFrames * 3 / 4);
    EXPECT_EQ(ok + bad + warm_up_replies(sensor), received);  // every simulated frame that arrived was solved
    std::printf("[measured] service A%u: %d of %d frames received and solved\n", sensor, ok, kFrames);

    // After calibrating, the single-sensor ship attitude is the dock heading, level deck.
    EXPECT_GE(static_cast<int>(got.ships[sensor].size()), ok - kCalibrationFrames - 2);
    EXPECT_FALSE(got.ships[sensor].empty());
    for (const msg::ShipAttitude& m : got.ships[sensor]) {
      const double d_heading = WrapPi((m.heading_deg() - 46.474586111) * kDegToRad) / kArcsecToRad;
      EXPECT_LT(std::abs(d_heading), 60.0);  // one sensor is weak about its boresight
      EXPECT_LT(std::abs(m.pitch_deg()) * 3600.0, 60.0);
      EXPECT_LT(std::abs(m.roll_deg()) * 3600.0, 60.0);
    }

    // Up, measuring, and saying what went wrong.
    ASSERT_EQ(got.status.count(sensor), 1u);
    const msg::ServiceStatus& s = got.status[sensor];
    EXPECT_EQ(s.kind(), msg::SERVICE_KIND_SENSOR);
    EXPECT_EQ(s.mode(), msg::SERVICE_MODE_MEASURING);
    EXPECT_GE(s.frames_rejected(), 4u);
    EXPECT_EQ(s.frames_processed(), static_cast<std::uint64_t>(received) + lost_before_match(sensor));
    // Per-stage medians over the last 100 frames: each frame's total holds its stages, so
    // the total's median is at least each stage's.
    EXPECT_GT(s.median_extract_ms(), 0.0);
    EXPECT_GT(s.median_decode_ms(), 0.0);
    for (double stage : {s.median_decode_ms(), s.median_extract_ms(), s.median_identify_ms(), s.median_attitude_ms()}) {
      EXPECT_GE(s.median_total_ms(), stage);
    }
    std::printf("[measured] service A%u medians: decode %.2f, extract %.2f, identify %.2f, attitude %.2f, total %.2f ms\n",
                sensor, s.median_decode_ms(), s.median_extract_ms(), s.median_identify_ms(), s.median_attitude_ms(),
                s.median_total_ms());
  }
  EXPECT_TRUE(a1.Running());
  EXPECT_TRUE(a2.Running());
  // A clean stop on SIGTERM.
  const int a1_status = a1.Stop(std::chrono::seconds(10));
  EXPECT_TRUE(WIFEXITED(a1_status) && WEXITSTATUS(a1_status) == 0) << a1_status;

  // Restarted, A1 loads its saved calibration, and a subscriber that joins afterwards still
  // receives it (TRANSIENT_LOCAL).
  test::ChildProcess a1_again(SensorArgs(1, domain, cal[1], "measure", 0));
  const auto saved = io::ReadCalibrationFile(cal[1]);
  ASSERT_TRUE(saved.ok());
  std::this_thread::sleep_for(std::chrono::seconds(3));
  Reader<msg::InstallationCalibration> late(participant, topics::kInstallationCalibration);
  bool received = false;
  const auto late_deadline = Clock::now() + std::chrono::seconds(20);
  while (!received && Clock::now() < late_deadline) {
    for (const auto& m : late.TakeAll()) {
      if (m.sensor_id() != 1u) continue;
      received = true;
      EXPECT_LT(RotationAngleBetween(Mat3FromRowMajor(m.R_deck_from_sensor()), saved.value.R_deck_from_sensor), 1e-12);
    }
    late.WaitForData(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(received) << "late subscriber got no durable calibration";
  EXPECT_FALSE(fs::exists(cal[1] + ".bak"));  // one calibration so far: nothing to back up

  // Liveliness: a service that dies without a goodbye is noticed by subscribers (lease 3 s
  // offered, 5 s requested).
  const int alive_before = status.AliveWriterCount();
  EXPECT_GE(alive_before, 2);
  ::kill(a1_again.pid(), SIGKILL);
  const auto lost_deadline = Clock::now() + std::chrono::seconds(15);
  while (status.AliveWriterCount() >= alive_before && Clock::now() < lost_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_LT(status.AliveWriterCount(), alive_before);
}

test::ChildProcess RunCli(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {ASTRODECK_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  return test::ChildProcess(argv);
}

int Finish(test::ChildProcess& process, std::chrono::seconds limit) {
  const auto deadline = Clock::now() + limit;
  while (process.Running() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const int status = process.Stop(std::chrono::seconds(1));
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The operator's path: a measuring service, `astrodeck calibration start`, frames, then
// `astrodeck calibration stop`, which prints the new calibration; abort discards.
TEST(SensorService, CommandTopicStartsStopsAndAbortsACalibration) {
  const std::uint32_t domain = test::TestDomainId();
  const std::string d = std::to_string(domain);
  const std::string dir = ::testing::TempDir() + "astrodeck_service_cmd_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cal = dir + "/cal-a2.yaml";
  test::ChildProcess a2(SensorArgs(2, domain, cal, "measure", 0));
  const std::vector<std::string> dds = {"--domain", d, "--dds-profile", kParticipantProfileLocal};
  auto cli = [&](std::vector<std::string> args) {
    args.insert(args.end(), dds.begin(), dds.end());
    return RunCli(args);
  };
  {
    test::ChildProcess start = cli({"calibration", "start", "--sensor", "A2"});
    ASSERT_EQ(Finish(start, std::chrono::seconds(30)), 0);
  }
  {
    test::ChildProcess simulate = cli({"simulate", "config/scenarios/paper-dock.yaml", "--publish", "--rate", "1",
                                       "--frames", "15", "--wait-for-readers", "1"});
    ASSERT_EQ(Finish(simulate, std::chrono::seconds(60)), 0);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  {
    test::ChildProcess stop = cli({"calibration", "stop", "--sensor", "A2", "--timeout", "20"});
    ASSERT_EQ(Finish(stop, std::chrono::seconds(40)), 0);
  }
  const auto saved = io::ReadCalibrationFile(cal);
  ASSERT_TRUE(saved.ok()) << saved.ErrorText();
  EXPECT_EQ(saved.value.sensor, SensorId::kA2);
  EXPECT_GE(saved.value.frames_used, 10);  // 15 sent; a loaded machine may skip a few
  EXPECT_NEAR(saved.value.angles.azimuth_rad * kRadToDeg, 274.9246, 1.0 / 3600);
  // Stop while not calibrating: no new calibration, the command tool says so.
  {
    test::ChildProcess stop = cli({"calibration", "stop", "--sensor", "A2", "--timeout", "2"});
    EXPECT_EQ(Finish(stop, std::chrono::seconds(30)), 1);
  }
  // Start then abort: nothing is written.
  {
    test::ChildProcess start = cli({"calibration", "start", "--sensor", "A2"});
    ASSERT_EQ(Finish(start, std::chrono::seconds(30)), 0);
    test::ChildProcess abort = cli({"calibration", "abort", "--sensor", "A2"});
    ASSERT_EQ(Finish(abort, std::chrono::seconds(30)), 0);
  }
  EXPECT_FALSE(fs::exists(cal + ".bak"));
  EXPECT_TRUE(a2.Running());
}

// A ReferenceAttitude spoofed during a calibration (another writer, a new reference_id,
// heading 3.5 deg off) aborts it with a status that says so; nothing is saved and the
// previous calibration file is not touched.
TEST(SensorService, AReferenceSpoofedDuringACalibrationAbortsIt) {
  const std::uint32_t domain = test::TestDomainId();
  const std::string d = std::to_string(domain);
  const std::string dir = ::testing::TempDir() + "astrodeck_service_spoof_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cal = dir + "/cal-a2.yaml";
  const Participant participant(test::LocalParticipantOptions(domain));
  Writer<msg::ReferenceAttitude> spoof(participant, topics::kReferenceAttitude);
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);
  test::ChildProcess a2(SensorArgs(2, domain, cal, "measure", 0));
  ASSERT_TRUE(status.WaitForMatched(std::chrono::seconds(30)));
  ASSERT_TRUE(spoof.WaitForMatched(std::chrono::seconds(30)));
  const std::vector<std::string> dds = {"--domain", d, "--dds-profile", kParticipantProfileLocal};
  auto cli = [&](std::vector<std::string> args) {
    args.insert(args.end(), dds.begin(), dds.end());
    return RunCli(args);
  };
  {
    test::ChildProcess start = cli({"calibration", "start", "--sensor", "A2"});
    ASSERT_EQ(Finish(start, std::chrono::seconds(30)), 0);
  }
  {
    test::ChildProcess simulate = cli({"simulate", "config/scenarios/paper-dock.yaml", "--publish", "--rate", "1",
                                       "--frames", "5", "--wait-for-readers", "1"});
    ASSERT_EQ(Finish(simulate, std::chrono::seconds(60)), 0);
  }
  auto loaded = io::LoadScenarioConfig("config/scenarios/paper-dock.yaml");
  ASSERT_TRUE(loaded.ok());
  ShipAttitudeAngles spoofed = ShipAttitudeAnglesFromDeg(loaded.value.attitude);
  spoofed.heading_rad += 3.5 * kDegToRad;
  ASSERT_TRUE(spoof.Write(dds::ReferenceAttitudeMsg(7, dds::NowUtcUnixNs(), spoofed)));
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  std::string last;
  bool aborted = false;
  while (!aborted && Clock::now() < deadline) {
    for (const auto& m : status.TakeAll()) {
      last = m.last_error();
      if (last.find("reference attitude changed during it (reference_id 1 -> 7") != std::string::npos) {
        aborted = true;
        EXPECT_EQ(m.mode(), msg::SERVICE_MODE_MEASURING);
      }
    }
    status.WaitForData(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(aborted) << "last status: " << last;
  {
    test::ChildProcess stop = cli({"calibration", "stop", "--sensor", "A2", "--timeout", "2"});
    EXPECT_EQ(Finish(stop, std::chrono::seconds(30)), 1);  // nothing to stop: it was aborted
  }
  EXPECT_FALSE(fs::exists(cal));
  EXPECT_TRUE(a2.Running());
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A re-calibration that moved the installation beyond service.candidate_threshold_arcsec (60")
// is not made active: it waits as a candidate (file and topic) until the operator accepts it;
// accept makes it active and keeps the old one as .bak. A fake InstallationCalibration for the
// same sensor from another participant is ignored by the tool, which names the writer.
TEST(SensorService, AMovedInstallationWaitsForTheOperatorsAccept) {
  const std::uint32_t domain = test::TestDomainId();
  const std::string d = std::to_string(domain);
  const std::string dir = ::testing::TempDir() + "astrodeck_service_candidate_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cal = dir + "/cal-a2.yaml";
  const std::string candidate_file = dir + "/cal-a2.candidate.yaml";
  // The active calibration from an earlier dock period: 0.1 deg of azimuth from today's mount.
  InstallationCalibration old;
  old.sensor = SensorId::kA2;
  old.angles = InstallationAnglesFromDeg({274.9246 + 0.1, 35.1031, 0.0789});
  old.R_deck_from_sensor = DeckFromSensor(old.angles);
  old.sigma_arcsec = {0.5, 0.5, 5.0};
  old.covariance_sensor = Mat3::Identity() * 1e-11;
  old.frames_used = 20;
  std::string error;
  ASSERT_TRUE(io::WriteCalibrationFile(cal, old, &error)) << error;
  const std::string old_text = ReadText(cal);

  const Participant participant(test::LocalParticipantOptions(domain));
  Writer<msg::InstallationCalibration> fake(participant, topics::kInstallationCalibration, ForHead{"A2"});
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);
  test::ChildProcess a2(SensorArgs(2, domain, cal, "measure", 0));
  ASSERT_TRUE(status.WaitForMatched(std::chrono::seconds(30)));
  const std::string dds_args = " --domain " + d + " --dds-profile " + kParticipantProfileLocal;
  auto cli = [&](const std::string& args, const std::string& name) {
    const std::string command = std::string(ASTRODECK_EXE) + " calibration " + args + " --sensor A2" + dds_args + " >" +
                                dir + "/" + name + ".out 2>" + dir + "/" + name + ".err";
    const int code = std::system(command.c_str());
    return WIFEXITED(code) ? WEXITSTATUS(code) : -1;
  };
  ASSERT_EQ(cli("start", "start"), 0);
  {
    std::vector<std::string> argv = {ASTRODECK_EXE, "simulate", "config/scenarios/paper-dock.yaml", "--publish", "--rate",
                                     "1", "--frames", "12", "--wait-for-readers", "1", "--domain", d, "--dds-profile",
                                     kParticipantProfileLocal};
    test::ChildProcess simulate(argv);
    ASSERT_EQ(Finish(simulate, std::chrono::seconds(60)), 0);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(cli("stop --timeout 20", "stop"), 0) << ReadText(dir + "/stop.err");
  const std::string stopped = ReadText(dir + "/stop.out");
  EXPECT_THAT(stopped, HasSubstr("A2 CANDIDATE installation: azimuth 274.92"));
  EXPECT_THAT(stopped, HasSubstr("moved 36"));  // 0.1 deg = 360"
  EXPECT_EQ(ReadText(cal), old_text);            // the active file is untouched
  ASSERT_TRUE(fs::exists(candidate_file));
  const auto candidate = io::ReadCalibrationFile(candidate_file);
  ASSERT_TRUE(candidate.ok()) << candidate.ErrorText();
  EXPECT_NEAR(candidate.value.angles.azimuth_rad * kRadToDeg, 274.9246, 1.0 / 3600);

  // Someone else claims A2's calibration; the tool reports only the service's own.
  InstallationCalibration forged = old;
  forged.angles = InstallationAnglesFromDeg({50.0, 35.0, 0.0});
  forged.R_deck_from_sensor = DeckFromSensor(forged.angles);
  ASSERT_TRUE(fake.Write(CalibrationMsg(forged, NowUtcUnixNs())));
  ASSERT_EQ(cli("accept --timeout 20", "accept"), 0) << ReadText(dir + "/accept.err");
  const std::string accepted = ReadText(dir + "/accept.out");
  EXPECT_THAT(accepted, HasSubstr("A2 active installation: azimuth 274.92"));
  EXPECT_THAT(accepted, ::testing::Not(HasSubstr("azimuth 50.0")));
  EXPECT_THAT(ReadText(dir + "/accept.err"), HasSubstr("ignored a calibration for A2"));
  EXPECT_THAT(ReadText(dir + "/accept.err"), HasSubstr(participant.guid_prefix()));
  const auto active = io::ReadCalibrationFile(cal);
  ASSERT_TRUE(active.ok());
  EXPECT_LT(RotationAngleBetween(active.value.R_deck_from_sensor, candidate.value.R_deck_from_sensor), 1e-12);
  EXPECT_EQ(ReadText(cal + ".bak"), old_text);
  EXPECT_FALSE(fs::exists(candidate_file));
  // Nothing waits any more: a late reader of the candidate topic gets nothing, reject says so.
  Reader<msg::InstallationCalibration> late(participant, topics::kCalibrationCandidate);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  for (const auto& m : late.TakeAll()) EXPECT_NE(m.sensor_id(), 2u) << "a decided candidate is still offered";
  ASSERT_EQ(cli("reject", "reject"), 0);
  bool ignored = false;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (!ignored && Clock::now() < deadline) {
    for (const auto& m : status.TakeAll()) {
      if (std::string(m.last_error()).find("CALIBRATION_REJECT (request 1) without a candidate") != std::string::npos) {
        ignored = true;
        EXPECT_EQ(m.participant_guid().size(), 24u);
      }
    }
    status.WaitForData(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(ignored);
  EXPECT_TRUE(a2.Running());
}

// A status from the service on `status`, a reader created after the test's other readers,
// means the service has matched those too: a participant announces its readers in order over
// reliable discovery. (A reader seeing a writer does not mean the writer sees the reader, and
// until it does, its volatile samples are dropped.)
bool WaitForAStatus(Reader<msg::ServiceStatus>& status, std::chrono::seconds limit) {
  const auto deadline = Clock::now() + limit;
  while (Clock::now() < deadline) {
    if (status.WaitForData(std::chrono::milliseconds(200)) && !status.TakeAll().empty()) return true;
  }
  return false;
}

std::uint64_t ResidentKiB(int pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6));
  }
  return 0;
}

// Five 64 MiB RawImage samples (16x the type's bound) reach a sensor service: its reader drops
// them before allocating anything (before the bound, its memory grew by ~260 MB and stayed),
// and it goes on processing the next valid frame.
TEST(SensorService, OversizedRawImagesAreDroppedBeforeAnythingIsAllocated) {
  namespace fdds = eprosima::fastdds::dds;
  const std::uint32_t domain = test::TestDomainId();
  const Participant participant(test::LocalParticipantOptions(domain));
  Writer<msg::RawImage> images(participant, topics::kRawImage);
  Reader<msg::SensorAttitude> attitudes(participant, topics::kSensorAttitude);
  const std::string dir = ::testing::TempDir() + "astrodeck_service_oversized_" + std::to_string(::getpid());
  fs::create_directories(dir);
  test::ChildProcess a1({ASTRODECK_SENSOR_EXE, "--config", "config/sensors/a1.yaml", "--environment", "config/site.yaml",
                         "--calibration-file", dir + "/none.yaml", "--domain", std::to_string(domain), "--dds-profile",
                         kParticipantProfileLocal, "--cache-dir", ASTRODECK_TEST_CACHE_DIR});
  ASSERT_TRUE(images.WaitForMatched(std::chrono::seconds(30)));
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);  // after `attitudes`
  ASSERT_TRUE(WaitForAStatus(status, std::chrono::seconds(30)));
  auto valid_frame = [&](std::uint64_t seq) {
    msg::RawImage m;
    m.sensor_id(msg::SENSOR_ID_A1);
    m.frame_seq(seq);
    m.utc_unix_ns(1363352400000000000LL + static_cast<std::int64_t>(seq) * 100'000'000LL);
    SetImage(cv::Mat(1024, 1024, CV_16UC1, cv::Scalar(300)), &m);
    ASSERT_TRUE(images.Write(m));
  };
  auto wait_attitude = [&](std::uint64_t seq) {
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < deadline) {
      for (const auto& m : attitudes.TakeAll()) {
        if (m.frame_seq() == seq) return true;
      }
      attitudes.WaitForData(std::chrono::milliseconds(200));
    }
    return false;
  };
  valid_frame(1);  // the service has solved once: its buffers and caches are in place
  ASSERT_TRUE(wait_attitude(1));
  const std::uint64_t before_kib = ResidentKiB(a1.pid());

  {
    // A second participant: its RawImage type is the impostor.
    const Participant hostile(test::LocalParticipantOptions(domain));
    fdds::TypeSupport type(new test::RawBytesType(topics::kRawImage.type_name, 65u << 20));
    ASSERT_EQ(type.register_type(hostile.native()), ReturnCode_t::RETCODE_OK);
    fdds::Topic* topic = hostile.native()->create_topic(topics::kRawImage.name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    ASSERT_NE(topic, nullptr);
    fdds::PublisherQos publisher_qos = fdds::PUBLISHER_QOS_DEFAULT;
    publisher_qos.partition().push_back(SensorPartition("A1").c_str());  // where A1's camera publishes
    fdds::Publisher* publisher = hostile.native()->create_publisher(publisher_qos);
    fdds::DataWriterQos qos;
    ASSERT_EQ(publisher->get_datawriter_qos_from_profile(kRawImageWriterProfile, qos), ReturnCode_t::RETCODE_OK);
    qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
    fdds::DataWriter* writer = publisher->create_datawriter(topic, qos);
    ASSERT_NE(writer, nullptr);
    const auto match_deadline = Clock::now() + std::chrono::seconds(10);
    fdds::PublicationMatchedStatus matched;
    while (writer->get_publication_matched_status(matched) == ReturnCode_t::RETCODE_OK && matched.current_count < 2 &&
           Clock::now() < match_deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GE(matched.current_count, 1);  // the service's raw-image reader
    std::vector<std::uint8_t> sample(64u << 20, 0);
    sample[1] = 0x01;  // CDR little-endian encapsulation
    sample[4] = 1;     // sensor_id A1
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(writer->write(&sample));
    // The next valid frame is processed: the oversized ones did not wedge the reader.
    valid_frame(2);
    EXPECT_TRUE(wait_attitude(2)) << "no attitude for the valid frame after the oversized ones";
    const std::uint64_t after_kib = ResidentKiB(a1.pid());
    EXPECT_LT(after_kib, before_kib + 48 * 1024) << "resident memory grew from " << before_kib / 1024 << " MiB to "
                                                 << after_kib / 1024 << " MiB";
    std::printf("sensor service resident memory: %llu MiB before, %llu MiB after five 64 MiB samples\n",
                static_cast<unsigned long long>(before_kib / 1024), static_cast<unsigned long long>(after_kib / 1024));
    publisher->delete_datawriter(writer);
    hostile.native()->delete_publisher(publisher);
    hostile.native()->delete_topic(topic);
  }
  EXPECT_TRUE(a1.Running());
}

// Missing and stale inputs: no position at all (frames cannot be placed on the sky: status
// says so), then position and weather that age past their limits (used, but DEGRADED with
// the ages). Data ages are measured against the frames' own times.
// Earth orientation from an IERS finals2000A file: inside its observed days nothing is said;
// a prediction older than degrade_after_days, and a frame after the file's last day, degrade
// the output with the reason (the fixed values are used outside the file).
TEST(SensorService, AnAgingEarthOrientationFileDegradesWithTheReason) {
  const std::uint32_t domain = test::TestDomainId();
  const Participant participant(test::LocalParticipantOptions(domain));
  Writer<msg::RawImage> images(participant, topics::kRawImage);
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);
  const std::string dir = ::testing::TempDir() + "astrodeck_service_eop_" + std::to_string(::getpid());
  fs::create_directories(dir);
  const std::string environment = dir + "/site.yaml";
  std::ofstream(environment) << "site: {latitude_deg: 31.9, longitude_deg: 120.26, height_m: 5}\n"
                             << "earth_orientation_file: {path: " << fs::absolute("tests/data/eop/finals2000A-2013-03.txt").string()
                             << ", warn_after_days: 2, degrade_after_days: 5}\n";
  test::ChildProcess a1({ASTRODECK_SENSOR_EXE, "--config", "config/sensors/a1.yaml", "--environment", environment,
                         "--calibration-file", dir + "/none.yaml", "--domain", std::to_string(domain), "--dds-profile",
                         kParticipantProfileLocal, "--cache-dir", ASTRODECK_TEST_CACHE_DIR});
  ASSERT_TRUE(images.WaitForMatched(std::chrono::seconds(30)));
  ASSERT_TRUE(status.WaitForMatched(std::chrono::seconds(30)));
  // MJD of the frame -> POSIX ns.
  auto frame = [&](std::uint64_t seq, double mjd) {
    msg::RawImage m;
    m.sensor_id(msg::SENSOR_ID_A1);
    m.frame_seq(seq);
    m.utc_unix_ns(static_cast<std::int64_t>((mjd - 40587.0) * 86400.0) * 1'000'000'000LL);
    SetImage(cv::Mat(1024, 1024, CV_16UC1, cv::Scalar(300)), &m);
    EXPECT_TRUE(images.Write(m));
  };
  // The first status whose text has `text` (the status text is bounded: a long list of
  // reasons may cut off the frame's own error at its end).
  auto status_with = [&](const std::string& text) {
    const auto deadline = Clock::now() + std::chrono::seconds(15);
    std::string last;
    while (Clock::now() < deadline) {
      for (const auto& m : status.TakeAll()) {
        last = m.last_error();
        if (last.find(text) != std::string::npos) return last;
      }
      status.WaitForData(std::chrono::milliseconds(200));
    }
    ADD_FAILURE() << "no status with '" << text << "'; last: " << last;
    return std::string();
  };
  frame(1, 56366.5);  // observed
  EXPECT_THAT(status_with("frame 1:"), ::testing::Not(HasSubstr("Earth orientation")));
  frame(2, 56374.0);  // 6 days past the last observed day (MJD 56368)
  status_with("Earth orientation stale: predicted 6.0 days past the last observed day (MJD 56368), beyond 5 days");
  frame(3, 56380.0);  // after the file's last day
  status_with("Earth orientation: MJD 56380.000 outside the series (MJD 56361 to 56375)");
  EXPECT_TRUE(a1.Running());
}

// One host serves the Earth orientation file (astrodeck earth-orientation --publish): a
// sensor service without a file of its own uses the served series (a frame after its last day
// is degraded with the reason naming the series' sender).
TEST(SensorService, UsesTheEarthOrientationSeriesServedOnDds) {
  const std::uint32_t domain = test::TestDomainId();
  const Participant participant(test::LocalParticipantOptions(domain));
  Writer<msg::RawImage> images(participant, topics::kRawImage);
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);
  const std::string dir = ::testing::TempDir() + "astrodeck_service_eop_served_" + std::to_string(::getpid());
  fs::create_directories(dir);
  test::ChildProcess server({ASTRODECK_EXE, "earth-orientation", "tests/data/eop/finals2000A-2013-03.txt", "--publish",
                             "--domain", std::to_string(domain), "--dds-profile", kParticipantProfileLocal});
  test::ChildProcess a1({ASTRODECK_SENSOR_EXE, "--config", "config/sensors/a1.yaml", "--environment", "config/site.yaml",
                         "--calibration-file", dir + "/none.yaml", "--domain", std::to_string(domain), "--dds-profile",
                         kParticipantProfileLocal, "--cache-dir", ASTRODECK_TEST_CACHE_DIR});
  ASSERT_TRUE(images.WaitForMatched(std::chrono::seconds(30)));
  // The series is durable: the service has it once it has matched the server's writer. A
  // frame after the series' last day says where the series came from.
  std::string last;
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  std::uint64_t seq = 0;
  while (Clock::now() < deadline && last.find("of the series served by participant") == std::string::npos) {
    msg::RawImage m;
    m.sensor_id(msg::SENSOR_ID_A1);
    m.frame_seq(++seq);
    m.utc_unix_ns(static_cast<std::int64_t>((56380.0 - 40587.0) * 86400.0) * 1'000'000'000LL + static_cast<std::int64_t>(seq));
    SetImage(cv::Mat(1024, 1024, CV_16UC1, cv::Scalar(300)), &m);
    EXPECT_TRUE(images.Write(m));
    status.WaitForData(std::chrono::milliseconds(1000));
    for (const auto& s : status.TakeAll()) last = s.last_error();
  }
  EXPECT_THAT(last, HasSubstr("Earth orientation: MJD 56380.000 outside the series (MJD 56361 to 56375) of the series served by participant"));
  EXPECT_TRUE(server.Running());
  EXPECT_TRUE(a1.Running());
}

TEST(SensorService, MissingAndStaleInputsAreReportedAsDegraded) {
  const std::uint32_t domain = test::TestDomainId();
  const Participant participant(test::LocalParticipantOptions(domain));
  Writer<msg::RawImage> images(participant, topics::kRawImage);
  Writer<msg::ShipPosition> positions(participant, topics::kShipPosition);
  Writer<msg::Weather> weather(participant, topics::kWeather);
  Reader<msg::SensorAttitude> attitudes(participant, topics::kSensorAttitude);
  Reader<msg::ServiceStatus> status(participant, topics::kServiceStatus);  // after `attitudes`: see WaitForAStatus
  const std::string dir = ::testing::TempDir() + "astrodeck_service_stale_" + std::to_string(::getpid());
  fs::create_directories(dir);
  test::ChildProcess a1({ASTRODECK_SENSOR_EXE, "--config", "config/sensors/a1.yaml", "--calibration-file",
                         dir + "/none.yaml", "--domain", std::to_string(domain), "--dds-profile", kParticipantProfileLocal,
                         "--cache-dir", ASTRODECK_TEST_CACHE_DIR});
  ASSERT_TRUE(images.WaitForMatched(std::chrono::seconds(30)));
  ASSERT_TRUE(positions.WaitForMatched(std::chrono::seconds(10)));
  ASSERT_TRUE(weather.WaitForMatched(std::chrono::seconds(10)));
  // Volatile topics: frame 1's attitude is lost if it is published before the service's
  // writer has matched this test's reader.
  ASSERT_TRUE(WaitForAStatus(status, std::chrono::seconds(30)));
  const std::int64_t t0 = 1363352400000000000LL;
  auto frame = [&](std::uint64_t seq, std::int64_t utc) {
    msg::RawImage m;
    m.sensor_id(msg::SENSOR_ID_A1);
    m.frame_seq(seq);
    m.utc_unix_ns(utc);
    SetImage(cv::Mat(1024, 1024, CV_16UC1, cv::Scalar(300)), &m);
    EXPECT_TRUE(images.Write(m));
  };
  std::string last;
  auto find_status = [&](const std::string& text, std::chrono::seconds limit) -> std::optional<msg::ServiceStatus> {
    const auto deadline = Clock::now() + limit;
    while (Clock::now() < deadline) {
      for (const auto& m : status.TakeAll()) {
        last = m.last_error();
        if (last.find(text) != std::string::npos) return m;
      }
      status.WaitForData(std::chrono::milliseconds(200));
    }
    return std::nullopt;
  };
  auto wait_status = [&](const std::string& text) {
    if (std::optional<msg::ServiceStatus> m = find_status(text, std::chrono::seconds(15))) return *m;
    ADD_FAILURE() << "no status with '" << text << "'; last: " << last;
    return msg::ServiceStatus{};
  };
  // The service's raw-image reader may not have matched this writer yet when its writer has
  // matched the reader (discovery is not symmetric): a volatile reader then never gets the
  // frame. Frame 1 is sent again until the service reports it (a late first copy may be
  // processed too: the counts below are the attitudes received).
  std::optional<msg::ServiceStatus> first;
  for (int attempt = 0; attempt < 10 && !first; ++attempt) {
    frame(1, t0);
    first = find_status("no ship position", std::chrono::seconds(3));
  }
  ASSERT_TRUE(first.has_value()) << "frame 1 never reached the service; last: " << last;
  const msg::ServiceStatus no_position = *first;
  EXPECT_EQ(no_position.state(), msg::SERVICE_STATE_DEGRADED);

  msg::ShipPosition p;
  p.utc_unix_ns(t0);
  p.latitude_deg(31.9);
  p.longitude_deg(120.26);
  p.height_m(5.0);
  ASSERT_TRUE(positions.Write(p));
  msg::Weather w;
  w.utc_unix_ns(t0);
  w.temperature_c(11.1);
  w.pressure_hpa(1021.7);
  w.relative_humidity(0.5);
  ASSERT_TRUE(weather.Write(w));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  frame(2, t0 + 5'000'000'000LL);  // fresh: only the missing calibration remains
  const msg::ServiceStatus fresh = wait_status("frame 2: too_few_stars");
  EXPECT_THAT(std::string(fresh.last_error()), ::testing::Not(HasSubstr("stale")));
  frame(3, t0 + 700'000'000'000LL);  // 700 s later: both inputs stale
  const msg::ServiceStatus stale = wait_status("weather stale: 700.0 s old (max 600.0 s)");
  EXPECT_EQ(stale.state(), msg::SERVICE_STATE_DEGRADED);
  EXPECT_THAT(std::string(stale.last_error()), HasSubstr("ship position stale: 700.0 s old (max 10.0 s)"));
  EXPECT_TRUE(a1.Running());
  // The status can overtake the frame's attitude: wait for all three frames' attitudes.
  std::uint64_t attitudes_received = 0;
  std::set<std::uint64_t> frames_seen;
  const auto deadline = Clock::now() + std::chrono::seconds(15);
  while (frames_seen.size() < 3 && Clock::now() < deadline) {
    if (!attitudes.WaitForData(std::chrono::milliseconds(200))) continue;
    for (const auto& m : attitudes.TakeAll()) {
      if (m.frame_seq() == 1) {
        EXPECT_EQ(m.status(), msg::ATTITUDE_BAD_CONDITIONS);
      }
      if (m.frame_seq() == 3) {
        EXPECT_EQ(m.status(), msg::ATTITUDE_TOO_FEW_STARS);  // processed with the stale values
      }
      frames_seen.insert(m.frame_seq());
      ++attitudes_received;
    }
  }
  EXPECT_EQ(frames_seen, (std::set<std::uint64_t>{1, 2, 3}));

  // A frame for no head at all is counted (and logged once), never processed.
  msg::RawImage stray;
  stray.sensor_id(77);
  stray.frame_seq(4);
  stray.utc_unix_ns(t0 + 701'000'000'000LL);
  SetImage(cv::Mat(1024, 1024, CV_16UC1, cv::Scalar(300)), &stray);
  ASSERT_TRUE(images.Write(stray));
  bool counted = false;
  const auto count_deadline = Clock::now() + std::chrono::seconds(15);
  while (!counted && Clock::now() < count_deadline) {
    for (const auto& m : status.TakeAll()) {
      if (m.frames_ignored() == 1u) {
        counted = true;
        EXPECT_EQ(m.frames_processed(), attitudes_received);  // one attitude per frame processed
      }
    }
    status.WaitForData(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(counted) << "the stray frame was not counted in frames_ignored";
}

TEST(SensorService, BadConfigurationFailsAtStartNamingTheKey) {
  const std::string dir = ::testing::TempDir() + "astrodeck_service_bad_" + std::to_string(::getpid());
  fs::create_directories(dir);
  const std::string bad = dir + "/a1.yaml";
  {
    std::ifstream in("config/sensors/a1.yaml");
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    s.replace(s.find("max_position_age_s: 10"), 22, "max_position_age_s: -4");
    std::ofstream(bad) << s;
  }
  const std::string command = std::string(ASTRODECK_SENSOR_EXE) + " --config " + bad + " --domain " +
                              std::to_string(test::TestDomainId()) + " --dds-profile " + kParticipantProfileLocal +
                              " 2>" + dir + "/err.txt";
  const int status = std::system(command.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream err(dir + "/err.txt");
  std::stringstream text;
  text << err.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("service.max_position_age_s"));
  EXPECT_THAT(text.str(), HasSubstr("a1.yaml"));
  EXPECT_EQ(WEXITSTATUS(std::system((std::string(ASTRODECK_SENSOR_EXE) + " --mode dance 2>/dev/null").c_str())), 2);
}

// The service's command line uses the same parser as astrodeck: every refusal names the
// option, the bad value and the allowed range, and exits 2 before any DDS set-up.
TEST(SensorServiceUsage, BadArgumentsAreNamedWithTheAllowedRange) {
  const std::string dir = ::testing::TempDir() + "astrodeck_service_usage_" + std::to_string(::getpid());
  fs::create_directories(dir);
  auto run = [&](const std::string& args, std::string* out, std::string* err) {
    const int status = std::system((std::string(ASTRODECK_SENSOR_EXE) + " " + args + " >" + dir + "/out.txt 2>" + dir +
                                    "/err.txt")
                                       .c_str());
    std::ifstream out_file(dir + "/out.txt"), err_file(dir + "/err.txt");
    std::stringstream out_text, err_text;
    out_text << out_file.rdbuf();
    err_text << err_file.rdbuf();
    *out = out_text.str();
    *err = err_text.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  std::string out, err;
  EXPECT_EQ(run("--config config/sensors/a1.yaml --domain 2.5", &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("--domain '2.5' is not a whole number; allowed [0, 232]"));
  EXPECT_EQ(run("--config config/sensors/a1.yaml --calibration-frames 2000000", &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("--calibration-frames 2000000 is out of range; allowed [0, 1000000]"));
  EXPECT_EQ(run("--config config/sensors/a1.yaml --colour red", &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("unknown option --colour (see astrodeck-sensor --help)"));
  EXPECT_EQ(run("--config config/sensors/a1.yaml --mode dance", &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("--mode dance: one of measure, calibrate"));
  EXPECT_EQ(run("--mode measure", &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("missing required option --config"));
  EXPECT_EQ(run("--help", &out, &err), 0);
  EXPECT_THAT(out, HasSubstr("usage: astrodeck-sensor --config SENSOR.yaml"));
  EXPECT_THAT(out, HasSubstr("--calibration-frames N"));
}

}  // namespace
}  // namespace astrodeck::dds
